// vsep compare --scenes FILE... --planners vsep nbvp --seeds 5 --out DIR [--config FILE ...]
//              [--set key.path=value ...]
//
// Every (scene, planner, seed) mission, several at a time (one core each), then
// DIR/summary.json (mean and sample standard deviation per scene x planner), DIR/summary.md
// (the table), DIR/fig4.png (N_V and N_V/N_C per scene and planner with error bars, the
// layout of the paper's Fig. 4) and DIR/explored_over_time.png. Each mission's own outputs
// are in DIR/<scene>/<planner>_seed<N>/ as `vsep run` writes them.
//
// Protocol "paired" (default, the paper's 300 s versus 400 s): NBVP flies first and ends when
// exploration is done (or at the config's endurance); VSEP then gets `vsep_time_ratio` times
// NBVP's mission time of the same scene and seed as its endurance. Protocol "fixed": every
// mission uses the config's endurance.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "images.hpp"
#include "plots.hpp"
#include "run_support.hpp"
#include "vsep/io/mission_config.hpp"
#include "vsep/io/mission_report.hpp"
#include "vsep/io/scene_file.hpp"

namespace vsep::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CompareOptions {
  std::vector<std::string> scenes;
  std::vector<std::string> planners{"vsep", "nbvp"};
  int seeds = 5;
  uint64_t first_seed = 1;
  std::string out = "vsep_compare";
  std::vector<std::string> configs;  // --config, in order: later files override earlier ones
  std::vector<std::string> sets;     // --set key.path=value over the config
  std::string protocol = "paired";
  double vsep_time_ratio = 4.0 / 3.0;
  int jobs = 0;  // 0: one per core
  int saliency_frames = 0;
};

/// Metrics summarised per scene x planner (keys of metrics.json; planning_ms.* nested).
const char* const kSummaryKeys[] = {"nv_mean",
                                    "nv_per_frame_pct",
                                    "nv_mean_map_salient",
                                    "label_precision",
                                    "label_recall",
                                    "label_recall_seen",
                                    "camera_frames",
                                    "mission_time_s",
                                    "explored_fraction",
                                    "explored_reachable",
                                    "explored_observable",
                                    "path_length_m",
                                    "planning_ms.mean",
                                    "planning_ms.p95",
                                    "planning_ms.max",
                                    "iterations",
                                    "exploration_phase_s",
                                    "saliency_driven_phase_s",
                                    "sim_over_wall",
                                    "nv_per_frame_pct_exploration_phase",
                                    "nv_per_frame_pct_saliency_driven_phase"};

/// j[key], with "a.b" for j["a"]["b"].
const json& at(const json& j, const std::string& key) {
  const auto dot = key.find('.');
  if (dot == std::string::npos) return j.at(key);
  return j.at(key.substr(0, dot)).at(key.substr(dot + 1));
}

struct Stat {
  double mean = 0.0, stdev = 0.0;
};
Stat stat(const std::vector<double>& v) {
  Stat s;
  if (v.empty()) return s;
  for (double x : v)
    s.mean += x;
  s.mean /= static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0.0;
    for (double x : v)
      ss += (x - s.mean) * (x - s.mean);
    s.stdev = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return s;
}

struct Job {
  std::size_t scene = 0;
  std::string planner;
  uint64_t seed = 0;
  fs::path dir;
  json result;  // metrics.json, or {"error": ...}
};

/// Runs `work(i)` for i in [0, n) on `jobs` threads.
template <class F>
void parallel(std::size_t n, int jobs, F&& work) {
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, jobs); ++t)
    pool.emplace_back([&] {
      for (std::size_t i; (i = next.fetch_add(1)) < n;)
        work(i);
    });
  for (std::thread& t : pool)
    t.join();
}

