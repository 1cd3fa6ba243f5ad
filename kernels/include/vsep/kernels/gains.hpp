#pragma once
// Gain kernels of the planner: the exploration gain of a viewpoint (paper §IV-B.1, NBVP's
// gain) and the saliency gain of eq. (11), one viewpoint at a time or many tree nodes at
// once in parallel.
//
// Exploration gain of ξ = r³ (w_unmapped #unknown + w_occupied #occupied + w_free #free)
// over the voxels visible from ξ: centre in the frustum (frustum.hpp), centre inside the
// bounds V^E (an unknown voxel outside V^E is not explorable and counts nothing), and a
// line of sight on which no occupied voxel lies before it. Unknown voxels do not block
// (NBVP); a voxel never blocks itself, so the first occupied voxel along a ray is counted.
// Two kernels decide visibility (GainConfig::exploration_kernel):
//  - kShadowScan (default): every voxel whose centre is in the frustum and in V^E is visited
//    once, row by row (the row's interval inside the frustum is solved and its ends checked
//    with Frustum::contains; where the solution is not reliable, every centre is checked).
//    Before that, every occupied voxel near the frustum is splatted into a small image of the
//    camera plane (pixels of twice the angle a voxel subtends at d_max: 21 x 12 at Table I and
//    r = 0.2 m, at most 256 per side), which keeps per pixel a lower bound of the distance to
//    any occupied voxel seen through it. A voxel nearer than its pixel's bound is visible; any
//    other takes the reference's own walk (without reading the voxels nearer than the bound,
//    none of which is occupied). The counts are the definition's, bit for bit: on the fixed
//    maps (tests/test_gains_maps.cpp) they equal the reference's at 200 of 200 random
//    viewpoints on all four maps and at all the test's lattice viewpoints (voxel centres and
//    corners, yaws 0, ±90°, 180°, 45°), where exact ties are common. With only the gain
//    wanted (batched calls), classes of weight 0 are not visited.
//  - kRays: a fixed ray set (ray_set.hpp, every voxel centre in the frustum is entered
// by a ray) marched with the DDA through the grid and cut at the first occupied voxel. Each
// voxel is decided once per viewpoint (a per-thread stamped visited set). A ray counts the
// voxels it enters until it has passed through the 3x3x3 neighbourhood of an occupied voxel:
// up to there, provably, each voxel's own line of sight is clear too (gains.cpp). The voxels
// entered only by rays that had passed such a neighbourhood are decided by their own line of
// sight, the definition itself. So the kernel never counts a voxel the definition does not
// (up to the rounding of exact edge crossings); it misses a voxel whose clear line of sight no
// unblocked ray follows (a gap narrower than the ray spacing). Near the camera, where tens of
// rays cross every voxel, the kernel first enumerates the voxels within 1 m: when no occupied
// voxel lies there, it counts the eligible ones directly and starts the rays just inside the
// edge of that clear ball. On the fixed maps the counts equal the reference's at 186-191 of
// 200 viewpoints, the worst relative error of a gain is 0.57 % and the mean at most 0.05 %.
// It is 3-4x slower than the shadow scan (bench/README.md, round 4) and kept as the issue's
// ray-set design and as a second, independent implementation.
// The exhaustive definition (every voxel centre tested with its own line of sight, NBVP's
// method) is in tests/support/gain_reference.hpp.
//
// Saliency gain of a vertex, eq. (11): Σ_m S_m exp(-τ z_m² / (f_x f_y)) over the voxels m
// that are occupied, labelled salient (not inhibited), have their centre in the frustum, and
// are seen along a line of sight (vertex -> centre of m) through free voxels only: unknown
// voxels block as well as occupied ones, as in the released VSEP. z_m is the distance from
// the vertex to the centre of m. The kernel starts from VoxelGrid::salient_voxels() (once
// per call, or once per batch: grouped by block, each group with a bounding ball culled
// against range and frustum), keeps the voxels in range and frustum, and walks one line of
// sight per candidate, from m back to the vertex (blocked walks end early; on the batches'
// dense copy the walk reads its class bytes, on the hash map the classes are cached per
// call); it never scans the frustum volume. The walk visits vsep::traverse's voxels; at an
// exact edge or corner crossing, where the order of the steps decides the voxel and a walk
// from m cannot reproduce traverse's choice, it hands over to traverse's own walk from the
// vertex. So the gain is the reference's (up to libm's exp), also at vertices on the voxel
// lattice (tests/test_gains_maps.cpp). The saliency gain of a branch is the sum over its
// vertices.
//
// What the AP term means numerically: with τ = 1e5 and f_x f_y = 704.58 · 705.71 ≈ 4.97e5,
// τ / (f_x f_y) ≈ 0.201 m⁻², so exp(-τ z²/(f_x f_y)) is a Gaussian fall-off with distance:
// 0.82 at 1 m, 0.45 at 2 m, 0.16 at 3 m, 0.04 at 4 m, 0.017 at 4.5 m (half weight at
// 1.86 m). A salient voxel seen from 1 m is worth 5x one seen from 3 m. (The simulation
// preset's τ = 5e4 halves the exponent.)
//
// Threading: a GainEvaluator is immutable after construction; all its methods are const
// and may be called concurrently from any threads. Each thread gets its own scratch (the
// visited set and ray buffers), created on its first call and kept for the evaluator's
// lifetime, so once those buffers have grown to the largest viewpoint's needs no call
// allocates (a saliency batch allocates its candidate list once per batch; a single
// shadow-scan call on a VoxelGrid refills its per-thread list of occupied voxels). The scratch of a
// thread is a cube of (2 d/r + 5)^3 4-byte stamps: 470 kB at Table I (r = 0.2 m,
// d_max = 4.5 m), 3.4 MB at r = 0.1 m, and a second such cube once the thread has computed a
// saliency gain on the hash map (single calls, or a grid too large for the batches' dense
// copy), plus the visited list (24 B per voxel) and the shadow scan's image (at most
// 256 x 256 floats). The grid must
// not be mutated during a call (VoxelGrid's reader/writer contract). Batched calls run a
// tbb::parallel_for across viewpoints; run them inside a tbb::task_arena to bound the threads. A
// viewpoint's evaluation never waits on TBB, so a thread's scratch is never used by two evaluations
// at once, nested parallelism included. Every gain is computed by one thread in a fixed order, so
// results are bit-identical for any thread count and equal to the single-call results.
//
// Occlusion source. A ray is cut by the DDA itself when it enters an occupied voxel. An
// Embree scene of the occupied voxels could only shorten the marches, not replace them: the
// march must read every cell up to the cut anyway, for its class and its near-occupied flag,
// so Embree would have to beat the occupancy bit the DDA already reads. The saliency gain's
// lines of sight are blocked by unknown voxels too, which the Embree scene does not hold, so
// they stay grid walks.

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

