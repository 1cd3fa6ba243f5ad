// vsep run --scene FILE --planner vsep|nbvp --seed N --out DIR [--config FILE ...]
//          [--set key.path=value ...] [--duration S | --endurance-of NBVP_DIR --endurance-ratio R]
//          [--cache DIR] [--threads N] [--quiet] [--record-bag FILE]
//
// Flies one simulated mission and writes DIR/metrics.json, trajectory.csv, iterations.csv,
// paths.csv, config.yaml, map.vsepmap, and pictures (see io/mission_report.hpp and
// print_outputs()).

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "run_support.hpp"
#include "vsep/io/mission_config.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/sim/metrics.hpp"
#include "vsep/sim/mission.hpp"
#ifdef VSEP_HAVE_ROS1
#include "vsep/ros1/bag_recorder.hpp"
#endif

namespace vsep::cli {
namespace {

namespace fs = std::filesystem;

struct RunOptions {
  std::string scene;
  std::string planner = "vsep";
  uint64_t seed = 1;
  std::string out = "vsep_run";
  std::vector<std::string> configs;  // --config, in order: later files override earlier ones
  std::vector<std::string> sets;     // --set key.path=value over the config
  double duration_s = 0.0;           // 0: the config's endurance
  std::string endurance_of;          // the paired protocol: R x this NBVP run's mission time
  double endurance_ratio = 0.0;
  int threads = 0;
  int saliency_frames = 4;
  bool quiet = false;
  std::string record_bag;  // write the mission as a ROS 1 bag (ros1/bag_recorder.hpp)
  std::string cache;       // where the observable-volume estimate is kept (empty: nowhere)
};

int run_mission(const RunOptions& o) {
  const sim::SceneSpec spec = io::load_scene(o.scene);
  const sim::World world(spec);
  RunSpec run;
  run.world = &world;
  run.scene_name = spec.name;
  run.scene_file = o.scene;
  run.planner = o.planner;
  run.out = o.out;
  run.saliency_frames = o.saliency_frames;
  run.progress = !o.quiet;
  MissionConfig& c = run.config;
  c = io::load_mission_configs(o.configs, o.sets);
  c.engine.planner.mode = o.planner == "nbvp" ? PlannerMode::kNbvp : PlannerMode::kVsep;
  c.engine.planner.seed = o.seed;
  c.engine.threads = o.threads;
  if (o.duration_s > 0.0) c.engine.planner.endurance_s = o.duration_s;
  if (!o.endurance_of.empty())
    c.engine.planner.endurance_s = paired_endurance_s(o.endurance_of, o.endurance_ratio);

  std::fprintf(
      stderr, "vsep run: scene %s (%s), planner %s, seed %llu, endurance %.0f s, r %.2f m%s%s\n",
      spec.name.c_str(), o.scene.c_str(), o.planner.c_str(),
      static_cast<unsigned long long>(o.seed), c.engine.planner.endurance_s,
      c.engine.map.resolution_m, o.configs.empty() ? "" : ", config ", join(o.configs).c_str());
  for (const std::string& set : o.sets)
    std::fprintf(stderr, "  --set %s\n", set.c_str());
#ifdef VSEP_HAVE_ROS1
  std::unique_ptr<ros1::BagRecorder> recorder;
  if (!o.record_bag.empty()) {
    const fs::path parent = fs::absolute(o.record_bag).parent_path();
    if (!fs::is_directory(parent))
      throw std::runtime_error("--record-bag " + o.record_bag + ": " + parent.string() +
                               " is not a directory");
    if (fs::is_directory(o.record_bag))
      throw std::runtime_error("--record-bag " + o.record_bag + " is a directory");
    const fs::path out_dir = fs::absolute(o.out).lexically_normal();
    const fs::path bag = fs::absolute(o.record_bag).lexically_normal();
    if (bag.string().rfind(out_dir.string() + "/", 0) == 0)
      throw std::runtime_error("--record-bag " + o.record_bag + " is inside --out " + o.out +
                               ", which the mission replaces as a whole; put the bag elsewhere");
    ros1::RecorderOptions ro;
    ro.file = o.record_bag;
    MissionConfig recorded = c;
    recorded.engine.map.bounds = world.bounds();
    recorder =
        std::make_unique<ros1::BagRecorder>(ro, recorded, io::to_yaml(recorded), world.bounds());
    run.observer = recorder->observer();
  }
#else
  if (!o.record_bag.empty())
    throw std::runtime_error(
        "--record-bag: this vsep was built without the ROS 1 parts; install them with "
        "scripts/install-deps.sh --ros and rebuild");
#endif
  // The observable volume is needed only for the metrics: estimated once the mission has
  // flown, so that the robot starts at once (issue 24). A --cache that cannot be made is
  // refused before the flight.
  if (!o.cache.empty()) {
    std::error_code ec;
    fs::create_directories(o.cache, ec);
    if (ec || !fs::is_directory(o.cache)) {
      std::string m = "--cache ";  // appended: GCC 12's -Wrestrict false positive
      m.append(o.cache).append(": cannot create it as a directory");
      if (ec) m.append(": ").append(ec.message());
      throw std::runtime_error(m);
    }
  }
  std::size_t observable_size = 0;
  const RunOutcome r = run_and_write(
      run,
      [&] {
        std::fprintf(stderr, "  the observable volume of the scene (for the explored share)...");
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<VoxelKey> v =
            observable_voxels_cached(world, c, o.cache, [&](const ObservableStats& s) {
              std::fprintf(
                  stderr,
                  "\r  the observable volume of the scene (for the explored share): "
                  "round %d, %zu of %zu lattice views scanned, %.0f s",
                  s.rounds, s.views_scanned, s.views,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            });
        std::fprintf(stderr, "\n");
        return v;
      },
      &observable_size);
#ifdef VSEP_HAVE_ROS1
  if (recorder) {
    const std::size_t n = recorder->finish();
    std::printf("recorded the mission as a ROS 1 bag: %s (%zu messages)\n", o.record_bag.c_str(),
                n);
  }
#endif
  std::printf("%s after %.1f s (simulated in %.1f s wall)\n",
              r.json["end"].get<std::string>().c_str(), r.metrics.mission_time_s, r.mission_wall_s);
  print_metrics(r.metrics, observable_size);
  std::printf("wrote:\n");
  for (const fs::path& p : r.written)
    std::printf("  %s\n", p.string().c_str());
  std::printf("look at %s (the map and the flown path) and %s\n",
              (fs::path(o.out) / "map_top.png").string().c_str(),
              (fs::path(o.out) / "metrics.json").string().c_str());
  return 0;
}

}  // namespace

void add_run(CLI::App& app, Runner& run) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Fly one simulated mission and write its results");
  cmd->add_option("--scene", o->scene, "scene file (data/scenes/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--planner", o->planner, "vsep or nbvp")
      ->check(CLI::IsMember({"vsep", "nbvp"}))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "random seed")->capture_default_str();
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--config", o->configs,
                  "mission config (data/configs/table1.yaml, sim.yaml); repeatable, later files "
                  "override earlier ones (e.g. --config sim.yaml --config sim_best_yaw.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets,
                  "override a config value, key.path=value as in a config file "
                  "(e.g. saliency.ior_clock=seconds); repeatable; config.yaml records the result");
  CLI::Option* duration =
      cmd->add_option("--duration", o->duration_s, "override the endurance (mission time), s")
          ->check(CLI::PositiveNumber);
  CLI::Option* ratio =
      cmd->add_option("--endurance-ratio", o->endurance_ratio,
                      "with --endurance-of: the endurance is this x that mission's time")
          ->check(CLI::PositiveNumber);
  cmd->add_option("--endurance-of", o->endurance_of,
                  "the paired protocol of vsep compare: the endurance is --endurance-ratio x the "
                  "mission time in this NBVP run directory's metrics.json")
      ->needs(ratio)
      ->excludes(duration);
  ratio->needs("--endurance-of");
  cmd->add_option("--threads", o->threads,
                  "worker threads (0: all cores); results do not depend on it")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--saliency-frames", o->saliency_frames, "saliency images to write")
      ->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "no progress line");
  cmd->add_option("--cache", o->cache,
                  "keep the scene's observable-volume estimate (for the explored share) in this "
                  "directory and reuse it when the scene's geometry and the config match");
  cmd->add_option("--record-bag", o->record_bag,
                  "also write the mission as a ROS 1 bag (depth, colour, camera info, /tf, "
                  "paths, map markers; vsep replay rebuilds the same map from it)");
  cmd->callback([o, &run] { run = [o] { return run_mission(*o); }; });
}

}  // namespace vsep::cli
