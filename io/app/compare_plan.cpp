#include "compare_plan.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "slurm.hpp"
#include "vsep/io/mission_report.hpp"

namespace vsep::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// "%.17g": the double back exactly when parsed.
std::string exact(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

/// The path of the running vsep executable, for the commands of the mission list.
fs::path self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the vsep executable (/proc/self/exe)");
  return p;
}

/// Sets each paired VSEP mission's `pair`: the NBVP mission of the same scene and seed.
/// Throws when a plan lacks it.
void pair_missions(Plan& p) {
  std::map<std::pair<std::size_t, uint64_t>, std::size_t> nbvp;
  for (std::size_t i = 0; i < p.missions.size(); ++i)
    if (p.missions[i].planner == "nbvp") nbvp[{p.missions[i].scene, p.missions[i].seed}] = i;
  for (MissionSpec& m : p.missions)
    if (m.phase == 2) {
      const auto it = nbvp.find({m.scene, m.seed});
      if (it == nbvp.end())
        throw std::runtime_error(m.dir + ": a paired mission without its NBVP mission");
      m.pair = it->second;
    }
}

}  // namespace

json Plan::arguments() const {
  return {{"scenes", scenes},
          {"scene_names", scene_names},
          {"planners", planners},
          {"configs", configs},
          {"sets", sets},
          {"seeds", seeds},
          {"first_seed", first_seed},
          {"protocol", paired ? "paired" : "fixed"},
          {"vsep_time_ratio", vsep_time_ratio},
          {"saliency_frames", saliency_frames}};
}
json Plan::to_json() const {
  json j = arguments();
  j["format"] = "vsep compare plan 1";
  j["out"] = written_out.string();
  j["cwd"] = cwd.string();
  j["slurm"] = {{"partition", partition}, {"options", slurm_opts}};
  j["missions"] = json::array();
  for (const MissionSpec& m : missions)
    j["missions"].push_back({{"scene", m.scene},
                             {"planner", m.planner},
                             {"seed", m.seed},
                             {"dir", m.dir},
                             {"phase", m.phase},
                             {"command", m.command}});
  return j;
}
Plan Plan::from_json(const json& j, const fs::path& file) {
  if (j.value("format", std::string()) != "vsep compare plan 1")
    throw std::runtime_error(file.string() + ": not a vsep compare plan");
  Plan p;
  try {
    p.scenes = j.at("scenes").get<std::vector<std::string>>();
    p.scene_names = j.at("scene_names").get<std::vector<std::string>>();
    p.planners = j.at("planners").get<std::vector<std::string>>();
    p.configs = j.at("configs").get<std::vector<std::string>>();
    p.sets = j.at("sets").get<std::vector<std::string>>();
    p.seeds = j.at("seeds").get<int>();
    p.first_seed = j.at("first_seed").get<uint64_t>();
    p.paired = j.at("protocol").get<std::string>() == "paired";
    p.vsep_time_ratio = j.at("vsep_time_ratio").get<double>();
    p.saliency_frames = j.at("saliency_frames").get<int>();
    p.written_out = j.at("out").get<std::string>();
    p.cwd = j.at("cwd").get<std::string>();
    p.partition = j.at("slurm").at("partition").get<std::string>();
    p.slurm_opts = j.at("slurm").at("options").get<std::vector<std::string>>();
    for (const json& m : j.at("missions")) {
      MissionSpec s;
      s.scene = m.at("scene").get<std::size_t>();
      s.planner = m.at("planner").get<std::string>();
      s.seed = m.at("seed").get<uint64_t>();
      s.dir = m.at("dir").get<std::string>();
      s.phase = m.at("phase").get<int>();
      s.command = m.at("command").get<std::vector<std::string>>();
      if (s.scene >= p.scene_names.size()) throw std::runtime_error("a mission's scene index");
      p.missions.push_back(std::move(s));
    }
    pair_missions(p);
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": malformed plan: " + e.what());
  }
  return p;
}

void add_missions(Plan& p) {
  p.missions.clear();
  for (std::size_t s = 0; s < p.scenes.size(); ++s)
    for (const std::string& planner : p.planners)
      for (int k = 0; k < p.seeds; ++k) {
        MissionSpec m;
        m.scene = s;
        m.planner = planner;
        m.seed = p.first_seed + static_cast<uint64_t>(k);
        m.dir = p.scene_names[s] + "/" + planner + "_seed" + std::to_string(m.seed);
        m.phase = p.paired && planner != "nbvp" ? 2 : 1;
        p.missions.push_back(std::move(m));
      }
  // Phase 1 first, so that running the lines in order respects the pairing.
  std::stable_sort(p.missions.begin(), p.missions.end(),
                   [](const MissionSpec& a, const MissionSpec& b) { return a.phase < b.phase; });
  pair_missions(p);
  const std::string vsep = self_executable().string();
  for (MissionSpec& m : p.missions) {
    m.command = {vsep,
                 "run",
                 "--scene",
                 p.scenes[m.scene],
                 "--planner",
                 m.planner,
                 "--seed",
                 std::to_string(m.seed),
                 "--out",
                 (p.written_out / m.dir).string(),
                 "--saliency-frames",
                 std::to_string(p.saliency_frames),
                 "--threads",
                 "1",
                 "--quiet"};
    for (const std::string& c : p.configs)
      m.command.insert(m.command.end(), {"--config", c});
    for (const std::string& set : p.sets)
      m.command.insert(m.command.end(), {"--set", set});
    if (m.phase == 2)
      m.command.insert(m.command.end(),
                       {"--endurance-of", (p.written_out / p.missions[m.pair].dir).string(),
                        "--endurance-ratio", exact(p.vsep_time_ratio)});
  }
}

std::string command_line(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) {
    if (!line.empty()) line += ' ';
    line += shell_quote(a);
  }
  return line;
}

/// DIR/compare.json and DIR/missions.txt (phase 1's lines first).
void write_plan(const Plan& p) {
  fs::create_directories(p.out);
  io::write_text_atomic(p.out / "compare.json", p.to_json().dump(2) + "\n");
  std::string lines;
  for (const MissionSpec& m : p.missions)
    lines += command_line(m.command) + "\n";
  io::write_text_atomic(p.out / "missions.txt", lines);
}

Plan read_plan(const fs::path& dir) {
  const fs::path file = dir / "compare.json";
  if (!fs::exists(file))
    throw std::runtime_error(dir.string() +
                             ": no compare.json (not the output directory of vsep compare)");
  Plan p = Plan::from_json(io::read_json(file), file);
  p.out = dir;  // where it is now (written_out: where it was planned)
  return p;
}

}  // namespace vsep::cli
