// vsep compare --scenes FILE... --planners vsep nbvp --seeds 5 --out DIR [--config FILE ...]
//              [--set key.path=value ...] [--backend local|slurm|list]
// vsep compare --collect DIR [--resubmit-failed]
//
// Every (scene, planner, seed) mission, then DIR/summary.json (mean and sample standard
// deviation per scene x planner), DIR/summary.md (the table), DIR/fig4.png (N_V and N_V/N_C per
// scene and planner with error bars, the layout of the paper's Fig. 4) and
// DIR/explored_over_time.png. Each mission's own outputs are in DIR/<scene>/<planner>_seed<N>/
// as `vsep run` writes them, complete or absent.
//
// DIR/compare.json holds the comparison's arguments and its missions; DIR/missions.txt has one
// line per mission, the exact `vsep run` command. Where the missions run:
//   local  (default) several at a time on this machine, one core each;
//   slurm  one `sbatch --array` job per phase (docs/cluster.md), then wait (or --no-wait) and
//          collect;
//   list   write the list and stop: run the lines with any tool, then --collect.
// --collect DIR builds the summary from the missions' own outputs, however they ran; since
// missions are deterministic per seed, it equals a local run's except in wall-clock fields.
//
// Protocol "paired" (default, the paper's 300 s versus 400 s): NBVP flies first (phase 1) and
// ends when exploration is done (or at the config's endurance); VSEP then (phase 2) gets
// `vsep_time_ratio` times NBVP's mission time of the same scene and seed as its endurance
// (`vsep run --endurance-of`). Protocol "fixed": every mission uses the config's endurance,
// all in phase 1.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "compare_plan.hpp"
#include "compare_slurm.hpp"
#include "images.hpp"
#include "plots.hpp"
#include "run_support.hpp"
#include "slurm.hpp"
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
  std::string backend = "local";
  std::string partition;                // slurm
  std::vector<std::string> slurm_opts;  // slurm: further sbatch options
  bool no_wait = false;                 // slurm: submit and return
  std::string collect;                  // --collect DIR
  bool resubmit_failed = false;         // with --collect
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

// ---------------------------------------------------------------------------------------------
// The summary, from the missions' own outputs.

/// Why missions have no outputs, when it is known (local runs: the exception's message).
using KnownErrors = std::map<std::size_t, std::string>;

