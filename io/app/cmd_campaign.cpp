// vsep campaign --scenes N --seeds K --out DIR [--first-scene S] [--planners vsep,nbvp]
//               [--config FILE ...] [--set key=value ...] [--jobs J] [--timeout S]
//               [--repeat-every R] [--min-explored F] [--check-box X,Y,Z] [--recheck]
//
// A Monte Carlo campaign: N generated scenes (io/scene_generator.hpp, seeds S .. S + N - 1) x
// planners x K mission seeds, each mission a `vsep run` child process (so a crash or a hang
// is a finding, not the end of the campaign), with these invariants checked on every mission:
//   exit         the child exits 0 (not a signal, an error or a refused input);
//   hang         it finishes within --timeout seconds of wall time;
//   end          metrics.json names a stated end (endurance spent, exploration done,
//                saliency-driven phase complete); "stalled (no path)" — the planner found no
//                path --max-stalls times in a row, hovering between tries — is a violation;
//   collision    the planned paths (paths.csv: flown whole along straight segments, but for
//                the last, which the endurance may cut) and every frame's position keep the
//                planner's collision box (or --check-box) inside the bounds and off every
//                object of the true world, checked every 2 cm (sim::World::first_collision);
//   exploration  explored_observable >= --min-explored;
//   determinism  one mission in R is flown again with another thread count, and its
//                trajectory.csv, paths.csv and map.vsepmap must be byte-identical and its
//                metrics.json equal except in its wall-clock fields.
//
// DIR holds scenes/ (the scene files), cache/ (their observable volumes), missions/<scene>/
// <planner>_seed<k>/ (each run's outputs; logs in logs/), repeats/, verdicts/<mission>.json,
// campaign.json (the arguments), summary.md (failure rates per invariant and planner, and each
// violation with the command that repeats it) and summary.png (each scene's map from above,
// marked by its verdicts). Rerunning the same command resumes: missions with a verdict are not
// flown again (--recheck judges their outputs again). Exit code 1 when any invariant was
// violated.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "compare_plan.hpp"
#include "images.hpp"
#include "run_support.hpp"
#include "slurm.hpp"
#include "vsep/io/atomic_file.hpp"
#include "vsep/io/mission_config.hpp"
#include "vsep/io/mission_report.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/io/scene_generator.hpp"
#include "vsep/sim/world.hpp"

extern char** environ;

namespace vsep::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CampaignOptions {
  int scenes = 10;
  int seeds = 1;
  uint64_t first_scene = 1;
  std::vector<std::string> planners{"vsep", "nbvp"};
  std::vector<std::string> configs, sets;
  std::string out = "vsep_campaign";
  int jobs = 0;
  double timeout_s = 900.0;
  int repeat_every = 10;
  double min_explored = 0.95;
  bool recheck = false;           // judge the flown missions' outputs again
  std::vector<double> check_box;  // X, Y, Z, m; empty: the planner's collision box
};

/// The invariants, in the order summary.md lists them.
const std::vector<std::string> kInvariants{"exit",      "hang",        "end",
                                           "collision", "exploration", "determinism"};

/// Keys of metrics.json that hold wall-clock measurements (not part of the result).
const std::set<std::string> kWallClock{"planning_ms", "perception_ms", "sim_over_wall",
                                       "wall_time_s"};

struct Mission {
  std::size_t scene = 0;  // index into the campaign's scenes
  std::string planner;
  uint64_t seed = 0;
  std::string id;  // <scene>/<planner>_seed<k>
  bool repeat = false;
};

struct ChildResult {
  int exit_code = 0;  // 128 + N when killed by signal N
  bool timed_out = false;
  double wall_s = 0.0;
};

