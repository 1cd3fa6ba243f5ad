// C++17 (tf2's headers are ROS 1 messages; see ros/include/vsep/ros1/bag_io.hpp): vsep's TF
// tree (ros1/tf_tree.hpp) against tf2::BufferCore, ROS's own, as the oracle: random trees of
// static and moving frames, lookups between any two frames at random stamps inside the data.
// Poses agree within 1e-9 m and 1e-9 rad (tf2 composes in another order and in its own
// vector types); where tf2 refuses (no chain, extrapolation), vsep refuses too.

#include <gtest/gtest.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>

#include <random>
#include <string>
#include <vector>

#include "vsep/ros1/ros_msgs.hpp"
#include "vsep/ros1/tf_tree.hpp"

namespace {

using vsep::Pose;
using vsep::Vec3d;
using vsep::ros1::TfTree;
using vsep::ros1::TransformMsg;

TEST(TfTreeOracle, AgreesWithTf2BufferCore) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int compared = 0, refused = 0;
  for (int trial = 0; trial < 40; ++trial) {
    TfTree ours;
    tf2::BufferCore theirs(ros::Duration(1000.0));
    // Frames f1..f6, each with a parent among the earlier ones (f0 is the root), some static.
    const int n = 7;
    std::vector<int> parent(n, -1);
    std::vector<bool> is_static(n, false);
    for (int f = 1; f < n; ++f) {
      parent[f] = std::uniform_int_distribution<int>(0, f - 1)(rng);
      is_static[f] = u(rng) > 0.3;
    }
    const int64_t t0 = 10'000'000'000, dt = 100'000'000;  // samples every 0.1 s for 2 s
    for (int f = 1; f < n; ++f) {
      const int samples = is_static[f] ? 1 : 21;
      for (int k = 0; k < samples; ++k) {
        TransformMsg m;
        m.header.stamp_ns = t0 + k * dt;
        m.header.frame_id = "f" + std::to_string(parent[f]);
        m.child_frame_id = "f" + std::to_string(f);
        m.translation = Vec3d(u(rng), u(rng), u(rng)) * 3.0;
        m.rotation = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
        ours.add(m, is_static[f]);
        ASSERT_TRUE(theirs.setTransform(vsep::ros1::to_ros(m), "test", is_static[f]));
      }
    }
    for (int q = 0; q < 50; ++q) {
      const int a = std::uniform_int_distribution<int>(0, n - 1)(rng);
      const int b = std::uniform_int_distribution<int>(0, n - 1)(rng);
      // Mostly inside the data, sometimes a little outside it.
      const int64_t t = t0 + std::uniform_int_distribution<int64_t>(-dt, 21 * dt)(rng);
      const std::string fa = "f" + std::to_string(a), fb = "f" + std::to_string(b);
      const TfTree::Lookup l = ours.lookup(fa, fb, t, 10.0);
      ros::Time rt;
      rt.fromNSec(static_cast<uint64_t>(t));
      try {
        const geometry_msgs::TransformStamped s = theirs.lookupTransform(fa, fb, rt);
        ASSERT_TRUE(l.pose) << fa << " <- " << fb << " at " << t << ": " << l.error;
        const Vec3d p(s.transform.translation.x, s.transform.translation.y,
                      s.transform.translation.z);
        const Eigen::Quaterniond r(s.transform.rotation.w, s.transform.rotation.x,
                                   s.transform.rotation.y, s.transform.rotation.z);
        EXPECT_LT((l.pose->translation() - p).norm(), 1e-9);
        EXPECT_LT(Eigen::Quaterniond(l.pose->linear()).angularDistance(r), 1e-9);
        ++compared;
      } catch (const tf2::TransformException&) {
        EXPECT_FALSE(l.pose) << fa << " <- " << fb << " at " << t;
        ++refused;
      }
    }
  }
  EXPECT_GT(compared, 1500);
  EXPECT_GT(refused, 50);  // the stamps outside the data
  std::printf("compared %d lookups, both refused %d\n", compared, refused);
}

}  // namespace
