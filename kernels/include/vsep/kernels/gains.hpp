#pragma once
// Gain kernels of the planner: the exploration gain of a viewpoint (paper §IV-B.1, NBVP's
// gain) and the saliency gain of eq. (11), one viewpoint at a time or many tree nodes at
// once in parallel. Positions in the world frame (metres), yaw in radians, camera per
// GainConfig::camera (frustum.hpp). Derivations, tolerances and the kernels' correctness
// arguments: docs/kernels/gains.md; measurements: bench/README.md, "Gain kernels".
//
// Exploration gain of ξ, in m³ = r³ (w_unmapped #unknown + w_occupied #occupied + w_free #free)
// over the voxels visible from ξ: centre in the frustum, centre inside the bounds V^E, and no
// occupied voxel other than itself on vsep::traverse's walk from ξ to its centre (unknown
// voxels do not block, as in NBVP). The default kernel, kShadowScan, gives exactly these
// counts; the alternative kRays can miss a voxel seen only through a gap narrower than its ray
// spacing. The exhaustive definition is tests/support/gain_reference.hpp.
//
// Saliency gain of a vertex, eq. (11): Σ_m S_m exp(-τ z_m² / (f_x f_y)) over the voxels m that
// are occupied, labelled salient (not inhibited), have their centre in the frustum and a line
// of sight (vertex -> centre of m) through free voxels only; z_m is the distance from the
// vertex to that centre, in metres. vsep blocks at unknown voxels as well as at occupied ones;
// the released VSEP implementation does not (it treats unknown voxels as transparent). Equal to
// the reference up to libm's exp. A branch's saliency gain is the sum over its vertices.
//
// Occlusion source: both gains walk the grid itself, not the Embree map scene (map_scene.hpp).
//
// Threading: a GainEvaluator is immutable after construction; its methods are const and may be
// called concurrently from any threads. Each thread keeps its own scratch for the evaluator's
// lifetime (mainly (2 d/r + 5)^3 4-byte stamps: 470 kB at Table I), so once grown no call
// allocates, except as docs/kernels/gains.md lists. The grid must not be mutated during a call.
// Batched calls run a tbb::parallel_for across viewpoints (run them inside a tbb::task_arena to
// bound the threads); every gain is computed by one thread in a fixed order, so results are
// bit-identical for any thread count and equal to the single-call results.

#include <cmath>
#include <cstdint>
#include <memory>
#include <span>

#include "vsep/kernels/frustum.hpp"
#include "vsep/kernels/ray_set.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {

/// NBVP's igUnmapped, igOccupied, igFree.
struct ExplorationWeights {
  double unmapped = 1.0;
  double occupied = 0.0;
  double free = 0.0;
};

/// How the exploration kernel decides visibility (src/gains/shadow_scan.cpp, ray_march.cpp).
enum class ExplorationKernel {
  kShadowScan,  // default: every voxel of the frustum once, a conservative depth bound, the
                // line of sight where the bound cannot decide: the definition exactly
  kRays,        // alternative, kept as a second implementation: the ray set marched through the
                // grid (misses gaps narrower than its spacing)
};

struct GainConfig {
  CameraModel camera;          // FoV [a_v, a_h], pitch η^m, range d_max^planner
  double resolution_m = 0.2;   // r of the grids evaluated (the ray set depends on it)
  ExplorationWeights weights;  // defaults (1, 0, 0): unmapped volume
  ExplorationKernel exploration_kernel = ExplorationKernel::kShadowScan;
  double tau = 1e5;    // τ, eq. (11)
  double fx = 704.58;  // focal lengths in pixels, eq. (11) (1280 x 720 camera)
  double fy = 705.71;
};

/// Throws std::invalid_argument naming the field (also: camera.max_range_m / resolution_m
/// must be <= 256, which bounds the per-thread scratch).
void validate(const GainConfig& config);

/// Visible voxels inside V^E, by state (occupied: normal, salient and inhibited).
struct ExplorationCounts {
  uint32_t unknown = 0;
  uint32_t free = 0;
  uint32_t occupied = 0;
  [[nodiscard]] uint32_t total() const { return unknown + free + occupied; }
  friend bool operator==(const ExplorationCounts&, const ExplorationCounts&) = default;
};

