// Gain kernels against the exhaustive reference and the NBVP-style OctoMap baseline.
//
//   build/bench/vsep_bench --benchmark_repetitions=3
//       --benchmark_filter='BM_(ExplorationGain|SaliencyGain|GainRatios)'
//
// Frozen input (do not change, or results stop being comparable): the map
// data/maps/box_room_half.vsepmap (or the path in VSEP_GAIN_BENCH_MAP), 650 free viewpoints
// from sample_free_viewpoints(map, 650, 150500) (150 + 500: Table I's N^E_max + N^S_max),
// Table I's camera (FoV [55°, 85°], 17.5° down, d_max^planner 4.5 m) at the map's r.
// One iteration evaluates all 650 viewpoints; times are wall-clock (UseRealTime).
//   vsep          GainEvaluator batch call in a tbb::task_arena of 2 threads (the default
//                 exploration kernel, the shadow scan)
//   vsep_1thread  the same in a 1-thread arena: against the 1-thread baselines, the per-core
//                 ratio (the primary figure; the 2-thread ratios are printed beside it)
//   vsep_rays     the same with ExplorationKernel::kRays (the ray-set kernel)
//   reference     tests/support/gain_reference (one line of sight per voxel), 1 thread
//   octomap_nbvp  tests/support/nbvp_octomap (NBVP's gain() on an OcTree), 1 thread
//   octomap_nbvp_released  the same with the released code's per-voxel overheads
//                 (supplementary; see nbvp_octomap.hpp)
// Every implementation gets one untimed call before its timed ones (timed()), so the
// fixed-iteration baselines are not timed cold. BM_GainRatios, run after them in the same
// process, prints the ratios of the medians: per core first, then vsep on 2 threads.
//
// BM_ExplorationGainScaling/<impl>/<r in mm>: the same room generated at r = 0.2 and 0.1 m
// (gain_maps.hpp), on the first 40 of those viewpoints that are free in both maps, for the
// (d/r)^4 claim of the paper's §IV-C; its time per viewpoint is the ms/iteration divided by 40.
// vsep_1thread is the batch call on a PreparedGrid built outside the timing (as the planner
// builds one per plan), in a 1-thread arena.

#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "run_times.hpp"
#include "support/gain_maps.hpp"
#include "support/gain_reference.hpp"
#include "support/nbvp_octomap.hpp"
#include "support/test_paths.hpp"
#include "vsep/io/map_file.hpp"

namespace vsep {
namespace {

constexpr std::size_t kViewpoints = 650;
constexpr uint64_t kViewpointSeed = 150500;
constexpr int kThreads = 2;
constexpr std::size_t kScalingViewpoints = 40;

struct Fixture {
  std::unique_ptr<VoxelGrid> grid;
  GainConfig config;
  std::unique_ptr<GainEvaluator> eval;
  std::unique_ptr<GainEvaluator> eval_rays;  // ExplorationKernel::kRays
  std::vector<State4> xi;
  std::unique_ptr<octomap::OcTree> tree;
  std::unique_ptr<test::NbvpOctomapGain> nbvp;
  std::unique_ptr<test::NbvpOctomapGain> nbvp_released;
};

std::filesystem::path bench_map_path() {
  if (const char* p = std::getenv("VSEP_GAIN_BENCH_MAP"); p != nullptr && *p != '\0') return p;
  return test::data_path("maps/box_room_half.vsepmap");
}

Fixture make_fixture(VoxelGrid grid, std::vector<State4> xi) {
  Fixture f;
  f.grid = std::make_unique<VoxelGrid>(std::move(grid));
  f.config = test::table_i_gain_config(f.grid->resolution());
  f.eval = std::make_unique<GainEvaluator>(f.config);
  GainConfig rays = f.config;
  rays.exploration_kernel = ExplorationKernel::kRays;
  f.eval_rays = std::make_unique<GainEvaluator>(rays);
  f.xi = std::move(xi);
  f.tree = test::to_octree(*f.grid);
  f.nbvp = std::make_unique<test::NbvpOctomapGain>(*f.tree, *f.grid, f.config);
  f.nbvp_released = std::make_unique<test::NbvpOctomapGain>(*f.tree, *f.grid, f.config,
                                                            test::NbvpCosts::kAsReleased);
  return f;
}

const Fixture& fixture() {
  static const Fixture f = [] {
    VoxelGrid g = io::load_map(bench_map_path());
    std::vector<State4> xi = test::sample_free_viewpoints(g, kViewpoints, kViewpointSeed);
    return make_fixture(std::move(g), std::move(xi));
  }();
  return f;
}

/// The box room at r = 0.2 and 0.1 m with common viewpoints, built on first use.
const Fixture& scaling_fixture(int r_mm) {
  static const std::map<int, Fixture> fixtures = [] {
    std::map<int, VoxelGrid> grids;
    for (const int mm : {200, 100})
      grids.emplace(mm, test::build_box_room_map(mm / 1000.0, test::RoomCoverage::kHalfExplored));
    std::vector<State4> common;
    for (const State4& s : test::sample_free_viewpoints(grids.at(200), kViewpoints, kViewpointSeed))
      if (grids.at(100).state(s.position) == VoxelState::kFree &&
          common.size() < kScalingViewpoints)
        common.push_back(s);
    std::map<int, Fixture> out;
    for (auto& [mm, g] : grids)
      out.emplace(mm, make_fixture(std::move(g), common));
    return out;
  }();
  return fixtures.at(r_mm);
}

tbb::task_arena& arena() {
  static tbb::task_arena a(kThreads);
  return a;
}

tbb::task_arena& one_thread() {
  static tbb::task_arena a(1);
  return a;
}

/// Wall time per iteration of each reported run, by benchmark name, for BM_GainRatios.
bench::RunTimes& timings() {
  static bench::RunTimes t;
  return t;
}

/// One untimed call of `body` first, for every implementation: the baselines run a fixed
/// single iteration, and without it they would be timed cold (caches, first-touch page
/// faults, the OcTree's node pool) while the calibrated vsep runs are warm.
template <class Body>
void timed(benchmark::State& state, const std::string& key, std::size_t items, Body&& body) {
  body();
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state)
    body();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  timings().record(key, state.iterations(), s);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * items));
  state.counters["us_per_viewpoint"] = 1e6 * s / static_cast<double>(state.iterations() * items);
}

