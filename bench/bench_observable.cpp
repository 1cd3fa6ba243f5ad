// The observable-volume estimate (sim/metrics.hpp, issue 24): the frontier method against the
// exhaustive scan of every lattice view, on the same scene in the same process.
//
// BM_ObservableEstimate/<method>/<scene>, wall-clock time (the scans run on every core),
// counters views (lattice views scanned) and voxels (the estimate's size). Frozen input:
// data/scenes/e_low.yaml with data/configs/sim.yaml, and a generated 30 x 20 x 5 m warehouse
// (seed 1) with data/configs/table1.yaml, whose exhaustive estimate takes minutes, so only
// the frontier method runs there. Do not change, or results stop being comparable.

#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <tuple>

#include "vsep/io/mission_config.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/io/scene_generator.hpp"
#include "vsep/sim/metrics.hpp"

namespace vsep {
namespace {

struct Input {
  std::unique_ptr<sim::World> world;
  MissionConfig mission;
};

const Input& input(const std::string& scene) {
  static const Input e_low{
      std::make_unique<sim::World>(
          io::load_scene(std::string(VSEP_SOURCE_DIR) + "/data/scenes/e_low.yaml")),
      io::load_mission_config(std::string(VSEP_SOURCE_DIR) + "/data/configs/sim.yaml")};
  static const Input warehouse{
      std::make_unique<sim::World>(
          io::parse_scene(io::generate_warehouse_yaml(io::WarehouseOptions{}), "warehouse.yaml")),
      io::load_mission_config(std::string(VSEP_SOURCE_DIR) + "/data/configs/table1.yaml")};
  return scene == "e_low" ? e_low : warehouse;
}

void BM_ObservableEstimate(benchmark::State& state, ObservableConfig::Method method,
                           const std::string& scene) {
  const Input& in = input(scene);
  ObservableConfig oc;
  oc.method = method;
  ObservableStats stats;
  std::size_t voxels = 0;
  for (auto _ : state) {
    const std::vector<VoxelKey> v = observable_voxels(*in.world, in.mission, oc, &stats);
    voxels = v.size();
    benchmark::DoNotOptimize(voxels);
  }
  state.counters["views"] = static_cast<double>(stats.views_scanned);
  state.counters["voxels"] = static_cast<double>(voxels);
}

[[maybe_unused]] const bool registered = [] {
  using M = ObservableConfig::Method;
  for (const auto& [name, method, scene] :
       {std::tuple{"frontier/e_low", M::kFrontier, "e_low"},
        std::tuple{"exhaustive/e_low", M::kExhaustive, "e_low"},
        std::tuple{"frontier/warehouse_30x20x5", M::kFrontier, "warehouse"}}) {
    const std::string n = std::string("BM_ObservableEstimate/") + name;
    const M m = method;
    const std::string s = scene;
    benchmark::RegisterBenchmark(n.c_str(),
                                 [=](benchmark::State& st) { BM_ObservableEstimate(st, m, s); })
        ->Unit(benchmark::kSecond)
        ->UseRealTime()
        ->Iterations(1);
  }
  return true;
}();

}  // namespace
}  // namespace vsep