/// Runs argv with stdin /dev/null and stdout and stderr into `log`; SIGKILL after timeout_s.
ChildResult run_child(const std::vector<std::string>& argv, const fs::path& log, double timeout_s) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // Nothing else of ours (another worker's open temporary and its lock) goes to the child.
  posix_spawn_file_actions_addclosefrom_np(&actions, 3);
  std::vector<char*> args;
  for (const std::string& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = ::posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error(argv[0] + ": cannot run it: " + std::strerror(rc));
  ChildResult r;
  int status = 0;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) {
      const std::string why = std::strerror(errno);
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      throw std::runtime_error("waitpid: " + why);
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r.wall_s > timeout_s && !r.timed_out) {
      r.timed_out = true;
      ::kill(pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

/// The last non-empty line of a log (the error a failed run printed).
std::string last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line.find('\r') == std::string::npos) last = line;
  return last;
}

json strip_wall_clock(const json& j) {
  json out = j;
  for (const std::string& k : kWallClock)
    out.erase(k);
  return out;
}

/// How deep the box at p reaches into objects or out of the bounds: the least d (to 0.1 mm)
/// for which the box shrunk by d on each side is free.
double penetration_m(const sim::World& world, const Vec3d& p, const Vec3d& box) {
  double lo = 0.0, hi = 0.5 * box.minCoeff();
  if (!world.is_free(p, box - Vec3d::Constant(2 * hi))) return hi;
  while (hi - lo > 1e-4) {
    const double mid = 0.5 * (lo + hi);
    (world.is_free(p, box - Vec3d::Constant(2 * mid)) ? hi : lo) = mid;
  }
  return hi;
}

/// Checks the flown path of a finished mission against the true world; returns the
/// violation's description, or "".
std::string check_collisions(const sim::World& world, const fs::path& dir, const Vec3d& box) {
  // paths.csv: plan,waypoint,x_m,y_m,z_m,yaw_rad
  std::ifstream in(dir / "paths.csv");
  if (!in) return "paths.csv is missing";
  std::string line;
  std::getline(in, line);
  std::optional<Vec3d> prev;
  long prev_plan = -1;
  for (int row = 2; std::getline(in, line); ++row) {
    long plan = 0, waypoint = 0;
    double x = 0, y = 0, z = 0;
    if (std::sscanf(line.c_str(), "%ld,%ld,%lf,%lf,%lf", &plan, &waypoint, &x, &y, &z) != 5)
      return "paths.csv:" + std::to_string(row) + ": not a waypoint row";
    const Vec3d p(x, y, z);
    if (plan != prev_plan) prev.reset();
    const Vec3d from = prev ? *prev : p;
    if (const auto q = world.first_collision(from, p, box, 0.02, prev.has_value())) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "plan %ld, waypoint %ld: the collision box at [%.3f %.3f %.3f] leaves the "
                    "bounds or touches an object, %.1f mm deep",
                    plan, waypoint, q->x(), q->y(), q->z(), 1e3 * penetration_m(world, *q, box));
      return buf;
    }
    prev = p;
    prev_plan = plan;
  }
  for (const io::TrajectoryRow& f : io::read_trajectory_csv(dir / "trajectory.csv"))
    if (!world.is_free(f.state.position, box)) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "frame %zu: the robot's collision box at [%.3f %.3f %.3f] leaves the bounds "
                    "or touches an object, %.1f mm deep",
                    f.frame, f.state.position.x(), f.state.position.y(), f.state.position.z(),
                    1e3 * penetration_m(world, f.state.position, box));
      return buf;
    }
  return "";
}

struct Campaign {
  CampaignOptions o;
  fs::path dir;
  fs::path vsep;  // this executable
  std::vector<std::string> scene_names;
  std::vector<fs::path> scene_files;
  std::vector<std::unique_ptr<sim::World>> worlds;
  MissionConfig config;  // the missions' configuration
  Vec3d check_box;       // the box the collision invariant checks

  [[nodiscard]] std::vector<std::string> command(const Mission& m, const fs::path& out,
                                                 int threads) const {
    std::vector<std::string> c{vsep.string(),
                               "run",
                               "--scene",
                               scene_files[m.scene].string(),
                               "--planner",
                               m.planner,
                               "--seed",
                               std::to_string(m.seed),
                               "--out",
                               out.string(),
                               "--quiet",
                               "--saliency-frames",
                               "0",
                               "--threads",
                               std::to_string(threads),
                               "--cache",
                               (dir / "cache").string()};
    for (const std::string& f : o.configs) {
      c.push_back("--config");
      c.push_back(f);
    }
    for (const std::string& s : o.sets) {
      c.push_back("--set");
      c.push_back(s);
    }
    return c;
  }