/// The batch call of one of the fixture's evaluators in `threads` (arena() or one_thread()),
/// timed under `key`.
void exploration_batch(benchmark::State& state, const GainEvaluator& eval, const char* key,
                       tbb::task_arena& threads) {
  const Fixture& f = fixture();
  std::vector<double> out(f.xi.size());
  timed(state, key, f.xi.size(), [&] {
    threads.execute([&] { eval.exploration_gains(*f.grid, f.xi, out); });
    benchmark::DoNotOptimize(out.data());
  });
}

/// The same for the saliency gain.
void saliency_batch(benchmark::State& state, const char* key, tbb::task_arena& threads) {
  const Fixture& f = fixture();
  std::vector<double> out(f.xi.size());
  timed(state, key, f.xi.size(), [&] {
    threads.execute([&] { f.eval->saliency_gains(*f.grid, f.xi, out); });
    benchmark::DoNotOptimize(out.data());
  });
}

void BM_ExplorationGain_vsep(benchmark::State& state) {
  exploration_batch(state, *fixture().eval, "explo_vsep", arena());
}

// The same batch call on one thread: the per-core comparison with the 1-thread baselines.
void BM_ExplorationGain_vsep_1thread(benchmark::State& state) {
  exploration_batch(state, *fixture().eval, "explo_vsep_1thread", one_thread());
}

void BM_ExplorationGain_vsep_rays(benchmark::State& state) {
  exploration_batch(state, *fixture().eval_rays, "explo_vsep_rays", arena());
}

void BM_ExplorationGain_reference(benchmark::State& state) {
  const Fixture& f = fixture();
  double sum = 0.0;
  timed(state, "explo_reference", f.xi.size(), [&] {
    for (const State4& s : f.xi)
      sum += test::reference_exploration_gain(*f.grid, f.config, s);
  });
  benchmark::DoNotOptimize(sum);
}

void BM_ExplorationGain_octomap_nbvp(benchmark::State& state) {
  const Fixture& f = fixture();
  double sum = 0.0;
  timed(state, "explo_octomap", f.xi.size(), [&] {
    for (const State4& s : f.xi)
      sum += f.nbvp->gain(s);
  });
  benchmark::DoNotOptimize(sum);
}

void BM_ExplorationGain_octomap_nbvp_released(benchmark::State& state) {
  const Fixture& f = fixture();
  double sum = 0.0;
  timed(state, "explo_octomap_released", f.xi.size(), [&] {
    for (const State4& s : f.xi)
      sum += f.nbvp_released->gain(s);
  });
  benchmark::DoNotOptimize(sum);
}

void BM_SaliencyGain_vsep(benchmark::State& state) {
  saliency_batch(state, "sal_vsep", arena());
}

void BM_SaliencyGain_vsep_1thread(benchmark::State& state) {
  saliency_batch(state, "sal_vsep_1thread", one_thread());
}

void BM_SaliencyGain_reference(benchmark::State& state) {
  const Fixture& f = fixture();
  double sum = 0.0;
  timed(state, "sal_reference", f.xi.size(), [&] {
    for (const State4& s : f.xi)
      sum += test::reference_saliency_gain(*f.grid, f.config, s);
  });
  benchmark::DoNotOptimize(sum);
}