int collect(const Plan& p, const KnownErrors& known, std::chrono::steady_clock::time_point wall0) {
  const fs::path& dir = p.out;
  const std::vector<Submission> subs = read_submissions(p);
  std::set<std::string> queued;
  if (!subs.empty()) {
    try {
      queued = queued_tasks(subs);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "  (cannot ask Slurm which missions are still queued: %s)\n", e.what());
    }
  }
  const std::vector<std::string> task_of = latest_tasks(subs, p.missions.size());
  std::vector<json> results(p.missions.size());  // metrics.json, or {"error": ...}
  bool failed = false;
  for (std::size_t i = 0; i < p.missions.size(); ++i) {
    const MissionSpec& m = p.missions[i];
    const auto known_error = known.find(i);  // before the files: an earlier run's are stale
    if (known_error == known.end() && p.complete(m)) {
      results[i] = io::read_json(p.mission_dir(m) / "metrics.json");
      continue;
    }
    failed = true;
    json& r = results[i];
    r["scene"] = p.scene_names[m.scene];
    r["planner"] = m.planner;
    r["seed"] = m.seed;
    if (known_error != known.end()) {
      r["error"] = known_error->second;
    } else if (const std::string& task = task_of[i]; !task.empty()) {
      r["slurm_task"] = task;
      r["log"] = log_of(p, task).lexically_relative(p.out).string();  // as "dir" is
      r["error"] = queued.count(task) ? "still queued or running"
                                      : "no outputs: " + read_log(log_of(p, task)).reason;
    } else {
      r["error"] = "no outputs (not run, or it failed): run " + command_line(m.command);
    }
  }

  json summary;
  summary["protocol"] = p.paired ? "paired" : "fixed";
  summary["vsep_time_ratio"] = p.vsep_time_ratio;
  summary["config"] = p.configs.empty() ? std::string("defaults (Table I)") : join(p.configs);
  summary["set"] = p.sets;
  summary["seeds"] = p.seeds;
  summary["first_seed"] = p.first_seed;
  summary["entries"] = json::array();
  summary["runs"] = json::array();
  std::map<std::pair<std::size_t, std::string>, std::map<std::string, Stat>> stats;
  auto ok = [&](std::size_t i) { return !results[i].contains("error"); };
  for (std::size_t s = 0; s < p.scenes.size(); ++s)
    for (const std::string& planner : p.planners) {
      json e;
      e["scene"] = p.scene_names[s];
      e["planner"] = planner;
      std::size_t n = 0;
      for (std::size_t i = 0; i < p.missions.size(); ++i)
        n += p.missions[i].scene == s && p.missions[i].planner == planner && ok(i) ? 1 : 0;
      for (const char* key : kSummaryKeys) {
        std::vector<double> v;  // a null (no saliency-driven phase) is left out
        for (std::size_t i = 0; i < p.missions.size(); ++i)
          if (p.missions[i].scene == s && p.missions[i].planner == planner && ok(i) &&
              !at(results[i], key).is_null())
            v.push_back(at(results[i], key).get<double>());
        const Stat st = stat(v);
        stats[{s, planner}][key] = st;
        e[key] = v.empty() ? json{{"mean", nullptr}, {"std", nullptr}}
                           : json{{"mean", st.mean}, {"std", st.stdev}};
        if (v.size() != n) e[key]["runs"] = v.size();  // the runs that have the value
      }
      e["runs"] = n;
      summary["entries"].push_back(e);
    }
  // In the plan's order (scene, planner, seed) rather than the order they flew in.
  std::vector<std::size_t> order(p.missions.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = i;
  auto rank = [&](std::size_t i) {
    const MissionSpec& m = p.missions[i];
    const auto pl = std::find(p.planners.begin(), p.planners.end(), m.planner) - p.planners.begin();
    return std::tuple(m.scene, pl, m.seed);
  };
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return rank(a) < rank(b); });
  for (std::size_t i : order) {
    json r = results[i];
    r.erase("explored_over_time");
    r["dir"] = p.missions[i].dir;  // relative to the summary's directory
    summary["runs"].push_back(r);
  }
  // VSEP against NBVP per scene: the result of the paper's Fig. 4.
  const bool both = std::find(p.planners.begin(), p.planners.end(), "vsep") != p.planners.end() &&
                    std::find(p.planners.begin(), p.planners.end(), "nbvp") != p.planners.end();
  std::string md =
      "| scene | planner | nv_mean | nv_per_frame_pct | mission_time_s | explored (observable) | "
      "labels precision / recall | planning ms (mean / p95) |\n|---|---|---|---|---|---|---|---|\n";
  for (std::size_t s = 0; s < p.scenes.size(); ++s)
    for (const std::string& planner : p.planners) {
      const auto& st = stats[{s, planner}];
      char buf[512];
      std::snprintf(
          buf, sizeof buf,
          "| %s | %s | %.1f ± %.1f | %.2f ± %.2f | %.0f ± %.0f | %.1f %% ± %.1f | %.2f / %.2f | "
          "%.1f / %.1f |\n",
          p.scene_names[s].c_str(), planner.c_str(), st.at("nv_mean").mean, st.at("nv_mean").stdev,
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
    for (std::size_t s = 0; s < p.scenes.size(); ++s) {
      const auto& v = stats[{s, "vsep"}];
      const auto& n = stats[{s, "nbvp"}];
      const double nv =
          n.at("nv_mean").mean > 0 ? v.at("nv_mean").mean / n.at("nv_mean").mean : 0.0;
      const double pf = n.at("nv_per_frame_pct").mean > 0
                            ? v.at("nv_per_frame_pct").mean / n.at("nv_per_frame_pct").mean
                            : 0.0;
      const double t = v.at("mission_time_s").mean / std::max(1e-9, n.at("mission_time_s").mean);
      bool explored = true;
      for (std::size_t i = 0; i < p.missions.size(); ++i)
        if (p.missions[i].scene == s &&
            (!ok(i) || results[i]["explored_observable"].get<double>() < 0.95))
          explored = false;
      summary["vsep_over_nbvp"].push_back({{"scene", p.scene_names[s]},
                                           {"nv_mean_ratio", nv},
                                           {"nv_per_frame_pct_ratio", pf},
                                           {"mission_time_ratio", t},
                                           {"all_explored_95", explored}});
      char buf[256];
      std::snprintf(buf, sizeof buf, "| %s | %.2f | %.2f | %.2f | %s |\n", p.scene_names[s].c_str(),
                    nv, pf, t, explored ? "yes" : "no");
      md += buf;
    }
  }
  if (failed) {
    md += "\n| failed mission | Slurm task | log | why |\n|---|---|---|---|\n";
    for (std::size_t i : order)
      if (!ok(i)) {
        const json& r = results[i];
        md += "| " + r["scene"].get<std::string>() + " " + r["planner"].get<std::string>() +
              " seed " + std::to_string(r["seed"].get<uint64_t>()) + " | " +
              r.value("slurm_task", std::string("-")) + " | " + r.value("log", std::string("-")) +
              " | " + r["error"].get<std::string>() + " |\n";
      }
  }
  fs::create_directories(dir);
  io::write_text_atomic(dir / "summary.json", summary.dump(2) + "\n");
  io::write_text_atomic(dir / "summary.md", md);

  // Plots.
  std::vector<BarGroup> nv, pct;
  for (std::size_t s = 0; s < p.scenes.size(); ++s) {
    BarGroup a{p.scene_names[s], {}, {}}, b{p.scene_names[s], {}, {}};
    for (const std::string& planner : p.planners) {
      a.mean.push_back(stats[{s, planner}]["nv_mean"].mean);
      a.stdev.push_back(stats[{s, planner}]["nv_mean"].stdev);
      b.mean.push_back(stats[{s, planner}]["nv_per_frame_pct"].mean);
      b.stdev.push_back(stats[{s, planner}]["nv_per_frame_pct"].stdev);
    }
    nv.push_back(a);
    pct.push_back(b);
  }
  const cv::Mat fig4 = tile(
      {bar_chart("Mean views per ground-truth salient voxel", "N_V", p.planners, nv),
       bar_chart("Views per salient voxel over camera frames", "N_V / N_C (%)", p.planners, pct)},
      1);
  std::vector<cv::Mat> curves;
  for (std::size_t s = 0; s < p.scenes.size(); ++s) {
    std::vector<Line> lines;
    for (std::size_t i : order) {
      if (p.missions[i].scene != s || !results[i].contains("explored_over_time")) continue;
      Line l;
      l.series =
          static_cast<int>(std::find(p.planners.begin(), p.planners.end(), p.missions[i].planner) -
                           p.planners.begin());
      l.thickness = 1;
      for (const auto& pt : results[i]["explored_over_time"])
        l.points.push_back({pt[0].get<double>(), 100.0 * pt[1].get<double>()});
      lines.push_back(l);
    }
    curves.push_back(line_chart(p.scene_names[s] + ": explored fraction of V^E", "mission time (s)",
                                "explored (%)", lines, p.planners));
  }
  std::vector<fs::path> pictures{dir / "fig4.png", dir / "explored_over_time.png"};
  write_image(pictures[0], fig4);
  write_image(pictures[1], tile(curves, 3));

  std::printf("%s", md.c_str());
  std::printf("wrote %s, %s, %s, %s and one directory per mission under %s (%.0f s wall)\n",
              (dir / "summary.json").string().c_str(), (dir / "summary.md").string().c_str(),
              pictures[0].string().c_str(), pictures[1].string().c_str(), dir.string().c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
  if (failed)
    std::fprintf(stderr,
                 "some missions have no outputs; see \"error\" in summary.json and the table in "
                 "summary.md%s\n",
                 subs.empty() ? ""
                              : (" (vsep compare --collect " + dir.string() +
                                 " --resubmit-failed submits them again)")
                                    .c_str());
  return failed ? 1 : 0;
}

// ---------------------------------------------------------------------------------------------
// The backends.

/// An exclusive flock(2) on `file` (created), held for the object's life; throws when another
/// process holds it.
class DirLock {
 public:
  explicit DirLock(const fs::path& file) {
    fs::create_directories(file.parent_path());
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(file.string() + ": cannot open the lock file");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw std::runtime_error("another vsep compare is submitting to or waiting on " +
                               file.parent_path().parent_path().string() + " (" + file.string() +
                               " is locked); let it finish, or stop it first");
    }
  }
  ~DirLock() { ::close(fd_); }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

int run_local(const Plan& p, const CompareOptions& o, std::chrono::steady_clock::time_point wall0) {
  const int jobs =
      o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const MissionConfig base = io::load_mission_configs(p.configs, p.sets);
  std::vector<std::unique_ptr<sim::World>> worlds;
  for (const std::string& s : p.scenes)
    worlds.push_back(std::make_unique<sim::World>(io::load_scene(s)));
  std::fprintf(stderr,
               "vsep compare: %zu scenes x %zu planners x %d seeds, %d at a time, protocol %s\n",
               p.scenes.size(), p.planners.size(), p.seeds, jobs, p.paired ? "paired" : "fixed");

  std::vector<std::vector<VoxelKey>> observable(p.scenes.size());
  parallel(p.scenes.size(), jobs,
           [&](std::size_t i) { observable[i] = observable_voxels(*worlds[i], base); });
  for (std::size_t i = 0; i < p.scenes.size(); ++i)
    std::fprintf(stderr, "  %s: %zu observable voxels\n", p.scene_names[i].c_str(),
                 observable[i].size());

  std::mutex mutex;
  std::size_t done = 0;
  KnownErrors errors;
  // As `vsep run` with the mission's command would fly it (the same RunSpec and config).
  auto run_one = [&](std::size_t i) {
    const MissionSpec& m = p.missions[i];
    RunSpec r;
    r.world = worlds[m.scene].get();
    r.scene_name = p.scene_names[m.scene];
    r.scene_file = p.scenes[m.scene];
    r.planner = m.planner;
    r.out = p.mission_dir(m);
    r.saliency_frames = p.saliency_frames;
    r.config = base;
    r.config.engine.planner.mode = m.planner == "nbvp" ? PlannerMode::kNbvp : PlannerMode::kVsep;
    r.config.engine.planner.seed = m.seed;
    r.config.engine.threads = jobs > 1 ? 1 : 0;
    std::string line;
    try {
      if (m.phase == 2) {
        // Its NBVP mission flew in phase 1 of this run; if that failed, an earlier run's
        // outputs may still be in its directory, and they are not this comparison's.
        const MissionSpec& nbvp = p.missions[m.pair];
        std::string nbvp_error;
        {
          const std::lock_guard lock(mutex);  // phase 2's failures are written meanwhile
          if (const auto e = errors.find(m.pair); e != errors.end()) nbvp_error = e->second;
        }
        if (!nbvp_error.empty())
          throw std::runtime_error("the NBVP mission it is paired with (" + nbvp.dir +
                                   ") failed: " + nbvp_error);
        r.config.engine.planner.endurance_s =
            paired_endurance_s(p.mission_dir(nbvp), p.vsep_time_ratio);
      }
      const RunOutcome out = run_and_write(r, observable[m.scene]);
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "%s %s seed %llu: nv_mean %.1f, %.0f s (%s), explored %.1f %% of observable, "
                    "%.1fx real time",
                    r.scene_name.c_str(), m.planner.c_str(),
                    static_cast<unsigned long long>(m.seed), out.metrics.nv_mean,
                    out.metrics.mission_time_s, out.json["end"].get<std::string>().c_str(),
                    100.0 * out.metrics.explored_observable, out.metrics.sim_over_wall);
      line = buf;
    } catch (const std::exception& e) {
      line = r.scene_name + " " + m.planner + " seed " + std::to_string(m.seed) +
             ": FAILED: " + e.what();
      const std::lock_guard lock(mutex);
      errors[i] = e.what();
    }
    const std::lock_guard lock(mutex);
    ++done;
    std::fprintf(stderr, "  [%zu/%zu] %s\n", done, p.missions.size(), line.c_str());
  };
  for (int phase : {1, 2}) {
    std::vector<std::size_t> these;
    for (std::size_t i = 0; i < p.missions.size(); ++i)
      if (p.missions[i].phase == phase) these.push_back(i);
    parallel(these.size(), jobs, [&](std::size_t k) { run_one(these[k]); });
  }
  return collect(p, errors, wall0);
}