  /// The verdict's identity fields, no violation yet.
  [[nodiscard]] json verdict(const Mission& m) const {
    return json{{"mission", m.id},
                {"scene", scene_names[m.scene]},
                {"planner", m.planner},
                {"seed", m.seed},
                {"command", command_line(command(m, dir / "missions" / m.id, 1))},
                {"violations", json::object()}};
  }

  /// Flies one mission (and its repeat) and checks every invariant.
  [[nodiscard]] json fly(const Mission& m) const {
    const fs::path out = dir / "missions" / m.id;
    const fs::path log = dir / "logs" / (m.id + ".log");
    fs::create_directories(log.parent_path());
    fs::create_directories(out.parent_path());
    json v = verdict(m);
    const ChildResult r = run_child(command(m, out, 1), log, o.timeout_s);
    v["wall_s"] = r.wall_s;
    if (r.timed_out) {
      v["violations"]["hang"] = "no result after " + std::to_string(static_cast<int>(o.timeout_s)) +
                                " s of wall time (killed)";
      return v;
    }
    if (r.exit_code != 0) {
      v["violations"]["exit"] =
          (r.exit_code > 128 ? "killed by signal " + std::to_string(r.exit_code - 128)
                             : "exit code " + std::to_string(r.exit_code)) +
          ": " + last_line(log);
      return v;
    }
    if (m.repeat) {
      const fs::path again = dir / "repeats" / m.id;
      fs::create_directories(again.parent_path());
      const ChildResult r2 =
          run_child(command(m, again, 2), dir / "logs" / (m.id + ".repeat.log"), o.timeout_s);
      v["repeat_exit_code"] = r2.timed_out ? -1 : r2.exit_code;
    }
    judge(m, v);
    return v;
  }

  /// The invariants that the outputs of a mission that ran to its end show (all but exit and
  /// hang), into v["violations"]; with --recheck, of missions flown before.
  void judge(const Mission& m, json& v) const {
    const fs::path out = dir / "missions" / m.id;
    auto violate = [&](const std::string& invariant, const std::string& what) {
      v["violations"][invariant] = what;
    };
    const json metrics = io::read_json(out / "metrics.json");
    const std::string end = metrics.at("end").get<std::string>();
    const double explored = metrics.at("explored_observable").get<double>();
    v["end"] = end;
    v["explored_observable"] = explored;
    v["mission_time_s"] = metrics.at("mission_time_s");
    v["nv_mean"] = metrics.at("nv_mean");
    v["nv_per_frame_pct"] = metrics.at("nv_per_frame_pct");
    static const std::set<std::string> kStated{to_string(MissionEnd::kEnduranceSpent),
                                               to_string(MissionEnd::kExplorationDone),
                                               to_string(MissionEnd::kSaliencyDone)};
    char buf[200];
    if (end == to_string(MissionEnd::kStalled)) {
      std::snprintf(buf, sizeof buf,
                    "stalled: no path in %d iterations in a row (hovering %.1f s between them)",
                    config.max_stalls, config.stall_hover_s);
      violate("end", buf);
    } else if (kStated.count(end) == 0) {
      violate("end", "an end vsep does not state: '" + end + "'");
    }
    const std::string collision = check_collisions(*worlds[m.scene], out, check_box);
    if (!collision.empty()) violate("collision", collision);
    if (explored < o.min_explored) {
      std::snprintf(buf, sizeof buf, "explored %.1f %% of the observable volume (< %.1f %%), %s",
                    100.0 * explored, 100.0 * o.min_explored, end.c_str());
      violate("exploration", buf);
    }
    if (m.repeat) {
      const fs::path again = dir / "repeats" / m.id;
      std::string diff;
      if (v.value("repeat_exit_code", -1) != 0 || !fs::exists(again / "metrics.json")) {
        diff = "the repeat did not finish (exit code " +
               std::to_string(v.value("repeat_exit_code", -1)) + ", -1: killed)";
      } else {
        for (const char* f : {"trajectory.csv", "paths.csv", "map.vsepmap"})
          if (diff.empty() && io::read_whole_file(out / f) != io::read_whole_file(again / f))
            diff = std::string(f) + " differs with --threads 2";
        if (diff.empty() &&
            strip_wall_clock(metrics) != strip_wall_clock(io::read_json(again / "metrics.json")))
          diff = "metrics.json differs with --threads 2";
      }
      v["repeated"] = true;
      if (!diff.empty()) violate("determinism", diff);
    }
  }
};

