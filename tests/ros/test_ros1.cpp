// The ROS 1 layer (ros/): message conversions, the TF tree, the bag reader and writer, and
// the exactness the replay relies on (a recorded transform gives the simulator's pose bit for
// bit). tf2's own BufferCore is the oracle for the tree in test_tf_oracle.cpp.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/core.hpp>
#include <random>

#include "support/test_paths.hpp"
#include "vsep/ros1/bag_io.hpp"
#include "vsep/ros1/messages.hpp"
#include "vsep/ros1/tf_tree.hpp"

namespace vsep::ros1 {
namespace {

ImageMsg raw(const std::string& enc, int w, int h, int bytes_per_px, bool big, uint32_t pad = 0) {
  ImageMsg m;
  m.encoding = enc;
  m.width = static_cast<uint32_t>(w);
  m.height = static_cast<uint32_t>(h);
  m.step = static_cast<uint32_t>(w * bytes_per_px) + pad;
  m.is_bigendian = big ? 1 : 0;
  m.data.assign(std::size_t{m.step} * m.height, 0xEE);  // the padding stays 0xEE
  return m;
}

template <class T>
void put(ImageMsg& m, int x, int y, T v) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (m.is_bigendian) std::reverse(b, b + sizeof(T));
  std::memcpy(m.data.data() + std::size_t{m.step} * y + sizeof(T) * x, b, sizeof(T));
}

TEST(Ros1Messages, DepthInMillimetresAndMetresInEitherByteOrder) {
  for (bool big : {false, true}) {
    ImageMsg mm = raw("16UC1", 3, 2, 2, big, 4);
    ImageMsg m = raw("32FC1", 3, 2, 4, big, 8);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x) {
        put<uint16_t>(mm, x, y, static_cast<uint16_t>(1000 * y + 250 * x));
        put<float>(m, x, y, 1.0f * static_cast<float>(y) + 0.25f * static_cast<float>(x));
      }
    const cv::Mat a = depth_metres(mm), b = depth_metres(m);
    ASSERT_EQ(a.type(), CV_32FC1);
    ASSERT_EQ(b.type(), CV_32FC1);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x) {
        // 16UC1 goes through cv::Mat::convertTo(.., 0.001), as vsep integrate's PNGs do.
        cv::Mat one(1, 1, CV_16UC1, cv::Scalar(1000 * y + 250 * x)), f;
        one.convertTo(f, CV_32FC1, 0.001);
        EXPECT_EQ(a.at<float>(y, x), f.at<float>(0, 0)) << big << " " << x << " " << y;
        EXPECT_EQ(b.at<float>(y, x), 1.0f * static_cast<float>(y) + 0.25f * static_cast<float>(x))
            << big;
      }
  }
}

TEST(Ros1Messages, ColourEncodingsGiveTheSameBgr) {
  ImageMsg rgb = raw("rgb8", 2, 2, 3, false, 2), bgr = raw("bgr8", 2, 2, 3, false);
  ImageMsg mono = raw("mono8", 2, 2, 1, false, 1), rgba = raw("rgba8", 2, 2, 4, false);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      const uint8_t r = static_cast<uint8_t>(10 + x), g = static_cast<uint8_t>(100 + y),
                    b = static_cast<uint8_t>(200 + x + y);
      uint8_t* p = rgb.data.data() + rgb.step * y + 3 * x;
      p[0] = r, p[1] = g, p[2] = b;
      uint8_t* q = bgr.data.data() + bgr.step * y + 3 * x;
      q[0] = b, q[1] = g, q[2] = r;
      mono.data[mono.step * y + x] = g;
      uint8_t* a = rgba.data.data() + rgba.step * y + 4 * x;
      a[0] = r, a[1] = g, a[2] = b, a[3] = 7;
    }
  const cv::Mat a = colour_bgr(rgb), c = colour_bgr(bgr), m = colour_bgr(mono);
  EXPECT_EQ(cv::norm(a, c, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a, colour_bgr(rgba), cv::NORM_INF), 0.0);
  EXPECT_EQ(a.at<cv::Vec3b>(1, 1), cv::Vec3b(202, 101, 11));
  EXPECT_EQ(m.at<cv::Vec3b>(1, 0), cv::Vec3b(101, 101, 101));
}