/// Submits the missions of `p` that have no outputs and are not queued; waits and collects
/// unless `no_wait`.
int run_slurm(const Plan& p, bool no_wait, std::chrono::steady_clock::time_point wall0) {
  const DirLock lock(p.out / "slurm" / "lock");  // one submitter per comparison at a time
  const std::vector<Submission> subs = read_submissions(p);
  const std::set<std::string> queued = queued_tasks(subs);
  const std::vector<std::string> task_of = latest_tasks(subs, p.missions.size());
  std::vector<std::size_t> todo, still_queued;
  std::size_t complete = 0;
  for (std::size_t i = 0; i < p.missions.size(); ++i) {
    if (p.complete(p.missions[i]))
      ++complete;
    else if (!task_of[i].empty() && queued.count(task_of[i]))
      still_queued.push_back(i);
    else
      todo.push_back(i);
  }
  std::fprintf(stderr,
               "vsep compare on Slurm: %zu missions, %zu complete (not run again), %zu still "
               "queued, %zu to submit\n",
               p.missions.size(), complete, still_queued.size(), todo.size());
  std::vector<std::string> jobs;
  if (!todo.empty()) jobs = submit(p, todo);
  if (no_wait) {
    std::printf("submitted; when the jobs are done: vsep compare --collect %s\n",
                p.out.string().c_str());
    return 0;
  }
  if (!jobs.empty() || !still_queued.empty()) {
    std::vector<std::string> all = jobs;
    for (const Submission& s : subs)
      all.push_back(s.job);
    std::vector<std::size_t> watch = todo;
    watch.insert(watch.end(), still_queued.begin(), still_queued.end());
    wait_for(p, all, watch);
  }
  return collect(p, {}, wall0);
}

