#pragma once
// RGB-D rendering of a WorldScene through a pinhole camera: the simulated depth camera.
//
// One primary ray per pixel through the pixel centre (integer pixel coordinates, see
// PinholeIntrinsics), traced in 16 x 16 tiles of coherent rays (rtcIntersect1M with the
// coherent flag, which Embree traces as packets), tiles in parallel with TBB.
// - Colour: Lambertian shading of the surface albedo (material colour times its texture,
//   sampled bilinearly) under one fixed directional light plus ambient; no shadows. Pixels
//   with no hit get the background colour. Written as CV_8UC3 BGR.
// - Depth: CV_32FC1 metric z-depth along the optical axis (the ray direction is scaled to a
//   unit optical-axis component, so the ray parameter is the z-depth), 0 where there is no
//   hit or the hit is beyond `max_depth_m`.
// - Object ids (optional): CV_32SC1, WorldMesh::object_id of the surface seen, -1 for none
//   (set for every hit, also beyond max_depth_m: it is what the pixel shows).
//
// max_depth_m is the camera's own range (a stereo camera returns depth far beyond the
// mapping range; ZED-like default 20 m). It is deliberately not d_max^sensor: the depth
// integration cuts rays at d_max^sensor itself (free up to the range, nothing occupied), which
// needs the far returns.
//
// Optional depth noise: Gaussian with sigma(z) = sigma_0_m + sigma_per_m2 * z^2 (stereo depth
// error grows with the square of the distance) and independent per-pixel dropouts (depth 0).
// The random numbers are a counter-based hash of (seed, noise_stream, pixel), so a frame is
// reproducible and identical for any thread count; pass a different noise_stream per frame.
//
// Threading: render_rgbd is reentrant and runs in the caller's TBB task arena; the output is
// bit-identical for any number of threads.

#include <cstdint>
#include <opencv2/core/mat.hpp>

#include "vsep/sim/world_scene.hpp"

namespace vsep {

struct DepthNoiseConfig {
  double sigma_0_m = 0.0;            // constant part of the depth standard deviation
  double sigma_per_m2 = 0.0;         // growth with z^2: sigma(z) = sigma_0 + k z^2
  double dropout_probability = 0.0;  // chance that a valid depth pixel returns 0
  uint64_t seed = 0;

  [[nodiscard]] bool enabled() const {
    return sigma_0_m > 0.0 || sigma_per_m2 > 0.0 || dropout_probability > 0.0;
  }
};

struct RenderConfig {
  double max_depth_m = 20.0;  // the camera's own range (not d_max^sensor, see above)
  Vec3f light_dir_W = Vec3f(0.35f, 0.2f, 1.0f).normalized();  // unit vector towards the light
  float ambient = 0.55f;  // shade = ambient + diffuse * max(0, n . l): faces away from the
                          // light keep 55 % of their colour, so no salient object goes dark
  float diffuse = 0.45f;
  Vec3f background_rgb = Vec3f::Zero();  // colour of pixels with no hit
  DepthNoiseConfig noise;                // all zero: noiseless

  /// Throws std::invalid_argument naming the field (e.g. "RenderConfig.max_depth_m").
  void validate() const;
};

struct RenderedView {
  cv::Mat bgr;         // CV_8UC3
  cv::Mat depth_m;     // CV_32FC1
  cv::Mat object_ids;  // CV_32SC1, or empty unless requested
};

/// Renders the scene as seen by a camera with intrinsics K at pose T_W_C (optical frame).
/// Preconditions (asserted, validate at the boundary): K.valid(), T_W_C finite,
/// config.validate() passed.
[[nodiscard]] RenderedView render_rgbd(const WorldScene& scene, const PinholeIntrinsics& K,
                                       const Pose& T_W_C, const RenderConfig& config,
                                       uint64_t noise_stream = 0, bool with_object_ids = false);

/// Shaded colour (red-green-blue in [0, 1]) of a hit under the config's light.
[[nodiscard]] Vec3f shade(const WorldScene& scene, const WorldHit& hit, const RenderConfig& config);

}  // namespace vsep
