// C++17: includes ROS 1's message headers (ros_msgs.hpp).
#include "vsep/ros1/ros_msgs.hpp"

#include <string>

namespace vsep::ros1 {
namespace {

geometry_msgs::Point point(const Vec3d& v) {
  geometry_msgs::Point p;
  p.x = v.x();
  p.y = v.y();
  p.z = v.z();
  return p;
}

}  // namespace

ros::Time ros_time(int64_t ns) {
  if (ns <= 0) throw BagError("stamp " + std::to_string(ns) + " ns is not a ROS 1 time (> 0)");
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(ns));
  return t;
}

Header plain(const std_msgs::Header& h) {
  return {h.seq, static_cast<int64_t>(h.stamp.toNSec()), h.frame_id};
}

std_msgs::Header to_ros(const Header& h) {
  std_msgs::Header m;
  m.seq = h.seq;
  m.stamp = ros_time(h.stamp_ns);
  m.frame_id = h.frame_id;
  return m;
}

ImageMsg plain(const sensor_msgs::Image& p) {
  sensor_msgs::Image copy = p;
  return plain(std::move(copy));
}

ImageMsg plain(sensor_msgs::Image&& p) {
  ImageMsg m;
  m.header = plain(p.header);
  m.width = p.width;
  m.height = p.height;
  m.step = p.step;
  m.encoding = std::move(p.encoding);
  m.is_bigendian = p.is_bigendian;
  m.data = std::move(p.data);
  return m;
}

sensor_msgs::Image to_ros(const ImageMsg& m) {
  sensor_msgs::Image p;
  p.header = to_ros(m.header);
  p.width = m.width;
  p.height = m.height;
  p.step = m.step;
  p.encoding = m.encoding;
  p.is_bigendian = m.is_bigendian;
  p.data = m.data;
  return p;
}

CameraInfoMsg plain(const sensor_msgs::CameraInfo& p) {
  CameraInfoMsg m;
  m.header = plain(p.header);
  m.width = p.width;
  m.height = p.height;
  m.distortion_model = p.distortion_model;
  m.D = p.D;
  for (std::size_t i = 0; i < 9; ++i)
    m.K[i] = p.K[i];
  return m;
}

sensor_msgs::CameraInfo to_ros(const CameraInfoMsg& m) {
  sensor_msgs::CameraInfo p;
  p.header = to_ros(m.header);
  p.width = m.width;
  p.height = m.height;
  p.distortion_model = m.distortion_model;
  p.D = m.D;
  for (std::size_t i = 0; i < 9; ++i)
    p.K[i] = m.K[i];
  p.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  p.P = {m.K[0], 0, m.K[2], 0, 0, m.K[4], m.K[5], 0, 0, 0, 1, 0};
  return p;
}

TransformMsg plain(const geometry_msgs::TransformStamped& t) {
  TransformMsg m;
  m.header = plain(t.header);
  m.child_frame_id = t.child_frame_id;
  m.translation = {t.transform.translation.x, t.transform.translation.y, t.transform.translation.z};
  m.rotation = Eigen::Quaterniond(t.transform.rotation.w, t.transform.rotation.x,
                                  t.transform.rotation.y, t.transform.rotation.z);
  return m;
}

geometry_msgs::TransformStamped to_ros(const TransformMsg& m) {
  geometry_msgs::TransformStamped t;
  t.header = to_ros(m.header);
  t.child_frame_id = m.child_frame_id;
  t.transform.translation.x = m.translation.x();
  t.transform.translation.y = m.translation.y();
  t.transform.translation.z = m.translation.z();
  t.transform.rotation.x = m.rotation.x();
  t.transform.rotation.y = m.rotation.y();
  t.transform.rotation.z = m.rotation.z();
  t.transform.rotation.w = m.rotation.w();
  return t;
}

namespace {

/// A marker of `type` with its header, name, colour and an identity pose; scale and points
/// are the caller's.
visualization_msgs::Marker marker(const Header& h, const std::string& ns, int32_t id, int32_t type,
                                  const std::array<float, 4>& rgba) {
  visualization_msgs::Marker k;
  k.header = to_ros(h);
  k.ns = ns;
  k.id = id;
  k.type = type;
  k.action = visualization_msgs::Marker::ADD;
  k.pose.orientation.w = 1.0;
  k.color.r = rgba[0];
  k.color.g = rgba[1];
  k.color.b = rgba[2];
  k.color.a = rgba[3];
  return k;
}

}  // namespace

visualization_msgs::Marker to_ros(const CubeListMsg& c) {
  visualization_msgs::Marker k =
      marker(c.header, c.ns, c.id, visualization_msgs::Marker::CUBE_LIST, c.rgba);
  k.scale.x = k.scale.y = k.scale.z = c.scale;
  for (const Vec3d& v : c.points)
    k.points.push_back(point(v));
  return k;
}

visualization_msgs::Marker to_ros(const LineListMsg& l) {
  visualization_msgs::Marker k =
      marker(l.header, l.ns, l.id, visualization_msgs::Marker::LINE_LIST, l.rgba);
  k.scale.x = l.width;
  for (const auto& [a, b] : l.segments) {
    k.points.push_back(point(a));
    k.points.push_back(point(b));
  }
  return k;
}

geometry_msgs::Pose pose_msg(const State4& s) {
  geometry_msgs::Pose p;
  p.position = point(s.position);
  const Eigen::Quaterniond q = yaw_rotation(s.yaw_rad);
  p.orientation.x = q.x();
  p.orientation.y = q.y();
  p.orientation.z = q.z();
  p.orientation.w = q.w();
  return p;
}

nav_msgs::Path path_msg(const Header& h, const std::vector<State4>& states) {
  nav_msgs::Path p;
  p.header = to_ros(h);
  for (const State4& s : states) {
    geometry_msgs::PoseStamped ps;
    ps.header = p.header;
    ps.pose = pose_msg(s);
    p.poses.push_back(ps);
  }
  return p;
}

}  // namespace vsep::ros1