int run_compare(const CompareOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (!o.collect.empty()) {
    const Plan p = read_plan(o.collect);
    if (!o.resubmit_failed) return collect(p, {}, wall0);
    // The mission commands write where the plan was made; a moved directory would never see
    // their outputs.
    const fs::path planned = p.cwd / p.written_out;
    std::error_code ec;
    if (!fs::equivalent(planned, p.out, ec))
      throw std::runtime_error(
          p.out.string() + " was planned as " + planned.string() +
          ", where its missions write; resubmit there, or plan it again here with vsep compare "
          "--backend slurm --out " +
          p.out.string() + " and the same arguments");
    Plan q = p;
    if (!o.partition.empty()) q.partition = o.partition;
    q.slurm_opts.insert(q.slurm_opts.end(), o.slurm_opts.begin(), o.slurm_opts.end());
    write_plan(q);  // the options the resubmission uses
    return run_slurm(q, o.no_wait, wall0);
  }
  if (o.scenes.empty()) throw std::runtime_error("--scenes: give at least one scene file");
  std::vector<std::string> names;
  for (const std::string& s : o.scenes) {
    names.push_back(io::load_scene(s).name);
    if (std::count(names.begin(), names.end(), names.back()) > 1)
      throw std::runtime_error("--scenes: two scenes are named \"" + names.back() +
                               "\"; their missions would share a directory");
  }
  Plan p;
  p.scenes = o.scenes;
  p.scene_names = names;
  p.planners = o.planners;
  p.configs = o.configs;
  p.sets = o.sets;
  p.seeds = o.seeds;
  p.first_seed = o.first_seed;
  p.paired = o.protocol == "paired" &&
             std::find(o.planners.begin(), o.planners.end(), "nbvp") != o.planners.end();
  p.vsep_time_ratio = p.paired ? o.vsep_time_ratio : 0.0;
  p.saliency_frames = o.saliency_frames;
  p.out = o.out;
  p.written_out = o.out;
  p.cwd = fs::current_path();
  p.partition = o.partition;
  p.slurm_opts = o.slurm_opts;
  add_missions(p);
  if (fs::exists(p.out / "compare.json")) {
    // The same comparison again: on Slurm it finishes what is missing, locally it flies all
    // again. Another comparison in the same directory is refused: their missions would mix.
    const Plan before = read_plan(p.out);
    if (before.arguments() != p.arguments())
      throw std::runtime_error(p.out.string() +
                               " holds a comparison with other arguments (compare.json); choose "
                               "another --out, or remove it");
  }
  write_plan(p);
  if (o.backend == "list") {
    std::printf("wrote %s (%zu missions, one vsep run per line%s) and %s\n",
                (p.out / "missions.txt").string().c_str(), p.missions.size(),
                p.paired ? "; the NBVP lines come first and must finish before the VSEP lines, "
                           "which read their mission time"
                         : "",
                (p.out / "compare.json").string().c_str());
    std::printf("run them with any tool, from %s, then: vsep compare --collect %s\n",
                p.cwd.string().c_str(), p.out.string().c_str());
    return 0;
  }
  if (o.backend == "slurm") return run_slurm(p, o.no_wait, wall0);
  return run_local(p, o, wall0);
}

}  // namespace