int run_compare(const CompareOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const int jobs =
      o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const MissionConfig base = io::load_mission_configs(o.configs, o.sets);
  std::vector<sim::SceneSpec> specs;
  std::vector<std::unique_ptr<sim::World>> worlds;
  for (const std::string& s : o.scenes) {
    specs.push_back(io::load_scene(s));
    worlds.push_back(std::make_unique<sim::World>(specs.back()));
  }
  const bool paired = o.protocol == "paired" &&
                      std::find(o.planners.begin(), o.planners.end(), "nbvp") != o.planners.end();
  std::fprintf(stderr,
               "vsep compare: %zu scenes x %zu planners x %d seeds, %d at a time, protocol %s\n",
               specs.size(), o.planners.size(), o.seeds, jobs, paired ? "paired" : "fixed");

  std::vector<std::vector<VoxelKey>> observable(specs.size());
  parallel(specs.size(), jobs,
           [&](std::size_t i) { observable[i] = observable_voxels(*worlds[i], base); });
  for (std::size_t i = 0; i < specs.size(); ++i)
    std::fprintf(stderr, "  %s: %zu observable voxels\n", specs[i].name.c_str(),
                 observable[i].size());

  std::vector<Job> all;
  for (std::size_t s = 0; s < specs.size(); ++s)
    for (const std::string& p : o.planners)
      for (int k = 0; k < o.seeds; ++k) {
        Job j;
        j.scene = s;
        j.planner = p;
        j.seed = o.first_seed + static_cast<uint64_t>(k);
        j.dir = fs::path(o.out) / specs[s].name / (p + "_seed" + std::to_string(j.seed));
        all.push_back(j);
      }
  std::mutex mutex;
  std::size_t done = 0;
  auto run_job = [&](Job& j, double endurance_s) {
    RunSpec r;
    r.world = worlds[j.scene].get();
    r.scene_name = specs[j.scene].name;
    r.scene_file = o.scenes[j.scene];
    r.planner = j.planner;
    r.out = j.dir;
    r.saliency_frames = o.saliency_frames;
    r.config = base;
    r.config.engine.planner.mode = j.planner == "nbvp" ? PlannerMode::kNbvp : PlannerMode::kVsep;
    r.config.engine.planner.seed = j.seed;
    r.config.engine.planner.endurance_s = endurance_s;
    r.config.engine.threads = jobs > 1 ? 1 : 0;
    std::string line;
    try {
      const RunOutcome out = run_and_write(r, observable[j.scene]);
      j.result = out.json;
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "%s %s seed %llu: nv_mean %.1f, %.0f s (%s), explored %.1f %% of observable, "
                    "%.1fx real time",
                    r.scene_name.c_str(), j.planner.c_str(),
                    static_cast<unsigned long long>(j.seed), out.metrics.nv_mean,
                    out.metrics.mission_time_s, out.json["end"].get<std::string>().c_str(),
                    100.0 * out.metrics.explored_observable, out.metrics.sim_over_wall);
      line = buf;
    } catch (const std::exception& e) {
      j.result = {{"error", e.what()}};
      line = r.scene_name + " " + j.planner + " seed " + std::to_string(j.seed) +
             ": FAILED: " + e.what();
    }
    const std::lock_guard lock(mutex);
    ++done;
    std::fprintf(stderr, "  [%zu/%zu] %s\n", done, all.size(), line.c_str());
  };

  // NBVP first when paired, so VSEP's endurance can follow from it.
  std::vector<std::size_t> first, second;
  for (std::size_t i = 0; i < all.size(); ++i)
    (paired && all[i].planner != "nbvp" ? second : first).push_back(i);
  const double endurance = base.engine.planner.endurance_s;
  parallel(first.size(), jobs, [&](std::size_t i) { run_job(all[first[i]], endurance); });
  parallel(second.size(), jobs, [&](std::size_t i) {
    Job& j = all[second[i]];
    double e = endurance;
    for (const Job& n : all)
      if (n.planner == "nbvp" && n.scene == j.scene && n.seed == j.seed &&
          n.result.contains("mission_time_s"))
        e = o.vsep_time_ratio * n.result["mission_time_s"].get<double>();
    run_job(j, e);
  });

  // Summary.
  json summary;
  summary["protocol"] = paired ? "paired" : "fixed";
  summary["vsep_time_ratio"] = paired ? o.vsep_time_ratio : 0.0;
  summary["config"] = o.configs.empty() ? std::string("defaults (Table I)") : join(o.configs);
  summary["set"] = o.sets;
  summary["seeds"] = o.seeds;
  summary["first_seed"] = o.first_seed;
  summary["entries"] = json::array();
  summary["runs"] = json::array();
  bool failed = false;
  std::map<std::pair<std::size_t, std::string>, std::map<std::string, Stat>> stats;
  for (std::size_t s = 0; s < specs.size(); ++s)
    for (const std::string& p : o.planners) {
      json e;
      e["scene"] = specs[s].name;
      e["planner"] = p;
      std::size_t n = 0;
      for (const Job& j : all)
        n += j.scene == s && j.planner == p && !j.result.contains("error") ? 1 : 0;
      for (const char* key : kSummaryKeys) {
        std::vector<double> v;  // a null (no saliency-driven phase) is left out
        for (const Job& j : all)
          if (j.scene == s && j.planner == p && !j.result.contains("error") &&
              !at(j.result, key).is_null())
            v.push_back(at(j.result, key).get<double>());
        const Stat st = stat(v);
        stats[{s, p}][key] = st;
        e[key] = v.empty() ? json{{"mean", nullptr}, {"std", nullptr}}
                           : json{{"mean", st.mean}, {"std", st.stdev}};
        if (v.size() != n) e[key]["runs"] = v.size();  // the runs that have the value
      }
      e["runs"] = n;
      summary["entries"].push_back(e);
    }
  for (const Job& j : all) {
    json r = j.result;
    r.erase("explored_over_time");
    r["dir"] = j.dir.string();
    if (j.result.contains("error")) {
      failed = true;
      r["scene"] = specs[j.scene].name;
      r["planner"] = j.planner;
      r["seed"] = j.seed;
    }
    summary["runs"].push_back(r);
  }
  // VSEP against NBVP per scene: the result of the paper's Fig. 4.
  const bool both = std::find(o.planners.begin(), o.planners.end(), "vsep") != o.planners.end() &&
                    std::find(o.planners.begin(), o.planners.end(), "nbvp") != o.planners.end();
  std::string md =
      "| scene | planner | nv_mean | nv_per_frame_pct | mission_time_s | explored (observable) | "
      "labels precision / recall | planning ms (mean / p95) |\n|---|---|---|---|---|---|---|---|\n";
  for (std::size_t s = 0; s < specs.size(); ++s)
    for (const std::string& p : o.planners) {
      const auto& st = stats[{s, p}];
      char buf[512];
      std::snprintf(
          buf, sizeof buf,
          "| %s | %s | %.1f ± %.1f | %.2f ± %.2f | %.0f ± %.0f | %.1f %% ± %.1f | %.2f / %.2f | "
          "%.1f / %.1f |\n",
          specs[s].name.c_str(), p.c_str(), st.at("nv_mean").mean, st.at("nv_mean").stdev,
          st.at("nv_per_frame_pct").mean, st.at("nv_per_frame_pct").stdev,
          st.at("mission_time_s").mean, st.at("mission_time_s").stdev,
          100.0 * st.at("explored_observable").mean, 100.0 * st.at("explored_observable").stdev,
          st.at("label_precision").mean, st.at("label_recall").mean, st.at("planning_ms.mean").mean,
          st.at("planning_ms.p95").mean);
      md += buf;
    }
  if (both) {
    summary["vsep_over_nbvp"] = json::array();
    md +=
        "\n| scene | nv_mean VSEP / NBVP | nv_per_frame_pct VSEP / NBVP | mission time VSEP / NBVP "
        "| both explored >= 95 % of the observable volume |\n|---|---|---|---|---|\n";
    for (std::size_t s = 0; s < specs.size(); ++s) {
      const auto& v = stats[{s, "vsep"}];
      const auto& n = stats[{s, "nbvp"}];
      const double nv =
          n.at("nv_mean").mean > 0 ? v.at("nv_mean").mean / n.at("nv_mean").mean : 0.0;
      const double pf = n.at("nv_per_frame_pct").mean > 0
                            ? v.at("nv_per_frame_pct").mean / n.at("nv_per_frame_pct").mean
                            : 0.0;
      const double t = v.at("mission_time_s").mean / std::max(1e-9, n.at("mission_time_s").mean);
      bool explored = true;
      for (const Job& j : all)
        if (j.scene == s &&
            (j.result.contains("error") || j.result["explored_observable"].get<double>() < 0.95))
          explored = false;
      summary["vsep_over_nbvp"].push_back({{"scene", specs[s].name},
                                           {"nv_mean_ratio", nv},
                                           {"nv_per_frame_pct_ratio", pf},
                                           {"mission_time_ratio", t},
                                           {"all_explored_95", explored}});
      char buf[256];
      std::snprintf(buf, sizeof buf, "| %s | %.2f | %.2f | %.2f | %s |\n", specs[s].name.c_str(),
                    nv, pf, t, explored ? "yes" : "no");
      md += buf;
    }
  }
  const fs::path dir = o.out;
  fs::create_directories(dir);
  io::write_text_atomic(dir / "summary.json", summary.dump(2) + "\n");
  io::write_text_atomic(dir / "summary.md", md);

  // Plots.
  std::vector<BarGroup> nv, pct;
  for (std::size_t s = 0; s < specs.size(); ++s) {
    BarGroup a{specs[s].name, {}, {}}, b{specs[s].name, {}, {}};
    for (const std::string& p : o.planners) {
      a.mean.push_back(stats[{s, p}]["nv_mean"].mean);
      a.stdev.push_back(stats[{s, p}]["nv_mean"].stdev);
      b.mean.push_back(stats[{s, p}]["nv_per_frame_pct"].mean);
      b.stdev.push_back(stats[{s, p}]["nv_per_frame_pct"].stdev);
    }
    nv.push_back(a);
    pct.push_back(b);
  }
  const cv::Mat fig4 = tile(
      {bar_chart("Mean views per ground-truth salient voxel", "N_V", o.planners, nv),
       bar_chart("Views per salient voxel over camera frames", "N_V / N_C (%)", o.planners, pct)},
      1);
  std::vector<cv::Mat> curves;
  for (std::size_t s = 0; s < specs.size(); ++s) {
    std::vector<Line> lines;
    for (const Job& j : all) {
      if (j.scene != s || !j.result.contains("explored_over_time")) continue;
      Line l;
      l.series = static_cast<int>(std::find(o.planners.begin(), o.planners.end(), j.planner) -
                                  o.planners.begin());
      l.thickness = 1;
      for (const auto& p : j.result["explored_over_time"])
        l.points.push_back({p[0].get<double>(), 100.0 * p[1].get<double>()});
      lines.push_back(l);
    }
    curves.push_back(line_chart(specs[s].name + ": explored fraction of V^E", "mission time (s)",
                                "explored (%)", lines, o.planners));
  }
  std::vector<fs::path> pictures{dir / "fig4.png", dir / "explored_over_time.png"};
  write_image(pictures[0], fig4);
  write_image(pictures[1], tile(curves, 3));

  std::printf("%s", md.c_str());
  std::printf("wrote %s, %s, %s, %s and one directory per mission under %s (%.0f s wall)\n",
              (dir / "summary.json").string().c_str(), (dir / "summary.md").string().c_str(),
              pictures[0].string().c_str(), pictures[1].string().c_str(), dir.string().c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
  if (failed) std::fprintf(stderr, "some missions failed; see \"error\" in summary.json\n");
  return failed ? 1 : 0;
}

}  // namespace

