#pragma once
// The plan of a `vsep compare`: its arguments and its missions. DIR/compare.json records it
// and DIR/missions.txt lists the missions, one `vsep run` per line; `--collect DIR` and the
// Slurm backend read it back (docs/cluster.md).

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vsep::cli {

/// One mission of a comparison.
struct MissionSpec {
  std::size_t scene = 0;
  std::string planner;
  uint64_t seed = 0;
  std::string dir;       // relative to the comparison's directory: <scene>/<planner>_seed<N>
  int phase = 1;         // 2: a paired VSEP mission, which needs its NBVP mission's metrics
  std::size_t pair = 0;  // phase 2: the index in Plan::missions of its NBVP mission (derived:
                         // the same scene and seed; not stored in compare.json)
  std::vector<std::string> command;  // the `vsep run` that flies it
};

/// A comparison: what its missions and its summary depend on, where it runs, its missions.
struct Plan {
  // What the missions and the summary depend on.
  std::vector<std::string> scenes, scene_names, planners, configs, sets;
  int seeds = 0;
  uint64_t first_seed = 1;
  bool paired = false;
  double vsep_time_ratio = 0.0;
  int saliency_frames = 0;
  // Where and how they ran.
  std::filesystem::path out;          // the comparison's directory here: --out, or --collect DIR
  std::filesystem::path written_out;  // --out as given when planned: relative to cwd
  std::filesystem::path cwd;          // the directory the commands run in
  std::string partition;              // slurm
  std::vector<std::string> slurm_opts;
  std::vector<MissionSpec> missions;

  [[nodiscard]] std::filesystem::path mission_dir(const MissionSpec& m) const {
    return out / m.dir;
  }
  [[nodiscard]] bool complete(const MissionSpec& m) const {
    return std::filesystem::exists(mission_dir(m) / "metrics.json");
  }
  /// The arguments only (not out, cwd, Slurm options or commands): two plans with equal
  /// arguments are the same comparison.
  /// The arguments only (not out, cwd, Slurm options or commands): two plans with equal
  /// arguments are the same comparison.
  [[nodiscard]] nlohmann::json arguments() const;
  [[nodiscard]] nlohmann::json to_json() const;
  /// Throws, naming `file`, when `j` is not a plan.
  static Plan from_json(const nlohmann::json& j, const std::filesystem::path& file);
};

/// Fills `p.missions` from its argument fields: every scene x planner x seed, in
/// DIR/<scene name>/<planner>_seed<N>, each with the `vsep run` command of the running vsep
/// executable; phase 1 (NBVP, or all when not paired) first.
void add_missions(Plan& p);

/// The command as one line for a POSIX shell.
[[nodiscard]] std::string command_line(const std::vector<std::string>& argv);

/// Writes DIR/compare.json and DIR/missions.txt (phase 1's lines first).
void write_plan(const Plan& p);
/// Reads DIR/compare.json; `out` becomes `dir` (where the comparison is now). Throws, naming
/// the file, when there is none or it is not a plan.
[[nodiscard]] Plan read_plan(const std::filesystem::path& dir);

}  // namespace vsep::cli