/// Missions with at least one violation.
std::size_t violating(const std::vector<json>& verdicts) {
  return static_cast<std::size_t>(std::count_if(
      verdicts.begin(), verdicts.end(), [](const json& v) { return !v["violations"].empty(); }));
}

std::string pct(std::size_t n, std::size_t of) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%zu / %zu (%.1f %%)", n, of,
                of ? 100.0 * static_cast<double>(n) / static_cast<double>(of) : 0.0);
  return buf;
}

void write_summary(const Campaign& c, const std::vector<json>& verdicts, double wall_s) {
  std::ostringstream s;
  s << "# Campaign " << c.dir.filename().string() << "\n\n"
    << c.o.scenes << " generated scenes (seeds " << c.o.first_scene << " to "
    << c.o.first_scene + static_cast<uint64_t>(c.o.scenes) - 1 << ") x " << c.o.planners.size()
    << " planners x " << c.o.seeds << " seeds = " << verdicts.size() << " missions";
  if (!c.o.configs.empty()) s << ", config " << join(c.o.configs);
  for (const std::string& set : c.o.sets)
    s << ", --set " << set;
  char buf[96];
  std::snprintf(buf, sizeof buf, "; %.0f s of wall time.\n\n", wall_s);
  s << buf;
  s << "| invariant |";
  for (const std::string& p : c.o.planners)
    s << " " << p << " violations |";
  s << "\n|---|";
  for (std::size_t i = 0; i < c.o.planners.size(); ++i)
    s << "---|";
  s << "\n";
  for (const std::string& inv : kInvariants) {
    s << "| " << inv << " |";
    for (const std::string& p : c.o.planners) {
      std::size_t n = 0, of = 0;
      for (const json& v : verdicts) {
        if (v["planner"] != p) continue;
        if (inv == "determinism" && !v.value("repeated", false)) continue;
        // A mission that crashed or hung has no outputs to judge: it counts for exit and
        // hang only.
        if (inv != "exit" && inv != "hang" && !v.contains("end")) continue;
        ++of;
        n += v["violations"].contains(inv) ? 1 : 0;
      }
      s << " " << pct(n, of) << " |";
    }
    s << "\n";
  }
  const std::size_t bad = violating(verdicts);
  s << "\nMissions with any violation: " << pct(bad, verdicts.size()) << ".\n";
  // Ends and exploration per planner.
  s << "\n| planner | ends | explored_observable min / mean |\n|---|---|---|\n";
  for (const std::string& p : c.o.planners) {
    std::map<std::string, int> ends;
    double lo = 1.0, sum = 0.0;
    int n = 0;
    for (const json& v : verdicts) {
      if (v["planner"] != p || !v.contains("end")) continue;
      ++ends[v["end"].get<std::string>()];
      const double e = v["explored_observable"].get<double>();
      lo = std::min(lo, e);
      sum += e;
      ++n;
    }
    s << "| " << p << " |";
    bool first = true;
    for (const auto& [end, k] : ends) {
      s << (first ? " " : ", ") << end << ": " << k;
      first = false;
    }
    std::snprintf(buf, sizeof buf, " | %.1f %% / %.1f %% |\n", n ? 100.0 * lo : 0.0,
                  n ? 100.0 * sum / n : 0.0);
    s << buf;
  }
  if (bad > 0) {
    s << "\n## Violations\n\n";
    for (const json& v : verdicts)
      for (const auto& [inv, what] : v["violations"].items())
        s << "- `" << v["mission"].get<std::string>() << "` " << inv << ": "
          << what.get<std::string>() << "  \n  repeat: `" << v["command"].get<std::string>()
          << "`\n";
  }
  io::write_file_atomic(c.dir / "summary.md", std::string_view(s.str()));
}

