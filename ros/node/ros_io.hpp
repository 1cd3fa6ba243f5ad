#pragma once
// The vsep_ros node's ROS side (C++17, like bag_io.cpp: ROS 1's headers are not C++20; see
// bag_io.hpp): roscpp subscribers and publishers, a TF listener, timers, all behind the
// plain structs of bag_io.hpp. vsep_node.cpp (C++20) holds the engine and the logic.
//
// Threading: every callback runs on the thread that calls spin() (one ROS spinner thread),
// so the node's logic needs no lock; publish_* may be called from that thread only.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vsep/ros1/bag_io.hpp"

namespace vsep::ros1 {

struct NodeTopics {
  std::string depth = "/camera/depth/image_raw";
  std::string colour = "/camera/color/image_raw";
  std::string camera_info = "/camera/depth/camera_info";
};

class RosIo {
 public:
  /// ros::init with argv (removes the remapping arguments, name:=value, from argc/argv). Does
  /// not contact the master: parse the rest of argv first, then connect().
  RosIo(int& argc, char** argv, const std::string& node_name);
  /// Waits for the ROS master (saying so on stderr while it waits), then advertises the
  /// node's topics and starts the TF listener. False when ROS shut down while waiting.
  bool connect();
  ~RosIo();
  RosIo(const RosIo&) = delete;
  RosIo& operator=(const RosIo&) = delete;

  void on_depth(const NodeTopics& t, std::function<void(const ImageMsg&)> f);
  void on_colour(const NodeTopics& t, std::function<void(const ImageMsg&)> f);
  void on_camera_info(const NodeTopics& t, std::function<void(const CameraInfoMsg&)> f);
  /// A wall-clock timer on the spinner thread.
  void every(double period_s, std::function<void()> f);

  /// T_target_source at the stamp from TF (tf2_ros::Buffer, translation and rotation through
  /// pose_from()); nullopt with the reason in `error` when TF cannot say (yet).
  [[nodiscard]] std::optional<Pose> lookup(const std::string& target, const std::string& source,
                                           int64_t stamp_ns, std::string* error) const;
  /// The latest time at which TF can give target -> source: nullopt when it cannot at all,
  /// 0 when the chain is static (valid at any time).
  [[nodiscard]] std::optional<int64_t> latest_common_ns(const std::string& target,
                                                        const std::string& source) const;

  void publish_path(const Header& h, const std::vector<State4>& states);
  /// MultiDOFJointTrajectory with one joint "base_link": a transform per state, reached at
  /// times_from_start_s.
  void publish_trajectory(const Header& h, const std::vector<State4>& states,
                          const std::vector<double>& times_from_start_s);
  void publish_saliency(const ImageMsg& m);
  void publish_map(const std::vector<CubeListMsg>& m);
  void publish_trees(const std::vector<LineListMsg>& m);
  void publish_status(const std::string& s);

  [[nodiscard]] bool ok() const;
  void spin();  // until ros::shutdown (SIGINT)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vsep::ros1
