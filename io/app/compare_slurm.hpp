#pragma once
// vsep compare on Slurm (docs/cluster.md): the missions of a plan submitted as array jobs, one
// per phase, the record of the submissions (DIR/slurm/submissions.json), the queue, and what a
// failed task's log says.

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
/// The latest Slurm task that flew mission `m` (an index into p.missions): "<job>_<task>", or
/// empty.
[[nodiscard]] std::string task_of(const std::vector<Submission>& subs, std::size_t m);
/// DIR/slurm/logs/<task>.log.
[[nodiscard]] std::filesystem::path log_of(const Plan& p, const std::string& task);
/// Why a task left no outputs, from its log: the last line that names an error or Slurm's end
/// of the task (CANCELLED, TIME LIMIT, ...), else its last line.
[[nodiscard]] std::string log_reason(const std::filesystem::path& log);
/// The tasks of the recorded submissions that squeue still lists. Throws when squeue fails.
[[nodiscard]] std::set<std::string> queued_tasks(const std::vector<Submission>& subs);

/// Submits the missions `todo` (indices into p.missions): phase 1 as one array job, phase 2 as
/// another that starts after it (afterany: a VSEP mission whose NBVP mission failed fails at
/// once, naming it). Records each submission as soon as sbatch accepts it; returns the job ids.
std::vector<std::string> submit(const Plan& p, const std::vector<std::size_t>& todo);

/// Waits until no task of `jobs` is queued, printing progress over the missions `todo` and
/// each failure as it happens (stderr). Throws after five failed squeue calls in a row.
void wait_for(const Plan& p, const std::vector<std::string>& jobs,
              const std::vector<std::size_t>& todo);

}  // namespace vsep::cli