void add_compare(CLI::App& app, Runner& run) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Fly every scene x planner x seed and summarise (the paper's Fig. 4)");
  CLI::Option* scenes =
      cmd->add_option("--scenes", o->scenes, "scene files")->check(CLI::ExistingFile);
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
  cmd->add_option("--jobs", o->jobs, "local: missions at a time (0: one per core)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--saliency-frames", o->saliency_frames, "saliency images to write per mission")
      ->capture_default_str();
  cmd->add_option("--backend", o->backend,
                  "local: fly here; slurm: one sbatch --array job per phase (sbatch and squeue "
                  "on PATH); list: write DIR/missions.txt and stop")
      ->check(CLI::IsMember({"local", "slurm", "list"}))
      ->capture_default_str();
  cmd->add_option("--partition", o->partition, "slurm: the partition (default: the cluster's)");
  cmd->add_option("--slurm-opt", o->slurm_opts,
                  "slurm: a further sbatch option, e.g. --slurm-opt=--time=00:30:00 "
                  "--slurm-opt=--mem=2G; repeatable");
  cmd->add_flag("--no-wait", o->no_wait,
                "slurm: submit and return; vsep compare --collect DIR when the jobs are done");
  CLI::Option* collect = cmd->add_option(
      "--collect", o->collect,
      "build summary.json, summary.md and the figures of DIR from the missions' outputs, however "
      "they ran (the arguments are DIR/compare.json's)");
  cmd->add_flag("--resubmit-failed", o->resubmit_failed,
                "with --collect: submit the missions without outputs to Slurm again (nothing "
                "complete runs twice), wait and collect")
      ->needs(collect);
  collect->excludes(scenes);
  cmd->callback([o, &run, cmd] {
    if (o->collect.empty() && o->scenes.empty())
      throw CLI::RequiredError("--scenes (or --collect DIR)");
    if (!o->collect.empty())
      for (const char* name :
           {"--planners", "--seeds", "--first-seed", "--out", "--config", "--set", "--protocol",
            "--vsep-time-ratio", "--backend", "--saliency-frames", "--jobs"})
        if (cmd->count(name) > 0)
          throw CLI::ValidationError(name, "--collect takes the arguments from DIR/compare.json");
    const bool slurm = o->backend == "slurm" || o->resubmit_failed;
    for (const char* name : {"--partition", "--slurm-opt", "--no-wait"})
      if (cmd->count(name) > 0 && !slurm)
        throw CLI::ValidationError(name, "only with --backend slurm or --resubmit-failed");
    for (const std::string& opt : o->slurm_opts) {
      try {
        check_user_sbatch_option(opt);
      } catch (const std::invalid_argument& e) {
        throw CLI::ValidationError("--slurm-opt", e.what());
      }
    }
    run = [o] { return run_compare(*o); };
  });
}

}  // namespace vsep::cli
