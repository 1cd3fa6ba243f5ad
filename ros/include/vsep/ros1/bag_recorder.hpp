#pragma once
// Recording a simulated mission as a ROS 1 bag (`vsep run --record-bag FILE`), in the
// conventions `vsep replay` and the vsep_ros node read (README, "Use it on your robot"):
//
//   /camera/depth/image_raw     sensor_msgs/Image 32FC1, metres (the frames as integrated)
//   /camera/color/image_raw     sensor_msgs/Image bgr8, registered to depth
//   /camera/depth/camera_info   sensor_msgs/CameraInfo (also /camera/color/camera_info)
//   /tf                         world -> base_link at the odometry rate and at every frame
//   /tf_static                  base_link -> camera_optical_frame (REP 103 optical frame)
//   /vsep/path                  nav_msgs/Path, each planned path
//   /vsep/map                   visualization_msgs/MarkerArray, the map in Fig. 6 colours,
//                               every map_period_s of mission time and at the end
//   /vsep/saliency_labels       sensor_msgs/Image mono8, the frames' given S_l (only for a
//                               saliency.source: scene_labels mission)
//   /vsep/mission               std_msgs/String, JSON: the configuration (config.yaml's
//                               text), V^E, the stamp offset, the saliency topic
//
// Stamps are the mission time plus stamp_offset_s (1 s: ROS 1 cannot store time 0), rounded
// to the nanosecond. The transforms carry the simulator's own quaternions (yaw_rotation,
// camera_mount_rotation), so the replay's TF composes the frames' T_W_C bit for bit; with the
// frames' depth and colour bytes that makes the replayed map the mission's (tested).
//
// The bag is written to FILE.vsep-partial-<pid> and renamed to FILE by finish(): a mission
// that fails leaves no FILE. Threading: the observer's callbacks run on the mission's thread.

#include <filesystem>
#include <memory>
#include <string>

#include "vsep/sim/mission.hpp"

namespace vsep::ros1 {

struct RecorderOptions {
  std::filesystem::path file;
  double odometry_rate_hz = 20.0;
  double map_period_s = 10.0;
  double stamp_offset_s = 1.0;
  std::string world_frame = "world";
  std::string base_frame = "base_link";
  std::string camera_frame = "camera_optical_frame";
};

class BagRecorder {
 public:
  /// Opens the partial file (throws std::runtime_error naming it when it cannot).
  /// `config_yaml`: io::to_yaml of the mission's config; `bounds`: its V^E.
  BagRecorder(const RecorderOptions& options, const MissionConfig& config,
              const std::string& config_yaml, const Aabb& bounds);
  ~BagRecorder();  // a bag not finished is removed
  BagRecorder(const BagRecorder&) = delete;
  BagRecorder& operator=(const BagRecorder&) = delete;

  /// The callbacks to give Mission::run; they hold this recorder, which must outlive them.
  [[nodiscard]] MissionObserver observer();
  /// Closes the bag and renames it into place. Returns the number of messages written.
  std::size_t finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vsep::ros1
