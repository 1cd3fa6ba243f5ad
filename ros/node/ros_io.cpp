// C++17: includes ROS 1's headers (see ros_io.hpp).
#include "ros_io.hpp"

#include <geometry_msgs/Transform.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>

#include <cstdio>

#include "vsep/ros1/ros_msgs.hpp"

namespace vsep::ros1 {

struct RosIo::Impl {
  std::unique_ptr<ros::NodeHandle> nh;
  std::unique_ptr<tf2_ros::Buffer> tf;
  std::unique_ptr<tf2_ros::TransformListener> listener;
  std::vector<ros::Subscriber> subs;
  std::vector<ros::WallTimer> timers;
  ros::Publisher path, trajectory, saliency, map, trees, status;
};

RosIo::RosIo(int& argc, char** argv, const std::string& node_name)
    : impl_(std::make_unique<Impl>()) {
  ros::init(argc, argv, node_name);
}

bool RosIo::connect() {
  bool said = false;
  while (!ros::master::check()) {
    if (!said)
      std::fprintf(stderr, "vsep_ros: waiting for the ROS master at %s\n",
                   ros::master::getURI().c_str());
    said = true;
    ros::WallDuration(0.5).sleep();
    if (!ros::ok()) return false;
  }
  impl_->nh = std::make_unique<ros::NodeHandle>("~");
  impl_->tf = std::make_unique<tf2_ros::Buffer>(ros::Duration(60.0));
  impl_->listener = std::make_unique<tf2_ros::TransformListener>(*impl_->tf);
  ros::NodeHandle& n = *impl_->nh;
  impl_->path = n.advertise<nav_msgs::Path>("/vsep/path", 1, true);
  impl_->trajectory =
      n.advertise<trajectory_msgs::MultiDOFJointTrajectory>("/vsep/trajectory", 1, true);
  impl_->saliency = n.advertise<sensor_msgs::Image>("/vsep/saliency", 1);
  impl_->map = n.advertise<visualization_msgs::MarkerArray>("/vsep/map", 1, true);
  impl_->trees = n.advertise<visualization_msgs::MarkerArray>("/vsep/trees", 1, true);
  impl_->status = n.advertise<std_msgs::String>("/vsep/status", 10, true);
  return true;
}

RosIo::~RosIo() = default;

void RosIo::on_depth(const NodeTopics& t, std::function<void(const ImageMsg&)> f) {
  impl_->subs.push_back(impl_->nh->subscribe<sensor_msgs::Image>(
      t.depth, 20, [f](const sensor_msgs::ImageConstPtr& m) { f(plain(*m)); }));
}

void RosIo::on_colour(const NodeTopics& t, std::function<void(const ImageMsg&)> f) {
  impl_->subs.push_back(impl_->nh->subscribe<sensor_msgs::Image>(
      t.colour, 20, [f](const sensor_msgs::ImageConstPtr& m) { f(plain(*m)); }));
}

void RosIo::on_camera_info(const NodeTopics& t, std::function<void(const CameraInfoMsg&)> f) {
  impl_->subs.push_back(impl_->nh->subscribe<sensor_msgs::CameraInfo>(
      t.camera_info, 5, [f](const sensor_msgs::CameraInfoConstPtr& p) { f(plain(*p)); }));
}

void RosIo::every(double period_s, std::function<void()> f) {
  impl_->timers.push_back(impl_->nh->createWallTimer(ros::WallDuration(period_s),
                                                     [f](const ros::WallTimerEvent&) { f(); }));
}

std::optional<Pose> RosIo::lookup(const std::string& target, const std::string& source,
                                  int64_t stamp_ns, std::string* error) const {
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(stamp_ns));
  try {
    const geometry_msgs::TransformStamped s = impl_->tf->lookupTransform(target, source, t);
    const Vec3d p(s.transform.translation.x, s.transform.translation.y, s.transform.translation.z);
    const Eigen::Quaterniond q(s.transform.rotation.w, s.transform.rotation.x,
                               s.transform.rotation.y, s.transform.rotation.z);
    return pose_from(p, q);
  } catch (const tf2::TransformException& e) {
    if (error) *error = e.what();
    return std::nullopt;
  }
}

std::optional<int64_t> RosIo::latest_common_ns(const std::string& target,
                                               const std::string& source) const {
  try {
    const geometry_msgs::TransformStamped s =
        impl_->tf->lookupTransform(target, source, ros::Time(0));
    return static_cast<int64_t>(s.header.stamp.toNSec());
  } catch (const tf2::TransformException&) {
    return std::nullopt;
  }
}

void RosIo::publish_path(const Header& h, const std::vector<State4>& states) {
  impl_->path.publish(path_msg(h, states));
}

void RosIo::publish_trajectory(const Header& h, const std::vector<State4>& states,
                               const std::vector<double>& times) {
  trajectory_msgs::MultiDOFJointTrajectory tr;
  tr.header = to_ros(h);
  tr.joint_names = {"base_link"};
  for (std::size_t i = 0; i < states.size(); ++i) {
    trajectory_msgs::MultiDOFJointTrajectoryPoint pt;
    geometry_msgs::Transform t;
    const geometry_msgs::Pose p = pose_msg(states[i]);
    t.translation.x = p.position.x;
    t.translation.y = p.position.y;
    t.translation.z = p.position.z;
    t.rotation = p.orientation;
    pt.transforms.push_back(t);
    pt.velocities.resize(1);
    pt.accelerations.resize(1);
    pt.time_from_start = ros::Duration(i < times.size() ? times[i] : 0.0);
    tr.points.push_back(pt);
  }
  impl_->trajectory.publish(tr);
}

void RosIo::publish_saliency(const ImageMsg& m) {
  impl_->saliency.publish(to_ros(m));
}

void RosIo::publish_map(const std::vector<CubeListMsg>& m) {
  visualization_msgs::MarkerArray a;
  for (const CubeListMsg& c : m)
    a.markers.push_back(to_ros(c));
  impl_->map.publish(a);
}

void RosIo::publish_trees(const std::vector<LineListMsg>& m) {
  visualization_msgs::MarkerArray a;
  for (const LineListMsg& l : m)
    a.markers.push_back(to_ros(l));
  impl_->trees.publish(a);
}

void RosIo::publish_status(const std::string& s) {
  std_msgs::String m;
  m.data = s;
  impl_->status.publish(m);
}

bool RosIo::ok() const {
  return ros::ok();
}

void RosIo::spin() {
  ros::spin();
}

}  // namespace vsep::ros1