TEST(Ros1Messages, BadImagesAndCamerasAreRefusedSayingWhy) {
  EXPECT_THROW((void)depth_metres(raw("rgb8", 2, 2, 3, false)), MessageError);
  EXPECT_THROW((void)colour_bgr(raw("16UC1", 2, 2, 2, false)), MessageError);
  ImageMsg short_data = raw("16UC1", 4, 4, 2, false);
  short_data.data.resize(10);
  try {
    (void)depth_metres(short_data);
    FAIL();
  } catch (const MessageError& e) {
    EXPECT_NE(std::string(e.what()).find("bytes"), std::string::npos) << e.what();
  }
  ImageMsg narrow = raw("32FC1", 4, 2, 4, false);
  narrow.step = 8;  // less than width x 4
  EXPECT_THROW((void)depth_metres(narrow), MessageError);
  CameraInfoMsg ci;
  ci.width = 320, ci.height = 180;
  ci.K = {176.0, 0, 159.5, 0, 176.4, 89.5, 0, 0, 1};
  EXPECT_NO_THROW((void)intrinsics(ci));
  ci.D = {0.1, 0, 0, 0, 0};
  EXPECT_THROW((void)intrinsics(ci), MessageError);
  EXPECT_NO_THROW((void)intrinsics(ci, true));
  ci.K[0] = 0.0;
  EXPECT_THROW((void)intrinsics(ci, true), MessageError);
}

