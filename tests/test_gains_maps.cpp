// Gain kernels on the fixed maps of data/maps/ (oracle): the fast kernels against the
// exhaustive reference at 200 random free viewpoints per map, and the OctoMap NBVP-style
// baseline against the reference. The golden gains are in test_gains_golden.cpp.
//
// The maps are a parameter: gain_test_map_paths() (gain_maps.cpp) lists the box-room maps
// and the simulated half-explored arena and machine shop; set VSEP_GAIN_TEST_MAP to a path
// to run every test here on another map as well.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <random>

#include "support/gain_maps.hpp"
#include "support/gain_reference.hpp"
#include "support/nbvp_octomap.hpp"
#include "support/test_paths.hpp"
#include "vsep/io/map_file.hpp"

namespace vsep {
namespace {

// Saliency gain vs the reference walk, relative: the same sum, up to libm's exp.
constexpr double kSaliencyRelTolerance = 1e-12;

constexpr std::size_t kViewpoints = 200;
constexpr uint64_t kSeed = 6;
/// Fast kernel vs exhaustive reference (issue 6): the mean over viewpoints of the relative
/// error, and the relative error of the summed gains.
constexpr double kMaxRelativeError = 0.02;
/// The same bound per viewpoint. The ray kernel decides near occupied voxels by the centre
/// line itself and elsewhere by a proof (kernels/src/gains/ray_march.cpp), so it never counts a
/// voxel the reference does not; it can miss a voxel whose clear line of sight no unblocked ray
/// follows. For scale, the test also prints how much the reference itself changes when the
/// viewpoint moves by kShiftM (several percent at viewpoints near silhouettes).
constexpr double kMaxWorstRelativeError = 0.02;
constexpr double kShiftM = 0.01;
/// Relative errors are taken where the reference sees at least this many voxels (or this
/// saliency gain): below, a single voxel on an occlusion boundary is several percent. The
/// absolute differences there are reported and bounded separately.
constexpr uint32_t kMinVoxelsForRelative = 100;
constexpr double kMinSaliencyForRelative = 10.0;  // ~ one salient voxel of S = 150 at 3.6 m
constexpr uint32_t kMaxAbsoluteVoxels = 2;        // below kMinVoxelsForRelative
/// Viewpoints (of kViewpoints) whose counts from the ray kernel must equal the reference's
/// exactly (186-191 of 200 measured on the four maps; the others miss a few voxels). The
/// shadow scan must equal it at all of them.
constexpr double kMinExactFraction = 0.9;
constexpr double kMaxAbsoluteSaliency = 0.2;  // below kMinSaliencyForRelative
/// OctoMap baseline vs reference: a different DDA (float coordinates, its own tie rules).
constexpr double kMaxOctomapRelativeError = 0.01;
constexpr uint32_t kMaxOctomapAbsoluteVoxels = 5;  // below kMinVoxelsForRelative
constexpr std::size_t kOctomapViewpoints = 40;

struct ErrorStats {
  const char* what;
  double worst = 0.0, sum = 0.0;
  std::size_t n = 0;
  double worst_abs = 0.0;
  std::size_t n_abs = 0;
  double ref_total = 0.0, fast_total = 0.0;

