#pragma once
// Replaying a recorded flight (a ROS 1 bag) through the perception pipeline: what
// `vsep replay` does before it writes its outputs (ros/app/cmd_replay.cpp).
//
// Two passes over the bag. The first reads the camera info, every transform (/tf and
// /tf_static into a TfTree) and the stamps of the depth and colour images, and pairs each
// depth image with the nearest unused colour image within sync_tolerance_s. The second
// decodes the pairs in depth-stamp order, poses each at its depth stamp (world_frame to the
// depth image's header.frame_id, an optical frame, REP 103) and gives it to Engine::integrate.
// A depth image without a colour image, without a pose, or with a stamp not later than the
// previous one is counted and skipped, never guessed; --plan-at T runs Engine::plan on the map
// as it was T seconds after the first usable depth image.
//
// A bag recorded by `vsep run --record-bag` carries its mission on /vsep/mission (the
// configuration, V^E, the stamp offset, and the saliency topic of a scene_labels mission);
// the replay starts from it, so that it rebuilds the mission's map bit for bit. Any other bag
// starts from the library's defaults with camera.frame_scale = 1 (the images are the
// camera's full resolution) and needs --bounds. --config and --set apply over either.
//
// Errors (ReplayError) name the topic and the stamp: a bag that cannot be read (truncated,
// not indexed), a topic with no messages or of the wrong type, an unknown encoding, colour
// not registered to depth, no camera info or one that changes, no frame that can be posed.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "vsep/engine.hpp"
#include "vsep/sim/mission.hpp"

namespace vsep::ros1 {

class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReplayTopics {
  std::string depth = "/camera/depth/image_raw";
  std::string colour = "/camera/color/image_raw";
  std::string camera_info = "/camera/depth/camera_info";
  /// A saliency image S_l per depth frame (mono8, the same stamp) to use instead of the
  /// attention model on the colour image; empty: the model (or the recorded mission's topic).
  std::string saliency;
};

struct ReplayOptions {
  std::filesystem::path bag;
  ReplayTopics topics;
  std::string world_frame = "world";
  std::string base_frame = "base_link";  // the robot's body, for --plan-at (x forward, z up)
  double sync_tolerance_s = 0.02;        // colour to depth stamp
  double tf_max_gap_s = 1.0;             // no interpolation across a longer gap
  bool assume_rectified = false;         // accept a camera_info with a non-zero distortion
  std::optional<Aabb> bounds;            // V^E; from the bag's /vsep/mission when absent
  std::vector<std::string> configs;      // --config files, in order
  std::vector<std::string> sets;         // --set key.path=value
  std::vector<double> plan_at;           // s after the first usable depth image
  int saliency_frames = 4;               // S_l images to keep, spread over the flight
  int threads = 0;
  /// Called after each frame given to the pipeline (integrated or rejected): (frames done,
  /// frames to do, stamp, explored fraction).
  std::function<void(std::size_t, std::size_t, double, double)> progress;
};

/// One --plan-at.
struct ReplayPlan {
  double t_s = 0.0;       // as asked: seconds after the first usable depth image
  double stamp_s = 0.0;   // the same on the bag's clock
  State4 state;           // the robot then
  std::string pose_from;  // the frame its pose came from
  std::size_t frames_before = 0;
  PlanResult result;
  std::string error;  // not planned: why (no pose at that stamp)
};

struct ReplayCounts {
  std::size_t depth_messages = 0, colour_messages = 0, camera_info_messages = 0;
  std::size_t tf_messages = 0, tf_static_messages = 0, saliency_messages = 0;
  std::size_t paired = 0, depth_without_colour = 0, colour_unused = 0;
  std::size_t without_saliency = 0;  // with a saliency topic: depth frames without its image
  std::size_t without_pose = 0, stamp_not_later = 0, integrated = 0;
  std::map<std::string, std::size_t> rejected;  // by FrameStatus
};

struct ReplayResult {
  ReplayCounts counts;
  std::vector<std::string> notes;  // the first reasons frames were skipped, warnings
  MissionConfig config;            // what the replay ran with (bounds set)
  bool from_vsep_mission = false;  // the bag carried /vsep/mission
  double stamp_offset_s = 0.0;     // subtracted from bag stamps (the mission's clock)
  PinholeIntrinsics intrinsics;    // of the depth images
  std::string camera_frame;        // their header.frame_id
  double first_stamp_s = 0.0, last_stamp_s = 0.0;  // integrated frames, bag clock
  std::vector<State4> camera_path;                 // position and heading per integrated frame
  std::vector<cv::Mat> saliency_images;            // kept S_l
  std::vector<std::size_t> saliency_frame_index;   // their integrated-frame index
  std::vector<ReplayPlan> plans;
  std::shared_ptr<const VoxelGrid> map;
  double wall_s = 0.0;
};

[[nodiscard]] ReplayResult replay(const ReplayOptions& options);

/// The engine's camera from a real camera's rectified intrinsics `K` (of the frames, which
/// are camera.frame_scale times the camera's resolution): camera.intrinsics = K at full
/// resolution. The planner's field of view stays camera.fov_deg; when it differs from K's by
/// more than 2 degrees, the note says so and how to match it.
[[nodiscard]] std::optional<std::string> adopt_camera(MissionConfig& config,
                                                      const PinholeIntrinsics& K);

/// The JSON document /vsep/mission carries (std_msgs/String), written by the recorder.
inline constexpr const char* kMissionTopic = "/vsep/mission";
inline constexpr const char* kMissionFormat = "vsep mission record 1";

}  // namespace vsep::ros1
