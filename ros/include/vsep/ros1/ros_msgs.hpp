#pragma once
// ROS 1 messages to and from bag_io.hpp's plain structs. C++17 ONLY: this header includes ROS
// 1's message headers, which do not compile as C++20 (bag_io.hpp says why); it is for the
// translation units that talk to ROS (bag_io.cpp, the node's ros_io.cpp, tf2's oracle test).
// Stamps must be > 0 ns (ROS 1 times are unsigned, and 0 means "latest" to TF): to() throws
// BagError otherwise.

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/Marker.h>

#include <vector>

#include "vsep/ros1/bag_io.hpp"

namespace vsep::ros1 {

[[nodiscard]] ros::Time ros_time(int64_t ns);
[[nodiscard]] Header plain(const std_msgs::Header& h);
[[nodiscard]] std_msgs::Header to_ros(const Header& h);

[[nodiscard]] ImageMsg plain(const sensor_msgs::Image& m);
[[nodiscard]] ImageMsg plain(sensor_msgs::Image&& m);  // takes the pixels, no copy
[[nodiscard]] sensor_msgs::Image to_ros(const ImageMsg& m);
[[nodiscard]] CameraInfoMsg plain(const sensor_msgs::CameraInfo& m);
/// R = I and P = [K | 0]: the camera of a rectified image.
[[nodiscard]] sensor_msgs::CameraInfo to_ros(const CameraInfoMsg& m);
[[nodiscard]] TransformMsg plain(const geometry_msgs::TransformStamped& m);
[[nodiscard]] geometry_msgs::TransformStamped to_ros(const TransformMsg& m);
[[nodiscard]] visualization_msgs::Marker to_ros(const CubeListMsg& m);
[[nodiscard]] visualization_msgs::Marker to_ros(const LineListMsg& m);

/// A robot state as a pose (the yaw as yaw_rotation's quaternion), and a path of them.
[[nodiscard]] geometry_msgs::Pose pose_msg(const State4& s);
[[nodiscard]] nav_msgs::Path path_msg(const Header& h, const std::vector<State4>& states);

}  // namespace vsep::ros1
