// vsep run --scene FILE --planner vsep|nbvp --seed N --out DIR [--config FILE]

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "vsep/engine/metrics.hpp"
#include "vsep/engine/mission.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/io/scene_file.hpp"

namespace vsep::cli {
namespace {

struct RunOptions {
  std::string scene;
  std::string planner = "vsep";
  uint64_t seed = 1;
  std::string out;
  double duration_s = 300.0;
};

int run_mission(const RunOptions& o) {
  const sim::World world(io::load_scene(o.scene));
  MissionConfig c;
  c.engine.planner.mode = o.planner == "nbvp" ? PlannerMode::kNbvp : PlannerMode::kVsep;
  c.engine.planner.seed = o.seed;
  c.engine.planner.endurance_s = o.duration_s;
  Mission mission(world, c);
  const MissionResult r = mission.run([&](double t, double eps, PlanPhase phase) {
    std::fprintf(stderr, "\r t %6.1f s  explored %5.1f %%  %-16s", t, 100.0 * eps,
                 to_string(phase));
  });
  std::fprintf(stderr, "\n");
  const std::vector<VoxelKey> observable = observable_voxels(world, c);
  const MissionMetrics m = compute_metrics(world, r, c.engine.gains.camera, observable);
  std::printf("end: %s after %.1f s; frames %zu; iterations %zu; path %.1f m\n", to_string(r.end),
              r.mission_time_s, m.camera_frames, m.iterations, m.path_length_m);
  std::printf(
      "explored %.3f of V^E, %.3f of the reachable volume, %.3f of the observable volume (%zu "
      "voxels)\n",
      m.explored_fraction, m.explored_reachable, m.explored_observable, observable.size());
  std::printf(
      "nv_mean %.2f (%.2f %% of frames) over %zu ground-truth salient voxels (%zu seen); "
      "map-salient %zu: nv %.2f\n",
      m.nv_mean, m.nv_per_frame_pct, m.gt_salient_voxels, m.gt_salient_voxels_seen,
      m.map_salient_voxels, m.nv_mean_map_salient);
  std::printf(
      "planning ms: mean %.1f p95 %.1f max %.1f; exploration %.1f s, saliency-driven %.1f s; %.1fx "
      "real time\n",
      m.planning_ms.mean_ms, m.planning_ms.p95_ms, m.planning_ms.max_ms, m.exploration_phase_s,
      m.saliency_driven_phase_s, m.sim_over_wall);
  if (!o.out.empty()) {
    std::filesystem::create_directories(o.out);
    io::save_map(*r.map, std::filesystem::path(o.out) / "map.vsepmap");
  }
  return 0;
}

}  // namespace

void add_run(CLI::App& app, Runner& run) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Fly one simulated mission");
  cmd->add_option("--scene", o->scene, "scene file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--planner", o->planner, "vsep or nbvp")->check(CLI::IsMember({"vsep", "nbvp"}));
  cmd->add_option("--seed", o->seed, "random seed");
  cmd->add_option("--out", o->out, "output directory");
  cmd->add_option("--duration", o->duration_s, "mission time (endurance), s");
  cmd->callback([o, &run] { run = [o] { return run_mission(*o); }; });
}

}  // namespace vsep::cli