/// summary.png: one tile per scene, the map_top.png of its first mission that has one, under
/// a bar that is green when every mission of the scene kept every invariant and red with the
/// violated invariants otherwise.
void write_sheet(const Campaign& c, const std::vector<Mission>& missions,
                 const std::vector<json>& verdicts) {
  constexpr int kTileW = 320, kTileH = 360, kBar = 22, kCols = 5;
  const int n = static_cast<int>(c.scene_names.size());
  const int rows = (n + kCols - 1) / kCols;
  cv::Mat sheet(rows * (kTileH + kBar), std::min(n, kCols) * kTileW, CV_8UC3,
                cv::Scalar(40, 40, 40));
  for (int s = 0; s < n; ++s) {
    std::set<std::string> violated;
    cv::Mat top;
    for (std::size_t i = 0; i < missions.size(); ++i) {
      if (missions[i].scene != static_cast<std::size_t>(s) || verdicts[i].is_null()) continue;
      for (const auto& item : verdicts[i]["violations"].items())
        violated.insert(item.key());
      const fs::path png = c.dir / "missions" / missions[i].id / "map_top.png";
      if (top.empty() && fs::exists(png)) top = cv::imread(png.string());
    }
    const cv::Rect cell((s % kCols) * kTileW, (s / kCols) * (kTileH + kBar), kTileW, kTileH + kBar);
    if (!top.empty()) {
      const double k =
          std::min(static_cast<double>(kTileW) / top.cols, static_cast<double>(kTileH) / top.rows);
      cv::Mat small;
      cv::resize(top, small, cv::Size(), k, k, cv::INTER_AREA);
      small.copyTo(sheet(cv::Rect(cell.x, cell.y + kBar, small.cols, small.rows)));
    }
    std::string label = c.scene_names[static_cast<std::size_t>(s)];
    for (const std::string& v : violated)
      label += " " + v;
    const cv::Scalar bar = violated.empty() ? cv::Scalar(60, 150, 60) : cv::Scalar(40, 40, 200);
    cv::rectangle(sheet, cv::Rect(cell.x, cell.y, kTileW, kBar), bar, cv::FILLED);
    cv::putText(sheet, label, cv::Point(cell.x + 6, cell.y + 16), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  write_image(c.dir / "summary.png", sheet);
}

int run_campaign(const CampaignOptions& o) {
  if (o.scenes < 1 || o.seeds < 1) throw std::invalid_argument("--scenes and --seeds must be >= 1");
  if (o.planners.empty()) throw std::invalid_argument("--planners: at least one planner");
  for (const std::string& p : o.planners)
    if (p != "vsep" && p != "nbvp")
      throw std::invalid_argument("--planners: '" + p + "' is not vsep or nbvp");
  const auto wall0 = std::chrono::steady_clock::now();
  Campaign c;
  c.o = o;
  c.dir = fs::absolute(o.out).lexically_normal();
  std::error_code ec;
  c.vsep = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the vsep executable (/proc/self/exe)");
  c.config = io::load_mission_configs(o.configs, o.sets);  // fails early on a bad config
  c.check_box = c.config.engine.planner.collision.box_size_m;
  if (!o.check_box.empty()) {
    if (o.check_box.size() != 3 ||
        !(o.check_box[0] > 0 && o.check_box[1] > 0 && o.check_box[2] > 0))
      throw std::invalid_argument("--check-box: three positive sizes X,Y,Z in metres");
    c.check_box = {o.check_box[0], o.check_box[1], o.check_box[2]};
  }

  // The arguments, to refuse a directory of another campaign and to resume this one.
  json args{{"scenes", o.scenes},
            {"seeds", o.seeds},
            {"first_scene", o.first_scene},
            {"planners", o.planners},
            {"configs", o.configs},
            {"sets", o.sets},
            {"repeat_every", o.repeat_every},
            {"min_explored", o.min_explored},
            {"timeout_s", o.timeout_s},
            {"check_box", o.check_box}};
  const fs::path record = c.dir / "campaign.json";
  if (fs::exists(record)) {
    if (io::read_json(record) != args)
      throw std::runtime_error(record.string() +
                               " records another campaign's arguments; give another --out");
  } else if (fs::exists(c.dir) && !fs::is_empty(c.dir)) {
    throw std::runtime_error("--out " + o.out + " exists and is not a campaign's directory");
  }
  fs::create_directories(c.dir / "scenes");
  io::write_file_atomic(record, std::string_view(args.dump(2) + "\n"));

  std::fprintf(stderr, "vsep campaign: %d scenes x %zu planners x %d seeds into %s\n", o.scenes,
               o.planners.size(), o.seeds, c.dir.c_str());
  for (int i = 0; i < o.scenes; ++i) {
    io::SceneGeneratorOptions g;
    g.seed = o.first_scene + static_cast<uint64_t>(i);
    const std::string name = "gen_" + std::to_string(g.seed);
    const fs::path file = c.dir / "scenes" / (name + ".yaml");
    io::write_file_atomic(file, std::string_view(io::generate_scene_yaml(g)));
    c.scene_names.push_back(name);
    c.scene_files.push_back(file);
    c.worlds.push_back(std::make_unique<sim::World>(io::load_scene(file)));
  }
  // The observable volume of each scene, once, into the cache the missions read.
  for (std::size_t i = 0; i < c.worlds.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t n = observable_voxels_cached(*c.worlds[i], c.config, c.dir / "cache").size();
    std::fprintf(stderr, "  %s: %zu observable voxels (%.1f s)\n", c.scene_names[i].c_str(), n,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }

  std::vector<Mission> missions;
  for (std::size_t s = 0; s < c.scene_files.size(); ++s)
    for (const std::string& p : o.planners)
      for (int k = 0; k < o.seeds; ++k) {
        Mission m{s, p, static_cast<uint64_t>(k + 1),
                  c.scene_names[s] + "/" + p + "_seed" + std::to_string(k + 1), false};
        // One mission of each block of R, at an offset that moves on from block to block, so
        // that both planners and every seed get repeats.
        const std::size_t R = static_cast<std::size_t>(std::max(o.repeat_every, 0));
        m.repeat = R > 0 && missions.size() % R == (missions.size() / R) % R;
        missions.push_back(m);
      }

  const int jobs =
      o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<json> verdicts(missions.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex print;
  std::string failure;  // the first verdict that could not be written (under `print`)
  auto verdict_file = [&](const Mission& m) { return c.dir / "verdicts" / (m.id + ".json"); };
  std::size_t resumed = 0, rechecked = 0;
  for (std::size_t i = 0; i < missions.size(); ++i)
    if (fs::exists(verdict_file(missions[i]))) {
      verdicts[i] = io::read_json(verdict_file(missions[i]));
      ++resumed;
      // --recheck: the invariants again, from the outputs (a mission killed or failed keeps
      // its verdict: it has nothing to judge).
      if (o.recheck && verdicts[i].contains("end")) {
        json v = c.verdict(missions[i]);
        for (const char* k : {"wall_s", "repeat_exit_code"})
          if (verdicts[i].contains(k)) v[k] = verdicts[i][k];
        Mission judged = missions[i];  // determinism wherever a repeat was flown
        judged.repeat = fs::exists(c.dir / "repeats" / judged.id / "metrics.json");
        // A repeat's outputs are complete or absent (vsep run stages them): one that is there
        // finished, also for verdicts written before repeat_exit_code was recorded.
        if (judged.repeat && !v.contains("repeat_exit_code")) v["repeat_exit_code"] = 0;
        c.judge(judged, v);
        io::write_file_atomic(verdict_file(missions[i]), std::string_view(v.dump(2) + "\n"));
        verdicts[i] = v;
        ++rechecked;
      }
    }
  if (o.recheck)
    std::fprintf(stderr, "  rechecked the invariants of %zu missions from their outputs\n",
                 rechecked);
  if (resumed > 0)
    std::fprintf(stderr, "  resuming: %zu of %zu missions have their verdict\n", resumed,
                 missions.size());
  done = resumed;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < missions.size();) {
      if (!verdicts[i].is_null()) continue;
      const Mission& m = missions[i];
      json v;
      try {
        v = c.fly(m);
      } catch (const std::exception& e) {  // the outputs could not be read: an exit violation
        v = c.verdict(m);
        v["violations"]["exit"] = std::string("unreadable outputs: ") + e.what();
      }
      try {
        fs::create_directories(verdict_file(m).parent_path());
        io::write_file_atomic(verdict_file(m), std::string_view(v.dump(2) + "\n"));
      } catch (const std::exception& e) {  // e.g. a full disk: stop handing out missions
        std::lock_guard<std::mutex> lock(print);
        if (failure.empty()) failure = e.what();
        next = missions.size();
        continue;
      }
      verdicts[i] = v;
      const std::size_t n = ++done;
      std::lock_guard<std::mutex> lock(print);
      std::string what = v["violations"].empty() ? "ok" : "VIOLATION";
      for (const auto& [inv, msg] : v["violations"].items())
        what += " " + inv + " (" + msg.get<std::string>() + ")";
      char explored[48] = "";
      if (v.contains("explored_observable"))
        std::snprintf(explored, sizeof explored, ", explored %.1f %%",
                      100.0 * v["explored_observable"].get<double>());
      std::fprintf(stderr, "  [%zu/%zu] %s: %s%s, %.0f s wall: %s\n", n, missions.size(),
                   m.id.c_str(), v.value("end", std::string("no result")).c_str(), explored,
                   v.value("wall_s", 0.0), what.c_str());
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < jobs; ++t)
    threads.emplace_back(worker);
  for (std::thread& t : threads)
    t.join();
  if (!failure.empty())
    throw std::runtime_error("a verdict could not be written (" + failure +
                             "); the missions whose verdicts were written are kept: run the "
                             "same command again to go on");

  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  write_summary(c, verdicts, wall_s);
  write_sheet(c, missions, verdicts);
  const std::size_t bad = violating(verdicts);
  std::printf("%zu missions, %zu with a violation; summary: %s\n", verdicts.size(), bad,
              (c.dir / "summary.md").c_str());
  return bad == 0 ? 0 : 1;
}

}  // namespace

void add_campaign(CLI::App& app, Runner& run) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* cmd = app.add_subcommand(
      "campaign",
      "Fly both planners in many generated scenes and check invariants on every mission");
  cmd->add_option("--scenes", o->scenes, "generated scenes")->capture_default_str();
  cmd->add_option("--seeds", o->seeds, "mission seeds per scene and planner")
      ->capture_default_str();
  cmd->add_option("--first-scene", o->first_scene, "seed of the first generated scene")
      ->capture_default_str();
  cmd->add_option("--planners", o->planners, "planners to fly")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--config", o->configs, "mission config, as for vsep run (repeatable)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "override a config value, as for vsep run (repeatable)");
  cmd->add_option("--out", o->out, "campaign directory")->capture_default_str();
  cmd->add_option("--jobs", o->jobs, "missions at a time (0: one per core)")->capture_default_str();
  cmd->add_option("--timeout", o->timeout_s, "wall seconds before a mission counts as hung")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--repeat-every", o->repeat_every,
                  "fly one mission in R again with another thread count (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--min-explored", o->min_explored,
                  "the exploration invariant: explored_observable at least this")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_flag("--recheck", o->recheck,
                "check the invariants of the missions already flown again, from their outputs "
                "(after a change of the checks), then fly the rest");
  cmd->add_option("--check-box", o->check_box,
                  "the box the collision invariant checks, X,Y,Z m (default: the planner's "
                  "collision box)")
      ->delimiter(',');
  cmd->callback([o, &run] { run = [o] { return run_campaign(*o); }; });
}

}  // namespace vsep::cli