void add_compare(CLI::App& app, Runner& run) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Fly every scene x planner x seed and summarise (the paper's Fig. 4)");
  cmd->add_option("--scenes", o->scenes, "scene files")->required()->check(CLI::ExistingFile);
  cmd->add_option("--planners", o->planners, "planners (vsep, nbvp)")
      ->check(CLI::IsMember({"vsep", "nbvp"}))
      ->capture_default_str();
  cmd->add_option("--seeds", o->seeds, "seeds per scene and planner")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--first-seed", o->first_seed, "seeds are first-seed, first-seed + 1, ...")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--config", o->configs,
                  "mission config (data/configs/*.yaml); repeatable, later files override "
                  "earlier ones")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets,
                  "override a config value, key.path=value as in a config file "
                  "(e.g. planner.saliency.n_max=300); repeatable");
  cmd->add_option(
         "--protocol", o->protocol,
         "paired: VSEP flies vsep-time-ratio x NBVP's mission time; fixed: the config's endurance")
      ->check(CLI::IsMember({"paired", "fixed"}))
      ->capture_default_str();
  cmd->add_option("--vsep-time-ratio", o->vsep_time_ratio,
                  "VSEP endurance over NBVP's mission time (paired)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--jobs", o->jobs, "missions at a time (0: one per core)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--saliency-frames", o->saliency_frames, "saliency images to write per mission")
      ->capture_default_str();
  cmd->callback([o, &run] { run = [o] { return run_compare(*o); }; });
}

}  // namespace vsep::cli