  void add(double fast, double ref, double min_for_relative) {
    ref_total += ref;
    fast_total += fast;
    if (ref >= min_for_relative) {
      const double e = std::abs(fast - ref) / ref;
      worst = std::max(worst, e);
      sum += e;
      ++n;
    } else {
      worst_abs = std::max(worst_abs, std::abs(fast - ref));
      ++n_abs;
    }
  }
  [[nodiscard]] double mean() const { return n == 0 ? 0.0 : sum / static_cast<double>(n); }
  void print(const std::string& map) const {
    std::printf(
        "%s %-22s relative error worst %.4f mean %.4f over %zu viewpoints; total %.6g vs %.6g; "
        "abs. error worst %.3g over %zu small ones\n",
        map.c_str(), what, worst, mean(), n, fast_total, ref_total, worst_abs, n_abs);
  }
};

class GainMaps : public ::testing::TestWithParam<std::filesystem::path> {
 protected:
  void SetUp() override {
    grid_ = std::make_unique<VoxelGrid>(io::load_map(GetParam()));
    config_ = test::table_i_gain_config(grid_->resolution());
  }
  std::string name() const { return GetParam().stem().string(); }
  std::unique_ptr<VoxelGrid> grid_;
  GainConfig config_;
};

/// Both exploration kernels: the shadow scan (the default) must equal the definition at every
/// viewpoint; the ray set may miss voxels behind gaps narrower than its spacing.
struct KernelCase {
  ExplorationKernel kernel;
  const char* name;
  double min_exact_fraction;
};
constexpr KernelCase kKernels[] = {{ExplorationKernel::kShadowScan, "scan", 1.0},
                                   {ExplorationKernel::kRays, "rays", kMinExactFraction}};

TEST_P(GainMaps, FastKernelsAgreeWithTheExhaustiveReference) {
  for (const KernelCase& kc : kKernels) {
    SCOPED_TRACE(kc.name);
    const std::string label = name() + " [" + kc.name + "]";
    const VoxelGrid& grid = *grid_;
    GainConfig config = config_;
    config.exploration_kernel = kc.kernel;
    const GainEvaluator eval(config);
    const std::vector<State4> xi = test::sample_free_viewpoints(grid, kViewpoints, kSeed);
    std::vector<double> fast_sal(xi.size());
    eval.saliency_gains(grid, xi, fast_sal);
    // The batch on the dense copy (the planner's path) against the single calls below.
    std::vector<double> fast_expl(xi.size());
    eval.exploration_gains(PreparedGrid(grid), xi, fast_expl);
    ErrorStats unknown{"unknown (expl. gain)"}, visible{"all visible voxels"},
        saliency{"saliency gain"};
    ErrorStats shifted_unknown{"reference, 1 cm shift, unknown"},
        shifted_visible{"reference, 1 cm shift, all"};
    std::mt19937_64 rng(kSeed);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < xi.size(); ++i) {
      const ExplorationCounts f = eval.exploration_counts(grid, xi[i]);
      const ExplorationCounts r = test::reference_exploration_counts(grid, config_, xi[i]);
      // Never more than the definition, class by class.
      EXPECT_LE(f.unknown, r.unknown) << i;
      EXPECT_LE(f.free, r.free) << i;
      EXPECT_LE(f.occupied, r.occupied) << i;
      differ += f == r ? 0 : 1;
      EXPECT_EQ(fast_expl[i], exploration_volume(f, config_.weights, grid.resolution())) << i;
      unknown.add(f.unknown, r.unknown, kMinVoxelsForRelative);
      visible.add(f.total(), r.total(), kMinVoxelsForRelative);
      saliency.add(fast_sal[i], test::reference_saliency_gain(grid, config_, xi[i]),
                   kMinSaliencyForRelative);
      State4 moved = xi[i];
      moved.position += kShiftM * Vec3d(normal(rng), normal(rng), normal(rng)).normalized();
      const ExplorationCounts rs = test::reference_exploration_counts(grid, config_, moved);
      shifted_unknown.add(rs.unknown, r.unknown, kMinVoxelsForRelative);
      shifted_visible.add(rs.total(), r.total(), kMinVoxelsForRelative);
    }
    shifted_unknown.print(label);
    shifted_visible.print(label);
    std::printf("%s exploration counts equal to the reference's at %zu of %zu viewpoints\n",
                label.c_str(), xi.size() - differ, xi.size());
    EXPECT_GE(static_cast<double>(xi.size() - differ),
              kc.min_exact_fraction * static_cast<double>(xi.size()));
    const std::pair<const ErrorStats*, double> checks[] = {{&unknown, kMaxWorstRelativeError},
                                                           {&visible, kMaxWorstRelativeError},
                                                           {&saliency, kMaxWorstRelativeError}};
    for (const auto& [s, max_worst] : checks) {
      s->print(label);
      EXPECT_LE(s->mean(), kMaxRelativeError) << s->what;
      EXPECT_LE(s->worst, max_worst) << s->what;
      const double total_error =
          std::abs(s->fast_total - s->ref_total) / std::max(1e-300, s->ref_total);
      EXPECT_LE(total_error, kMaxRelativeError) << s->what;
    }
    EXPECT_LE(unknown.worst_abs, kMaxAbsoluteVoxels);
    EXPECT_LE(visible.worst_abs, kMaxAbsoluteVoxels);
    EXPECT_LE(saliency.worst_abs, kMaxAbsoluteSaliency);
    EXPECT_GT(visible.n, kViewpoints / 2) << "too few viewpoints see enough voxels to test";
  }
}

// The kernels' arguments (kernels/src/gains/). Rays: what they count is exactly the voxels some ray
// reaches whose own line of sight is clear; skipping the walk for rays that passed no occupied
// voxel's neighbourhood, and the clear near field, only save work. Shadow scan: the depth bound
// only certifies clear lines of sight and lets the walks skip the voxels nearer than it. So with
// every voxel walked from the camera (check_every_count), the counts are the same, bit for bit.
TEST_P(GainMaps, CountsAreUnchangedWhenEveryReachedVoxelIsWalked) {
  for (const KernelCase& kc : kKernels) {
    SCOPED_TRACE(kc.name);
    const VoxelGrid& grid = *grid_;
    GainConfig config = config_;
    config.exploration_kernel = kc.kernel;
    GainEvaluator fast(config), checked(config);
    GainEvaluatorTestAccess::check_every_count(checked, true);
    const std::vector<State4> xi = test::sample_free_viewpoints(grid, kViewpoints, kSeed + 2);
    std::size_t nonzero = 0;
    for (std::size_t i = 0; i < xi.size(); ++i) {
      const ExplorationCounts a = fast.exploration_counts(grid, xi[i]);
      EXPECT_EQ(a, checked.exploration_counts(grid, xi[i])) << i;
      nonzero += a.total() > 0 ? 1 : 0;
    }
    std::vector<double> a(xi.size()), b(xi.size());
    fast.exploration_gains(PreparedGrid(grid), xi, a);
    checked.exploration_gains(PreparedGrid(grid), xi, b);
    EXPECT_EQ(a, b);
    EXPECT_GT(nonzero, kViewpoints / 2);
  }
}

// Viewpoints on the voxel lattice (centres and corners) looking along the axes: rows of voxel
// centres then lie in a side plane of the frustum up to rounding (e.g. Table I's lower plane is
// at 45 degrees), where the scan's row intervals must not be trusted blindly, and lines of
// sight cross edges and corners exactly, where the walks must break ties as the reference
// does. Also the batch path with every class weighted (the mask path of all three classes),
// and the saliency gain (single and batched).
TEST_P(GainMaps, KernelsEqualTheReferenceOnTheLatticeAtAxisYaws) {
  const VoxelGrid& grid = *grid_;
  GainConfig config = config_;
  config.weights = {1.0, 1024.0, 1048576.0};  // the batch's volume encodes each class's count
  const GainEvaluator eval(config);
  const double r = grid.resolution();
  std::vector<State4> xi;
  for (const State4& s : test::sample_free_viewpoints(grid, 40, kSeed + 3)) {
    for (const double shift : {0.0, 0.5}) {  // corners, centres
      State4 v = s;
      for (int a = 0; a < 3; ++a)
        v.position[a] = (std::floor(s.position[a] / r) + shift) * r;
      if (grid.state(v.position) != VoxelState::kFree) continue;
      for (const double yaw : {0.0, 0.5 * std::numbers::pi, -0.5 * std::numbers::pi,
                               std::numbers::pi, 0.25 * std::numbers::pi}) {
        v.yaw_rad = yaw;
        xi.push_back(v);
      }
    }
  }
  ASSERT_GT(xi.size(), 100u);
  std::vector<double> batch(xi.size());
  eval.exploration_gains(PreparedGrid(grid), xi, batch);
  std::vector<double> batch_sal(xi.size());
  eval.saliency_gains(PreparedGrid(grid), xi, batch_sal);
  std::size_t nonzero = 0;
  for (std::size_t i = 0; i < xi.size(); ++i) {
    const ExplorationCounts r_counts = test::reference_exploration_counts(grid, config, xi[i]);
    EXPECT_EQ(eval.exploration_counts(grid, xi[i]), r_counts) << i;
    EXPECT_EQ(batch[i], exploration_volume(r_counts, config.weights, r)) << i;
    nonzero += r_counts.total() > 0 ? 1 : 0;
    // The saliency gain's walk is the reference's too: the same sum, up to libm's exp.
    const double sal = test::reference_saliency_gain(grid, config, xi[i]);
    EXPECT_NEAR(eval.saliency_gain(grid, xi[i]), sal, kSaliencyRelTolerance * std::max(1.0, sal))
        << i;
    EXPECT_NEAR(batch_sal[i], sal, kSaliencyRelTolerance * std::max(1.0, sal)) << i;
  }
  EXPECT_GT(nonzero, xi.size() / 2);
}

TEST_P(GainMaps, OctomapNbvpBaselineAgreesWithTheReference) {
  const VoxelGrid& grid = *grid_;
  const auto tree = test::to_octree(grid);
  const test::NbvpOctomapGain baseline(*tree, grid, config_);
  const std::vector<State4> xi = test::sample_free_viewpoints(grid, kOctomapViewpoints, kSeed + 1);
  ErrorStats unknown{"octomap unknown"}, visible{"octomap all visible"};
  for (const State4& s : xi) {
    const ExplorationCounts b = baseline.counts(s);
    const ExplorationCounts r = test::reference_exploration_counts(grid, config_, s);
    unknown.add(b.unknown, r.unknown, kMinVoxelsForRelative);
    visible.add(b.total(), r.total(), kMinVoxelsForRelative);
  }
  for (const ErrorStats* s : {&unknown, &visible}) {
    s->print(name());
    EXPECT_LE(s->worst, kMaxOctomapRelativeError) << s->what;
  }
  EXPECT_LE(unknown.worst_abs, kMaxOctomapAbsoluteVoxels);
  // The released-cost variant only adds overheads: identical counts.
  const test::NbvpOctomapGain released(*tree, grid, config_, test::NbvpCosts::kAsReleased);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_EQ(released.counts(xi[i]), baseline.counts(xi[i])) << i;
}

// The planner iteration's baseline saliency gain (BM_PlanIteration/nbvp_octomap) on the OcTree
// against the reference: the same voxels and term, OctoMap's own lines of sight.
TEST_P(GainMaps, OctomapSaliencyBaselineAgreesWithTheReference) {
  const VoxelGrid& grid = *grid_;
  const auto tree = test::to_octree(grid);
  const test::NbvpOctomapGain baseline(*tree, grid, config_);
  const std::vector<State4> xi = test::sample_free_viewpoints(grid, kOctomapViewpoints, kSeed + 2);
  ErrorStats saliency{"octomap saliency gain"};
  std::size_t nonzero = 0;
  for (const State4& s : xi) {
    const double r = test::reference_saliency_gain(grid, config_, s);
    saliency.add(baseline.saliency_gain(s), r, kMinSaliencyForRelative);
    nonzero += r > 0.0 ? 1 : 0;
  }
  saliency.print(name());
  EXPECT_LE(saliency.worst, kMaxOctomapRelativeError);
  EXPECT_LE(saliency.worst_abs, kMaxAbsoluteSaliency);
  EXPECT_GT(nonzero, 0u);
}

INSTANTIATE_TEST_SUITE_P(Maps, GainMaps, ::testing::ValuesIn(test::gain_test_map_paths()),
                         [](const auto& param_info) {
                           std::string n = param_info.param.stem().string();
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

}  // namespace
}  // namespace vsep
