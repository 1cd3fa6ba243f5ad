#pragma once
// The simulated RGB-D camera on the robot: a pinhole camera pitched down by eta^m on a
// yaw-only body, rendered with Embree (render.hpp).
//
// Defaults are the paper's Table I: f_x 704.58, f_y 705.71 for a 1280 x 720 image (FoV about
// 85 x 55 degrees), pitch 17.5 degrees down, rendered at a scale of 0.25 (320 x 180; the
// intrinsics are scaled with it, see PinholeIntrinsics::scaled). Depth is z-depth in metres,
// 0 where there is no return or the surface is beyond max_depth_m — the camera's own range
// (20 m, ZED-like), which is not d_max^sensor: the depth integration cuts at d_max^sensor
// itself and needs the far returns to mark free space up to it.
//
// Threading and lifetime: a SimCamera keeps a reference to its World, which must outlive it.
// capture() and render() are const and may be called concurrently; each uses TBB inside the
// caller's task arena and its result does not depend on the number of threads.

#include <cstdint>
#include <numbers>

#include "vsep/engine/config.hpp"  // table_one_intrinsics()
#include "vsep/engine/frame.hpp"
#include "vsep/sim/render.hpp"
#include "vsep/sim/world.hpp"

namespace vsep::sim {

/// A stereo-like noise model: sigma 5 mm + 2 mm per m^2 (about 5.5 cm at 5 m), 1 % dropouts.
[[nodiscard]] DepthNoiseConfig stereo_noise(uint64_t seed);

/// Where a captured frame's saliency image comes from.
///  - kModel: nowhere; the perception pipeline runs the bottom-up model on the colour image
///    (the system as the paper describes it).
///  - kSceneLabels: the scene's ground truth, 255 on the pixels of objects marked salient
///    and 0 elsewhere (CameraFrame::saliency). An ablation that takes the attention model
///    out of the loop, so that the planner can be judged on its own.
enum class SaliencySource : uint8_t { kModel = 0, kSceneLabels };
[[nodiscard]] const char* to_string(SaliencySource s);

struct CameraConfig {
  PinholeIntrinsics intrinsics = table_one_intrinsics();    // full-resolution camera
  double render_scale = 0.25;                               // rendered size / full size
  double pitch_down_rad = 17.5 * std::numbers::pi / 180.0;  // eta^m
  RenderConfig render;                                      // max_depth_m, light, noise
  SaliencySource saliency_source = SaliencySource::kModel;

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

class SimCamera {
 public:
  /// Validates the config (std::invalid_argument naming the field).
  SimCamera(const World& world, const CameraConfig& config);

  /// Intrinsics of the rendered images (the full-resolution ones scaled by render_scale).
  [[nodiscard]] const PinholeIntrinsics& intrinsics() const { return K_; }
  /// T_B_C: the optical frame in the body frame.
  [[nodiscard]] const Pose& T_B_C() const { return T_B_C_; }
  /// T_W_C of the camera on a robot in state xi.
  [[nodiscard]] Pose T_W_C(const State4& xi) const { return body_pose(xi) * T_B_C_; }

  /// The frame seen from state xi at time stamp_s. frame_index selects the depth-noise
  /// stream (pass a different one per frame; irrelevant without noise).
  [[nodiscard]] CameraFrame capture(const State4& xi, double stamp_s,
                                    uint64_t frame_index = 0) const;
  /// Colour, depth and optionally object ids from an arbitrary optical-frame pose.
  /// Both throw std::invalid_argument for a non-finite pose.
  [[nodiscard]] RenderedView render(const Pose& T_W_C, bool with_object_ids = false,
                                    uint64_t frame_index = 0) const;

  [[nodiscard]] const CameraConfig& config() const { return config_; }
  [[nodiscard]] const World& world() const { return world_; }

 private:
  const World& world_;
  CameraConfig config_;
  PinholeIntrinsics K_;
  Pose T_B_C_;
};

}  // namespace vsep::sim
