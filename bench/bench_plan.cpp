// One receding-horizon planner iteration (issue 7), with the fast gain kernels against the
// same iteration with NBVP-style gains.
//
//   build/bench/vsep_bench --benchmark_repetitions=3 --benchmark_filter='BM_PlanIteration'
//
// Frozen input: data/maps/arena_half.vsepmap (the half-explored arena written by
// gen_env_maps), planned from the flight's end (env_flight_end) with the planner config of
// the regression test (env_planner_config: Table I defaults, seed 7; mission time 80 s), no
// deadline. Every iteration uses a fresh Planner, so each repeats the same first iteration;
// every benchmark plans once untimed first, so all of them, baselines included, run warm.
//   vsep          VSEP mode, KernelGainSource (GainEvaluator) in a tbb::task_arena of 2 threads,
//                 built per iteration (its PreparedGrid, as Engine::plan builds one per plan)
//   vsep_1thread  the same on one thread: the per-core comparison with nbvp_octomap
//   nbvp_octomap  the released implementation's iteration on OctoMap, as modelled here: vsep's
//                 planner (the same two-layer VSEP iteration, its trees and collision checks on
//                 the vsep grid) with the gains computed the per-voxel way on one thread, as
//                 the authors' vseplanner (built on NBVP) computes them, on an OcTree of the map:
//                 exploration gain by NbvpOctomapGain (NBVP's gain(),
//                 tests/support/nbvp_octomap.hpp, lean variant), saliency gain by its
//                 saliency_gain() (NBVP has none; the same loop over the frustum's voxels, a
//                 line of sight per salient voxel only). Not "NBVP": NBVP has no second layer
//                 (that is nbvp_mode_octomap). Its gains differ from the kernels' in a few
//                 voxels, so its trees may differ slightly; the counters say how many nodes
//                 each iteration evaluated.
//   nbvp_octomap_gridsal  the same with the saliency gain by the exhaustive reference on our
//                 hashed grid instead of the OcTree (the baseline of record until 2026-12-20,
//                 kept for comparison: a hash probe per frustum voxel instead of an octree
//                 search).
//   nbvp_mode_octomap  an NBVP iteration as modelled here: vsep's planner in NBVP mode (the
//                 first layer only) with NBVP's per-voxel gain on the OcTree, one thread
//   nbvp_mode_vsep, nbvp_mode_vsep_1thread  the same NBVP-mode iteration with the kernels,
//                 2 threads and 1 (was vsep_nbvp_mode until 2026-12-25)
// BM_PlanIterationRatio prints the ratios of the medians (wall time): per core first (both on
// one thread), then vsep on 2 threads against the same 1-thread baselines.

#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "run_times.hpp"
#include "support/env_maps.hpp"
#include "support/gain_maps.hpp"
#include "support/gain_reference.hpp"
#include "support/nbvp_octomap.hpp"
#include "vsep/engine/kernel_gain_source.hpp"
#include "vsep/engine/planner/planner.hpp"
#include "vsep/io/map_file.hpp"

namespace vsep {
namespace {

constexpr int kThreads = 2;

/// NBVP-style gains, serial: both on the OcTree (NbvpOctomapGain), or the saliency gain by the
/// exhaustive reference on the grid.
enum class SaliencyBaseline { kOctree, kGridReference };

class NbvpOctomapGainSource final : public GainSource {
 public:
  NbvpOctomapGainSource(const test::NbvpOctomapGain& nbvp, const VoxelGrid& grid,
                        const GainConfig& config, SaliencyBaseline saliency)
      : nbvp_(&nbvp), grid_(&grid), config_(config), saliency_(saliency) {}
  void exploration_gains(std::span<const State4> views, std::span<double> out) const override {
    for (std::size_t i = 0; i < views.size(); ++i)
      out[i] = nbvp_->gain(views[i]);
  }
  void saliency_gains(std::span<const State4> views, std::span<double> out) const override {
    for (std::size_t i = 0; i < views.size(); ++i)
      out[i] = saliency_ == SaliencyBaseline::kOctree
                   ? nbvp_->saliency_gain(views[i])
                   : test::reference_saliency_gain(*grid_, config_, views[i]);
  }
  [[nodiscard]] bool any_salient() const override { return !grid_->salient_voxels().empty(); }

