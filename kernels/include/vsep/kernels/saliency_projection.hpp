#pragma once
// Saliency projection onto the map (paper §IV-A.2, eq. 6-7): rays through the pixels of a
// saliency image, cut at the first occupied voxel by the MapScene, give each hit voxel the
// mean of the pixel values that landed on it this frame (eq. 6), which updates the voxel's
// saliency S_m (eq. 7) and its label (normal below S^thres, salient at or above it).
//
// Per voxel m hit by at least one ray of the frame:
//   S_proj = (1/N) sum of the N pixel values that landed on m                   eq. (6)
//   first observation (no saliency yet):  S_m <- S_proj
//   later observations:                   S_m <- S_m + gamma (S_proj - S_m)     eq. (7)
//   label: inhibited stays inhibited (final); otherwise salient iff S_m >= S^thres.
//   Options (config): only pixels >= min_pixel_value enter the sums; with sticky_salient a
//   salient voxel is not updated at all (its observations still count); with
//   spill_radius_px > 0 salient pixels that lie off the surface their blob is on enter the
//   sums as 0 (the spill rule at SaliencyMappingConfig).
//   salient_since: the IOR clock value of the frame in which the voxel first became
//   salient; NaN while it never has been (see inhibition.hpp).
//   observations: +1 per frame that hit it (saturating at 65535).
// Free and unknown voxels carry no saliency: a ray whose voxel is not occupied in the
// grid (the scene lags the grid) is counted and ignored.
//
// Pixel stride (the released system used every 5th pixel of the full-resolution image):
// config.full_res_pixel_stride is in full-resolution pixels, and an image rendered at
// `render_scale` times full resolution is sampled every
//   max(1, round(full_res_pixel_stride * render_scale))
// pixels in u and v, starting at pixel (0, 0). At the default render scale 0.25 that is
// every pixel (320 x 180 rays, a spacing of 4 full-resolution pixels: the closest
// achievable to 5); at full resolution every 5th pixel (256 x 144 rays).
//
// Determinism: rays are traced in parallel with TBB into per-thread integer accumulators
// (sum and count of 8-bit values: exact), merged and applied in ascending key order, so the
// map is bit-identical for any thread count. Run inside a tbb::task_arena to bound threads.
// Threading: needs exclusive access to the grid; the scene is only read.
// Invalid input is rejected with a status before anything is touched (map unchanged).

#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vsep/kernels/map_scene.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {

/// Unit of the inhibition-of-return clock (DESIGN.md: saliency frames by default).
enum class IorClockUnit : uint8_t { kSaliencyFrames = 0, kSeconds };

struct SaliencyMappingConfig {
  float gamma = 0.7f;      // gamma of eq. (7), in [0, 1]
  float s_thres = 125.0f;  // S^thres: salient at or above (0-255 scale)
  float s_ior = 125.0f;    // S^IOR: inhibited when the decayed value falls below
  double beta = 0.0008;    // IOR decay rate, per clock unit (Table I, per saliency frame)
  IorClockUnit clock_unit = IorClockUnit::kSaliencyFrames;
  int full_res_pixel_stride = 5;  // in full-resolution pixels; see the stride rule above
  double max_range_m = 5.0;       // d_max^sensor: rays are cut here
  /// Pixels below this value are not projected. 0: every pixel enters eq. (6), as the paper
  /// writes it; the released mapping projects only pixels >= S^thres.
  float min_pixel_value = 0.0f;
  /// A salient voxel keeps its value and label until inhibition retires it (the released
  /// mapping updates only voxels that are still normal). Off: eq. (7) updates every voxel
  /// that is not inhibited, so a salient voxel can become normal again.
  bool sticky_salient = false;
  /// Background spill (beyond the paper and the released code). The saliency map is
  /// computed at a quarter of the image size and blurred by its centre-surround filters,
  /// so a salient object's blob spills past its silhouette onto whatever lies behind it,
  /// and rays through those pixels label the background, or the floor in front of it. With
  /// a radius > 0 (in full-resolution pixels) a salient sample (value >= S^thres, with a hit
  /// at distance d) enters eq. (6) as 0 (it saw the surface, not a salient one) when
  ///   d > rho d_near + r_voxel,  or  d > rho d_med + r_voxel,  or  d < d_med / rho - r_voxel
  /// with rho = spill_depth_ratio, d_near and d_med the minimum and the upper median of the
  /// salient samples' hit distances in the square window of that radius around it (both
  /// image axes, clipped at the border; it includes the sample) and r_voxel the grid
  /// resolution (a hit is where a ray enters a voxel). d_med is the surface the blob is on:
  /// farther is background behind the object, nearer is floor in front of it. Objects flat
  /// on a wall (posters) lie at the wall's depth and keep their samples. 0: off.
  double spill_radius_px = 0.0;
  double spill_depth_ratio = 1.1;  // >= 1
};

