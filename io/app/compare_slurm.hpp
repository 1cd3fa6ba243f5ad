#pragma once
// vsep compare on Slurm (docs/cluster.md): the missions of a plan submitted as array jobs, one
// per phase, the record of the submissions (DIR/slurm/submissions.json), the queue, and what a
// failed task's log says.

#include <chrono>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "compare_plan.hpp"

namespace vsep::cli {

/// One sbatch: the array job `job`, whose task i flew missions[i] (indices into the plan).
struct Submission {
  std::string job;
  int phase = 1;
  std::vector<std::size_t> missions;
};

/// The submissions recorded in DIR/slurm/submissions.json, oldest first (none: empty).
[[nodiscard]] std::vector<Submission> read_submissions(const Plan& p);
/// For each of the plan's `missions` (by index), the latest Slurm task that flew it:
/// "<job>_<task>", or empty. One pass over the submissions.
[[nodiscard]] std::vector<std::string> latest_tasks(const std::vector<Submission>& subs,
                                                    std::size_t missions);
/// DIR/slurm/logs/<task>.log.
[[nodiscard]] std::filesystem::path log_of(const Plan& p, const std::string& task);
/// What a task's log says about why it left no outputs.
struct LogVerdict {
  bool failed = false;  // the log names an error or Slurm's end of the task (CANCELLED, TIME
                        // LIMIT, Killed, oom): the task failed, whatever the filesystem shows
  std::string reason;   // that line, or what the log ends with
};
[[nodiscard]] LogVerdict read_log(const std::filesystem::path& log);
/// How long a task that left the queue without outputs, and whose log names no failure, is
/// given before it counts as failed: a shared filesystem (NFS) may show another node's rename
/// late.
inline constexpr std::chrono::seconds kFilesystemGrace{60};
/// The tasks of the recorded submissions that squeue still lists. Throws when squeue fails.
[[nodiscard]] std::set<std::string> queued_tasks(const std::vector<Submission>& subs);

/// Submits the missions `todo` (indices into p.missions): phase 1 as array jobs of at most
/// max_array_tasks() tasks, then phase 2 as array jobs that start after every phase-1 job that
/// may still fly an NBVP mission (afterany: a VSEP mission whose NBVP mission failed fails at
/// once, naming it). Records each submission as soon as sbatch accepts it; returns the job ids.
std::vector<std::string> submit(const Plan& p, const std::vector<std::size_t>& todo);

/// Waits until no task of `jobs` is queued and every mission of `todo` has outputs or has
/// failed (kFilesystemGrace), printing progress and each failure as it happens (stderr).
/// Throws after five failed squeue calls in a row.
void wait_for(const Plan& p, const std::vector<std::string>& jobs,
              const std::vector<std::size_t>& todo);

}  // namespace vsep::cli