/// r³ (w_unmapped n_unknown + w_occupied n_occupied + w_free n_free), in m³.
[[nodiscard]] inline double exploration_volume(const ExplorationCounts& n,
                                               const ExplorationWeights& w, double resolution_m) {
  return resolution_m * resolution_m * resolution_m *
         (w.unmapped * n.unknown + w.occupied * n.occupied + w.free * n.free);
}

/// One term of eq. (11): S_m exp(-τ z² / (f_x f_y)).
[[nodiscard]] inline double saliency_term(double saliency, double z_sq_m2, double tau, double fx,
                                          double fy) {
  return saliency * std::exp(-tau * z_sq_m2 / (fx * fy));
}

class GainEvaluator;

/// For tests only: makes the exploration kernels decide every voxel by its own line of sight
/// walked from the camera (rays: no clear near field, every ray suspect; shadow scan: no depth
/// bound). The counts must not change (each kernel's correctness argument, src/gains/); the
/// kernels are several times slower. Not thread-safe against concurrent calls on the same
/// evaluator.
struct GainEvaluatorTestAccess {
  static void check_every_count(GainEvaluator& evaluator, bool on);
};

/// A grid prepared for many gain evaluations (one planning iteration): a dense copy of its
/// voxel classes (1 byte per voxel over the box of its allocated blocks; not made beyond
/// 64 MiB) and the indices of its salient and occupied voxels. Batched calls on it give
/// bit-identical results to the calls on the grid, which build one per call: build it once per
/// plan. Memory: docs/kernels/gains.md. Lifetime: keeps a pointer to the grid, which must
/// outlive it and must not change while it is used. Immutable: share between threads.
class PreparedGrid {
 public:
  explicit PreparedGrid(const VoxelGrid& grid);
  ~PreparedGrid();
  PreparedGrid(PreparedGrid&&) noexcept;
  PreparedGrid& operator=(PreparedGrid&&) noexcept;
  PreparedGrid(const PreparedGrid&) = delete;
  PreparedGrid& operator=(const PreparedGrid&) = delete;

  [[nodiscard]] const VoxelGrid& grid() const;

 private:
  friend class GainEvaluator;
  struct Data;
  std::unique_ptr<Data> data_;
};

class GainEvaluator {
 public:
  /// Validates the config and builds the ray set; throws std::invalid_argument. It keeps
  /// no reference to any grid. A moved-from evaluator may only be assigned or destroyed.
  explicit GainEvaluator(const GainConfig& config);
  ~GainEvaluator();
  GainEvaluator(GainEvaluator&&) noexcept;
  GainEvaluator& operator=(GainEvaluator&&) noexcept;
  GainEvaluator(const GainEvaluator&) = delete;
  GainEvaluator& operator=(const GainEvaluator&) = delete;

  [[nodiscard]] const GainConfig& config() const;
  [[nodiscard]] const RaySet& rays() const;

  // Every call below throws std::invalid_argument when grid.resolution() differs from
  // config().resolution_m (the ray set and visited set are built for one resolution).
  // A viewpoint with a non-finite coordinate, or farther than d_max from the grid's extent,
  // sees nothing: gain 0.

  /// Visible voxels in V^E from ξ, by state.
  [[nodiscard]] ExplorationCounts exploration_counts(const VoxelGrid& grid, const State4& xi) const;
  /// Exploration gain of one viewpoint, in m³ (weighted).
  [[nodiscard]] double exploration_gain(const VoxelGrid& grid, const State4& xi) const;
  /// Saliency gain of one vertex, eq. (11) (inner sum).
  [[nodiscard]] double saliency_gain(const VoxelGrid& grid, const State4& xi) const;

  /// out[i] = exploration_gain(grid, xi[i]), in parallel; out.size() must equal xi.size().
  void exploration_gains(const VoxelGrid& grid, std::span<const State4> xi,
                         std::span<double> out) const;
  /// out[i] = saliency_gain(grid, xi[i]), in parallel; out.size() must equal xi.size().
  void saliency_gains(const VoxelGrid& grid, std::span<const State4> xi,
                      std::span<double> out) const;
  /// The same on a prepared grid (see PreparedGrid); bit-identical results.
  void exploration_gains(const PreparedGrid& grid, std::span<const State4> xi,
                         std::span<double> out) const;
  void saliency_gains(const PreparedGrid& grid, std::span<const State4> xi,
                      std::span<double> out) const;

 private:
  friend struct GainEvaluatorTestAccess;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vsep