/// How the exploration kernel decides visibility (the header comment has both).
enum class ExplorationKernel {
  kShadowScan,  // default: every voxel of the frustum once, a conservative depth bound, the
                // line of sight where the bound cannot decide: the definition exactly
  kRays,        // the ray set marched through the grid (misses gaps narrower than its spacing)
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

inline constexpr double kExplorationLambda = 0.5;  // λ, Table I

/// ExplorationGain(n_k) = ExplorationGain(n_{k-1}) + gain(ξ_k) e^(-λ c(σ_{k-1,k})) (paper
/// §IV-B.1). `cost` is c(σ) as the caller defines it: the paper writes the cost of the edge;
/// NBVP's released code passes the path length from the root.
[[nodiscard]] inline double branch_exploration_gain(double parent_gain, double node_gain,
                                                    double cost,
                                                    double lambda = kExplorationLambda) {
  return parent_gain + node_gain * std::exp(-lambda * cost);
}

class GainEvaluator;

/// For tests only: makes the exploration kernels decide every voxel by its own line of sight
/// walked from the camera. Rays: no clear near field, every ray treated as having passed near
/// an occupied voxel. Shadow scan: the depth bound is not used. The counts must not change
/// (that is each kernel's correctness argument, gains.cpp); the kernels are several times
/// slower. Not thread-safe against concurrent
/// calls on the same evaluator.
struct GainEvaluatorTestAccess {
  static void check_every_count(GainEvaluator& evaluator, bool on);
};

/// A grid prepared for many gain evaluations (one planning iteration): a dense copy of its
/// voxel classes, 1 byte per voxel over the box of its allocated blocks, so that classifying
/// a voxel is an index computation instead of a hash probe, and the index of salient voxels.
/// Batched calls on a PreparedGrid give bit-identical results to the calls on the grid (the
/// classes are the same); the grid overloads build one per call. Building costs one pass
/// over the allocated blocks (0.9 M instructions for box_room_half), so build it once per
/// plan, as KernelGainSource does, not once per batch. A box larger than 64 MiB is not
/// copied (the kernels then use the hash map, same results).
/// Memory: 1 byte per voxel (its class and whether an occupied voxel is next to it) of the
/// bounding box of the allocated blocks grown by one voxel, and 24 B per occupied voxel (the
/// shadow scan's occluders, grouped by 4^3 brick).
/// Lifetime: keeps a pointer to the grid, which must outlive it and must not change while it
/// is used (the copy is not refreshed). Immutable after construction: share between threads.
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