TEST(Ros1Messages, WrittenImagesReadBackExactly) {
  cv::Mat d(5, 7, CV_32FC1), c(5, 7, CV_8UC3), s(5, 7, CV_8UC1);
  cv::randu(d, 0.0f, 5.0f);
  cv::randu(c, 0, 255);
  cv::randu(s, 0, 255);
  const Header h{3, 1'500'000'000, "cam"};
  EXPECT_EQ(cv::norm(depth_metres(image(d, h)), d, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(colour_bgr(image(c, h)), c, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(mono8(image(s, h)), s, cv::NORM_INF), 0.0);
  EXPECT_EQ(image(c, h).encoding, "bgr8");
}

TEST(Ros1Messages, StampsAreExactForTheSimulatorsClock) {
  for (int k = 0; k < 20000; ++k) {
    const double t = 1.0 + k * 0.25;  // 4 Hz frames after the recorder's 1 s offset
    EXPECT_EQ(to_seconds(to_ns(t)), t);
  }
  EXPECT_THROW((void)to_ns(0.0), MessageError);
  EXPECT_THROW((void)to_ns(-1.0), MessageError);
  EXPECT_THROW((void)to_ns(std::nan("")), MessageError);
}

TransformMsg tf(const std::string& parent, const std::string& child, int64_t ns, const Vec3d& t,
                const Eigen::Quaterniond& q) {
  TransformMsg m;
  m.header = {0, ns, parent};
  m.child_frame_id = child;
  m.translation = t;
  m.rotation = q;
  return m;
}

// What makes `vsep run --record-bag` replay bit for bit: the recorder writes the simulator's
// own quaternions, and the tree composes world -> base_link -> camera as the simulator does.
TEST(Ros1TfTree, TheSimulatorsCameraPoseComesBackBitForBit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-10.0, 10.0), yaw(-4.0, 4.0), pitch(-1.2, 1.2);
  for (int i = 0; i < 2000; ++i) {
    const double eta = pitch(rng);
    const State4 xi{Vec3d(u(rng), u(rng), u(rng)), wrap_angle(yaw(rng))};
    const Pose expected = body_pose(xi) * camera_mount(eta);
    TfTree tree;
    tree.add(tf("world", "base_link", 1000, xi.position, yaw_rotation(xi.yaw_rad)), false);
    tree.add(tf("base_link", "cam", 1, Vec3d::Zero(), camera_mount_rotation(eta)), true);
    const TfTree::Lookup l = tree.lookup("world", "cam", 1000);
    ASSERT_TRUE(l.pose) << l.error;
    ASSERT_EQ(l.pose->matrix(), expected.matrix()) << i;  // exactly, not within a tolerance
  }
}

TEST(Ros1TfTree, InterpolatesInsideItsSamplesAndNeverExtrapolates) {
  TfTree tree;
  tree.add(tf("world", "b", 1'000'000'000, Vec3d(0, 0, 0), yaw_rotation(0.0)), false);
  tree.add(tf("world", "b", 2'000'000'000, Vec3d(2, 0, 0), yaw_rotation(1.0)), false);
  const TfTree::Lookup mid = tree.lookup("world", "b", 1'250'000'000);
  ASSERT_TRUE(mid.pose);
  EXPECT_NEAR(mid.pose->translation().x(), 0.5, 1e-12);
  const Vec3d x = mid.pose->linear().col(0);
  EXPECT_NEAR(std::atan2(x.y(), x.x()), 0.25, 1e-12);
  EXPECT_FALSE(tree.lookup("world", "b", 999'999'999).pose);
  EXPECT_FALSE(tree.lookup("world", "b", 2'000'000'001).pose);
  const TfTree::Lookup gap = tree.lookup("world", "b", 1'500'000'000, 0.5);
  EXPECT_FALSE(gap.pose);
  EXPECT_NE(gap.error.find("gap"), std::string::npos) << gap.error;
  // A sample arriving out of order is put in its place.
  tree.add(tf("world", "b", 1'500'000'000, Vec3d(5, 0, 0), yaw_rotation(0.0)), false);
  EXPECT_EQ(tree.lookup("world", "b", 1'500'000'000).pose->translation().x(), 5.0);
  // Unknown frames are named.
  const TfTree::Lookup none = tree.lookup("world", "nowhere", 1'500'000'000);
  EXPECT_FALSE(none.pose);
  EXPECT_NE(none.error.find("'nowhere' is in no transform"), std::string::npos) << none.error;
  // A second parent is refused and counted; a leading slash is ignored.
  tree.add(tf("other", "b", 1'500'000'000, Vec3d(5, 0, 0), yaw_rotation(0.0)), false);
  EXPECT_EQ(tree.conflicts(), 1u);
  EXPECT_TRUE(tree.lookup("/world", "/b", 1'500'000'000).pose);
}

TEST(Ros1TfTree, RefusesBrokenTransforms) {
  TfTree tree;
  EXPECT_THROW(tree.add(tf("world", "", 1, Vec3d::Zero(), yaw_rotation(0)), false), MessageError);
  EXPECT_THROW(tree.add(tf("a", "a", 1, Vec3d::Zero(), yaw_rotation(0)), false), MessageError);
  EXPECT_THROW(tree.add(tf("w", "b", 1, Vec3d(std::nan(""), 0, 0), yaw_rotation(0)), false),
               MessageError);
  EXPECT_THROW(tree.add(tf("w", "b", 1, Vec3d::Zero(), Eigen::Quaterniond(0, 0, 0, 0)), false),
               MessageError);
}

TEST(Ros1Bag, EveryMessageTypeRoundTrips) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vsep_test_ros1_bag";
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "round.bag").string();
  cv::Mat d(4, 6, CV_32FC1, cv::Scalar(1.5f)), c(4, 6, CV_8UC3, cv::Scalar(1, 2, 3));
  {
    BagWriter w(file);
    const Header h{1, 2'000'000'000, "cam"};
    w.image("/depth", image(d, h));
    w.image("/colour", image(c, h));
    CameraInfoMsg ci = camera_info({100, 101, 2.5, 1.5, 6, 4}, h);
    w.camera_info("/info", ci);
    w.transforms("/tf",
                 {tf("world", "base_link", 2'000'000'000, Vec3d(1, 2, 3), yaw_rotation(0.3))});
    w.path("/path", {0, 2'000'000'000, "world"}, {State4{Vec3d(1, 2, 3), 0.5}});
    w.markers("/map", {CubeListMsg{h, "vsep_map", 0, 0.2, {1, 0, 0, 1}, {Vec3d(1, 1, 1)}}});
    w.text("/text", 2'000'000'000, "hello");
    w.close();
    EXPECT_EQ(w.messages(), 7u);
  }
  BagReader r(file);
  EXPECT_EQ(r.topics().size(), 7u);
  int seen = 0;
  r.read({"/depth", "/colour", "/info", "/tf", "/text"}, [&](const BagMessage& m) {
    ++seen;
    EXPECT_EQ(m.time_ns(), 2'000'000'000);
    if (m.topic() == "/depth") {
      EXPECT_EQ(m.header().frame_id, "cam");
      EXPECT_EQ(cv::norm(depth_metres(m.image()), d, cv::NORM_INF), 0.0);
    } else if (m.topic() == "/colour") {
      EXPECT_EQ(cv::norm(colour_bgr(m.image()), c, cv::NORM_INF), 0.0);
      EXPECT_THROW((void)m.camera_info(), BagError);
    } else if (m.topic() == "/info") {
      const PinholeIntrinsics K = intrinsics(m.camera_info());
      EXPECT_EQ(K.fx, 100.0);
      EXPECT_EQ(K.cy, 1.5);
      EXPECT_EQ(K.width, 6);
    } else if (m.topic() == "/tf") {
      const std::vector<TransformMsg> t = m.transforms();
      ASSERT_EQ(t.size(), 1u);
      EXPECT_EQ(t[0].rotation.coeffs(), yaw_rotation(0.3).coeffs());
      EXPECT_EQ(t[0].child_frame_id, "base_link");
    } else {
      EXPECT_EQ(m.text(), "hello");
    }
  });
  EXPECT_EQ(seen, 5);
  EXPECT_THROW(BagReader((dir / "absent.bag").string()), BagError);
  std::filesystem::remove_all(dir);
}

std::string bag_error(const std::string& file) {
  try {
    BagReader r(file);
    (void)r.topics();
  } catch (const BagError& e) {
    return e.what();
  }
  return "no error";
}

// rosbag trusts the lengths it reads; the reader checks the record structure first. The
// fuzzer's finding (tests/fuzz/regressions/bag): a connection record whose header claims
// 2.3 GB made rosbag allocate it. Also a bag cut short and a record length patched to 4 GB.
TEST(Ros1Bag, RecordsThatClaimMoreThanTheFileHoldsAreRefusedBeforeRosbagReadsThem) {
  const auto dir = test::temp_dir("ros1_bag_structure");
  for (const auto& e :
       std::filesystem::directory_iterator(test::source_dir() / "tests/fuzz/regressions/bag"))
    EXPECT_NE(bag_error(e.path().string()).find("corrupt bag at byte"), std::string::npos)
        << e.path();
  const std::string file = (dir / "good.bag").string();
  {
    BagWriter w(file);
    w.image("/depth", image(cv::Mat(4, 6, CV_32FC1, cv::Scalar(1.5f)), {1, 2'000'000'000, "c"}));
    w.close();
  }
  EXPECT_EQ(bag_error(file), "no error");
  {
    const std::string empty = (dir / "empty.bag").string();  // no connection, no chunk
    BagWriter(empty).close();
    EXPECT_EQ(bag_error(empty), "no error");
  }
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  auto write = [&](const std::string& name, const std::string& b) {
    const std::string p = (dir / name).string();
    std::ofstream(p, std::ios::binary) << b;
    return p;
  };
  const std::string cut = bag_error(write("cut.bag", bytes.substr(0, bytes.size() - 100)));
  EXPECT_NE(cut.find("left in the file"), std::string::npos) << cut;
  EXPECT_NE(cut.find("rosbag reindex"), std::string::npos) << cut;
  std::string huge = bytes;
  const std::size_t first_record = 13;  // after "#ROSBAG V2.0\n"
  huge.replace(first_record, 4, std::string("\xf0\xff\xff\xff", 4));
  EXPECT_NE(bag_error(write("huge.bag", huge)).find("corrupt bag at byte 13"), std::string::npos);
  EXPECT_NE(bag_error(write("text.bag", "not a bag")).find("not a ROS 1 bag"), std::string::npos);
}

}  // namespace
}  // namespace vsep::ros1