 private:
  const test::NbvpOctomapGain* nbvp_;
  const VoxelGrid* grid_;
  GainConfig config_;
  SaliencyBaseline saliency_;
};

struct PlanFixture {
  std::unique_ptr<VoxelGrid> grid;
  GainConfig config;
  std::unique_ptr<GainEvaluator> eval;
  std::unique_ptr<octomap::OcTree> tree;
  std::unique_ptr<test::NbvpOctomapGain> nbvp;
  State4 start;
};

const PlanFixture& plan_fixture() {
  static const PlanFixture f = [] {
    PlanFixture p;
    p.grid =
        std::make_unique<VoxelGrid>(io::load_map(test::env_map_path(test::EnvMap::kArenaHalf)));
    p.config = test::table_i_gain_config(p.grid->resolution());
    p.eval = std::make_unique<GainEvaluator>(p.config);
    p.tree = test::to_octree(*p.grid);
    p.nbvp = std::make_unique<test::NbvpOctomapGain>(*p.tree, *p.grid, p.config);
    p.start = test::env_flight_end(test::EnvMap::kArenaHalf);
    return p;
  }();
  return f;
}

/// Wall time per iteration of each reported run, by benchmark name, for BM_PlanIterationRatio.
bench::RunTimes& plan_timings() {
  static bench::RunTimes t;
  return t;
}

/// make_gains() builds the iteration's GainSource inside the timing, as Engine::plan does once
/// per plan (for KernelGainSource that is the PreparedGrid, a dense copy of the map; the
/// NBVP-style sources only keep pointers: their OcTree is the map).
template <class MakeGains>
void run_plan(benchmark::State& state, const std::string& key, PlannerMode mode,
              MakeGains&& make_gains, int threads, int yaw_candidates = 1) {
  const PlanFixture& f = plan_fixture();
  tbb::task_arena arena(threads);
  auto once = [&] {
    PlannerConfig config = test::env_planner_config(mode);
    config.saliency.yaw_candidates = yaw_candidates;
    config.saliency_driven.yaw_candidates = yaw_candidates;
    Planner planner(config);
    return arena.execute([&] {
      const auto gains = make_gains();
      return planner.plan(*f.grid, gains, f.start, test::kEnvMissionTimeS, no_deadline());
    });
  };
  PlanResult last = once();  // untimed: every implementation is timed warm
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    last = once();
    benchmark::DoNotOptimize(last.path.data());
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  plan_timings().record(key, state.iterations(), s);
  state.counters["nodes_TE"] = static_cast<double>(last.exploration_tree.size());
  state.counters["nodes_TS"] = static_cast<double>(last.saliency_tree.size());
  state.counters["exploration_ms"] = last.timings.exploration_ms;
  state.counters["saliency_ms"] = last.timings.saliency_ms;
  if (last.status != PlanStatus::kPathFound)
    state.SkipWithError(("plan failed: " + std::string(to_string(last.status))).c_str());
}

// The GainSources of the benchmarks, built per iteration by run_plan().
KernelGainSource kernel_gains() {
  const PlanFixture& f = plan_fixture();
  return {*f.eval, *f.grid};
}
NbvpOctomapGainSource nbvp_gains(SaliencyBaseline saliency) {
  const PlanFixture& f = plan_fixture();
  return {*f.nbvp, *f.grid, f.config, saliency};
}

void BM_PlanIteration_vsep(benchmark::State& state) {
  run_plan(state, "vsep", PlannerMode::kVsep, kernel_gains, kThreads);
}

// The same iteration with each T^S vertex the best of 8 yaws by eq. (11)
// (sim_best_yaw.yaml's yaw_candidates): the cost of the option.
void BM_PlanIteration_vsep_yaw8(benchmark::State& state) {
  run_plan(state, "vsep_yaw8", PlannerMode::kVsep, kernel_gains, kThreads, 8);
}

void BM_PlanIteration_vsep_1thread(benchmark::State& state) {
  run_plan(state, "vsep_1thread", PlannerMode::kVsep, kernel_gains, 1);
}

void BM_PlanIteration_nbvp_mode_vsep(benchmark::State& state) {
  run_plan(state, "nbvp_mode_vsep", PlannerMode::kNbvp, kernel_gains, kThreads);
}

void BM_PlanIteration_nbvp_mode_vsep_1thread(benchmark::State& state) {
  run_plan(state, "nbvp_mode_vsep_1thread", PlannerMode::kNbvp, kernel_gains, 1);
}

void BM_PlanIteration_nbvp_mode_octomap(benchmark::State& state) {
  run_plan(
      state, "nbvp_mode_octomap", PlannerMode::kNbvp,
      [] { return nbvp_gains(SaliencyBaseline::kOctree); }, 1);
}

void BM_PlanIteration_nbvp_octomap(benchmark::State& state) {
  run_plan(
      state, "nbvp_octomap", PlannerMode::kVsep,
      [] { return nbvp_gains(SaliencyBaseline::kOctree); }, 1);
}

void BM_PlanIteration_nbvp_octomap_gridsal(benchmark::State& state) {
  run_plan(
      state, "nbvp_octomap_gridsal", PlannerMode::kVsep,
      [] { return nbvp_gains(SaliencyBaseline::kGridReference); }, 1);
}

void BM_PlanIterationRatio(benchmark::State& state) {
  for (auto _ : state)
    benchmark::ClobberMemory();
  const auto& t = plan_timings();
  auto ratio = [&](const char* label, const char* slow, const char* fast) {
    if (!t.contains(slow) || !t.contains(fast)) return;
    const double r = t.median(slow) / t.median(fast);
    state.counters[std::string(slow) + "_over_" + fast] = r;  // a name=value without spaces
    std::printf("PlanIteration %-44s %7.1fx (medians %.4g s / %.4g s)\n", label, r, t.median(slow),
                t.median(fast));
  };
  std::printf("per core (every implementation on one thread):\n");
  ratio("nbvp_octomap / vsep_1thread", "nbvp_octomap", "vsep_1thread");
  ratio("nbvp_mode_octomap / nbvp_mode_vsep_1thread", "nbvp_mode_octomap",
        "nbvp_mode_vsep_1thread");
  ratio("nbvp_octomap_gridsal / vsep_1thread", "nbvp_octomap_gridsal", "vsep_1thread");
  std::printf("vsep on %d threads against the same 1-thread baselines:\n", kThreads);
  ratio("nbvp_octomap / vsep", "nbvp_octomap", "vsep");
  ratio("nbvp_mode_octomap / nbvp_mode_vsep", "nbvp_mode_octomap", "nbvp_mode_vsep");
  ratio("nbvp_octomap_gridsal / vsep", "nbvp_octomap_gridsal", "vsep");
  ratio("vsep_1thread / vsep", "vsep_1thread", "vsep");
  ratio("vsep_yaw8 / vsep", "vsep_yaw8", "vsep");
  if (t.contains("vsep"))
    std::printf("PlanIteration vsep %s 50 ms (median %.4g s)\n",
                t.median("vsep") < 0.050 ? "under" : "NOT under", t.median("vsep"));
}

BENCHMARK(BM_PlanIteration_vsep)
    ->Name("BM_PlanIteration/vsep")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanIteration_vsep_yaw8)
    ->Name("BM_PlanIteration/vsep_yaw8")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanIteration_vsep_1thread)
    ->Name("BM_PlanIteration/vsep_1thread")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanIteration_nbvp_mode_vsep)
    ->Name("BM_PlanIteration/nbvp_mode_vsep")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanIteration_nbvp_mode_vsep_1thread)
    ->Name("BM_PlanIteration/nbvp_mode_vsep_1thread")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanIteration_nbvp_octomap)
    ->Name("BM_PlanIteration/nbvp_octomap")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_PlanIteration_nbvp_octomap_gridsal)
    ->Name("BM_PlanIteration/nbvp_octomap_gridsal")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_PlanIteration_nbvp_mode_octomap)
    ->Name("BM_PlanIteration/nbvp_mode_octomap")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_PlanIterationRatio)->Name("BM_PlanIteration/ratio")->Iterations(1)->Repetitions(1);

}  // namespace
}  // namespace vsep
