#pragma once
// Inhibition of return (paper §IV-A.3, eq. 8, as decided in DESIGN.md).
//
// The saliency estimate S_m is eq. 6-7 (saliency_projection.hpp); the IOR decay is a
// separate factor on the time k since the voxel first became salient:
//   a salient voxel becomes inhibited when  S_m * exp(-beta * k) < S^IOR,
//   k = clock_now - salient_since,
// so that a voxel seen continuously still gets inhibited. Inhibited is final: eq. 7 may
// still change S_m, never the label. The clock counts saliency frames by default
// (beta = 0.0008 per frame), or seconds since the first frame.
//
// salient_since is the clock value of the frame in which the voxel first became salient,
// stamped by project_saliency; a voxel that drops back to normal (eq. 7) and becomes
// salient again keeps its first stamp, so its decay continues rather than restarts.
//
// A salient voxel that turns free (occupancy dropped): the IOR pass, which visits every
// salient voxel, relabels it normal, keeping S_m and salient_since. It is then out of
// salient_voxels() (so the saliency gain never sees it) and state() reports it free (free
// voxels carry no saliency). If it turns occupied again, eq. 7 continues from the kept S_m
// and, should it be salient again, the decay continues from the first stamp: occupancy
// flicker at surface edges cannot renew attention. An inhibited voxel that turns free
// keeps its label, invisible while free, and is inhibited again if it reappears.
//
// Cost: the pass iterates VoxelGrid::salient_voxels() only, never the map.
// Threading: needs exclusive access to the grid. Deterministic (a fixed visiting order).

#include <cstdint>
#include <optional>

#include "vsep/kernels/saliency_projection.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {

/// What an IorClock has counted: enough to continue a mission from a stored map, whose
/// salient_since stamps are values of this clock.
struct IorClockState {
  uint64_t frames = 0;         // saliency frames accepted so far
  double first_stamp_s = 0.0;  // stamp of the first of them (meaningless while frames == 0)
  double last_stamp_s = 0.0;   // stamp of the last of them
  friend bool operator==(const IorClockState&, const IorClockState&) = default;
};

/// The IOR clock of one mission: turns saliency-frame stamps into clock values.
/// Not thread-safe; one per mission (owned by the perception pipeline).
class IorClock {
 public:
  explicit IorClock(IorClockUnit unit) : unit_(unit) {}
  /// A clock that continues from `state` (e.g. the clock that stamped a stored map).
  /// Throws std::invalid_argument for non-finite stamps or last_stamp_s < first_stamp_s.
  IorClock(IorClockUnit unit, const IorClockState& state);

  /// Advances to the next saliency frame, stamped stamp_s; returns its clock value:
  /// 0, 1, 2, ... in saliency frames, or seconds since the first frame. A non-finite
  /// stamp, or one earlier than the previous frame's, returns nullopt and changes nothing.
  [[nodiscard]] std::optional<float> tick(double stamp_s);
  /// The clock value of the last accepted frame (nullopt before the first).
  [[nodiscard]] std::optional<float> now() const;
  [[nodiscard]] uint64_t frames() const { return frames_; }
  [[nodiscard]] IorClockUnit unit() const { return unit_; }
  [[nodiscard]] IorClockState state() const { return {frames_, first_stamp_s_, last_stamp_s_}; }

 private:
  IorClockUnit unit_;
  uint64_t frames_ = 0;
  double first_stamp_s_ = 0.0;
  double last_stamp_s_ = 0.0;
};

struct InhibitionResult {
  std::size_t visited = 0;    // salient voxels examined
  std::size_t inhibited = 0;  // became inhibited in this pass
  std::size_t freed = 0;      // turned free: relabelled normal
};

/// The IOR pass for the frame with clock value clock_now (after project_saliency).
InhibitionResult apply_inhibition(VoxelGrid& grid, const SaliencyMappingConfig& config,
                                  float clock_now);

/// S_m exp(-beta k): the decayed value the pass compares with S^IOR.
[[nodiscard]] double ior_decayed(float s_m, double k, double beta);

}  // namespace vsep