/// Throws std::invalid_argument naming the bad field.
void validate(const SaliencyMappingConfig& config);

/// The stride rule above.
[[nodiscard]] int pixel_stride_for_scale(int full_res_pixel_stride, double render_scale);

/// The spill window's radius in samples: round(spill_radius_px * render_scale / stride),
/// at least 1; 0 when spill_radius_px is 0.
[[nodiscard]] int spill_radius_samples(double spill_radius_px, double render_scale, int stride);

/// The spill rule above on a rows x cols grid of samples (row-major): `hits` are the
/// samples' first hits (empty: none), `values` their pixel values, set to 0 where the rule
/// rejects; samples with values >= salient_from are salient. Returns the number rejected.
/// O(salient samples x (2 radius + 1)^2); rows run as TBB tasks in the caller's arena, the
/// result is the same for any number of threads.
[[nodiscard]] std::size_t reject_spill(const std::vector<std::optional<MapHit>>& hits,
                                       std::vector<uint8_t>& values, std::size_t rows,
                                       std::size_t cols, int radius, double depth_ratio,
                                       float tolerance_m, float salient_from);

/// One saliency image with its camera. `saliency` is CV_8UC1 (0-255) of the size of K;
/// non-contiguous views are fine.
struct SaliencyObservation {
  cv::Mat saliency;
  PinholeIntrinsics K;
  Pose T_W_C = Pose::Identity();
  double render_scale = 1.0;  // K's resolution over the camera's full resolution
};

enum class ProjectionStatus {
  kOk = 0,
  kInvalidConfig,
  kInvalidPose,        // T_W_C not finite
  kInvalidIntrinsics,  // not finite, non-positive focal length or size
  kInvalidImage,       // empty, not CV_8UC1, or size differs from K
  kInvalidClock,       // clock value not finite
};

[[nodiscard]] const char* to_string(ProjectionStatus s);

struct ProjectionResult {
  ProjectionStatus status = ProjectionStatus::kOk;
  std::string message;  // empty when ok
  int pixel_stride = 0;
  std::size_t rays = 0;
  std::size_t rays_hit = 0;           // stopped at an occupied voxel within range
  std::size_t voxels_observed = 0;    // distinct voxels hit (updated, or kept as sticky)
  std::size_t voxels_first_seen = 0;  // of which given saliency for the first time
  std::size_t voxels_became_salient = 0;
  std::size_t voxels_not_occupied = 0;  // hit in the scene but not occupied in the grid
  std::size_t samples_spill = 0;        // salient samples set to 0 as background spill

  [[nodiscard]] bool ok() const { return status == ProjectionStatus::kOk; }
};

/// Projects one saliency frame; `clock_now` is this frame's IOR clock value (IorClock).
/// The scene must be up to date with the grid's occupancy (MapScene::update).
[[nodiscard]] ProjectionResult project_saliency(VoxelGrid& grid, const MapScene& scene,
                                                const SaliencyObservation& observation,
                                                const SaliencyMappingConfig& config,
                                                float clock_now);

}  // namespace vsep