void BM_GainRatios(benchmark::State& state) {
  for (auto _ : state)
    benchmark::ClobberMemory();
  auto ratio = [&](const char* label, const std::string& slow, const std::string& fast,
                   double target) {
    const auto& t = timings();
    if (!t.contains(slow) || !t.contains(fast)) return;
    const double r = t.median(slow) / t.median(fast);
    state.counters[label] = r;
    const std::string goal =
        target > 0 ? "target " + std::to_string(static_cast<int>(target)) + "x" : "";
    std::printf("%-36s %7.1fx  %-12s (medians %.4g s / %.4g s per %zu viewpoints)\n", label, r,
                goal.c_str(), t.median(slow), t.median(fast), kViewpoints);
  };
  // Per core first (both on one thread): the primary figures. Then vsep on 2 threads against
  // the same 1-thread baselines, beside them.
  std::printf("per core (vsep on 1 thread, as the baselines):\n");
  ratio("explo_octomap_nbvp_over_vsep_1thread", "explo_octomap", "explo_vsep_1thread", 0);
  ratio("explo_octomap_released_over_vsep_1thread", "explo_octomap_released", "explo_vsep_1thread",
        0);
  ratio("explo_reference_over_vsep_1thread", "explo_reference", "explo_vsep_1thread", 0);
  ratio("saliency_reference_over_vsep_1thread", "sal_reference", "sal_vsep_1thread", 0);
  std::printf("vsep on %d threads against the same 1-thread baselines:\n", kThreads);
  ratio("explo_octomap_nbvp_over_vsep", "explo_octomap", "explo_vsep", 100);
  ratio("explo_reference_over_vsep", "explo_reference", "explo_vsep", 0);
  ratio("explo_vsep_rays_over_vsep", "explo_vsep_rays", "explo_vsep", 0);
  ratio("explo_octomap_nbvp_over_vsep_rays", "explo_octomap", "explo_vsep_rays", 0);
  ratio("explo_octomap_released_over_vsep", "explo_octomap_released", "explo_vsep", 0);
  ratio("saliency_reference_over_vsep", "sal_reference", "sal_vsep", 20);
  ratio("explo_vsep_1thread_over_vsep", "explo_vsep_1thread", "explo_vsep", 0);
}

void BM_ExplorationGainScaling(benchmark::State& state, int impl) {
  const int r_mm = static_cast<int>(state.range(0));
  const Fixture& f = scaling_fixture(r_mm);
  std::vector<double> out(f.xi.size());
  // The planner's path: the grid prepared once per plan (not timed), a batch of viewpoints.
  const PreparedGrid prepared(*f.grid);
  double sum = 0.0;
  static const char* const kImpl[] = {"vsep1", "reference", "octomap"};
  timed(state, std::string("scaling_") + kImpl[impl] + "_" + std::to_string(r_mm), f.xi.size(),
        [&] {
          if (impl == 0) {  // one thread: the scaling of the kernel, not of the thread pool
            one_thread().execute([&] { f.eval->exploration_gains(prepared, f.xi, out); });
            sum += out[0];
          } else if (impl == 1) {
            for (const State4& s : f.xi)
              sum += test::reference_exploration_gain(*f.grid, f.config, s);
          } else {
            for (const State4& s : f.xi)
              sum += f.nbvp->gain(s);
          }
        });
  benchmark::DoNotOptimize(sum);
}

BENCHMARK(BM_ExplorationGain_vsep)
    ->Name("BM_ExplorationGain/vsep")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExplorationGain_vsep_1thread)
    ->Name("BM_ExplorationGain/vsep_1thread")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExplorationGain_vsep_rays)
    ->Name("BM_ExplorationGain/vsep_rays")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExplorationGain_reference)
    ->Name("BM_ExplorationGain/reference")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_ExplorationGain_octomap_nbvp)
    ->Name("BM_ExplorationGain/octomap_nbvp")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_ExplorationGain_octomap_nbvp_released)
    ->Name("BM_ExplorationGain/octomap_nbvp_released")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_SaliencyGain_vsep)
    ->Name("BM_SaliencyGain/vsep")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SaliencyGain_vsep_1thread)
    ->Name("BM_SaliencyGain/vsep_1thread")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SaliencyGain_reference)
    ->Name("BM_SaliencyGain/reference")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK(BM_GainRatios)->Iterations(1)->Repetitions(1);
BENCHMARK_CAPTURE(BM_ExplorationGainScaling, vsep_1thread, 0)
    ->Arg(200)
    ->Arg(100)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ExplorationGainScaling, reference, 1)
    ->Arg(200)
    ->Arg(100)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_ExplorationGainScaling, octomap_nbvp, 2)
    ->Arg(200)
    ->Arg(100)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace vsep
