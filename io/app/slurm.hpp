#pragma once
// What `vsep compare --backend slurm` needs of Slurm: sbatch of an array job whose task i runs
// line i + 1 of a mission list, and squeue of the tasks still pending or running. Slurm's own
// client commands (sbatch, squeue, on PATH; SLURM_CONF as the user has it) do the work; nothing
// here schedules.

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace vsep::cli {

/// What a program printed and how it ended.
struct ProcessResult {
  int exit_code = 0;  // 128 + N when killed by signal N
  std::string out, err;
};
/// Runs argv[0] (searched on PATH) with the other arguments, without a shell; stdin is
/// /dev/null, stdout and stderr are captured. Throws, naming the program, when it cannot be
/// started.
[[nodiscard]] ProcessResult run_process(const std::vector<std::string>& argv);

/// `s` as one word for a POSIX shell (quoted only when it has to be).
[[nodiscard]] std::string shell_quote(const std::string& s);

/// One array job: task i runs line i + 1 of `list` through `script` (write_array_script()).
struct SlurmArray {
  std::filesystem::path script, list;
  std::size_t tasks = 0;
  std::filesystem::path log_dir;  // logs: <log_dir>/<job>_<task>.log
  std::filesystem::path chdir;    // the tasks' working directory (relative paths in the lines)
  std::string job_name;
  std::string partition;             // empty: the cluster's default
  std::string after;                 // a job id this one starts after (afterany), or empty
  std::vector<std::string> options;  // further sbatch options, as given (e.g. --time=00:30:00)
};
/// Writes the array task script: it runs line SLURM_ARRAY_TASK_ID + 1 of its argument with sh.
void write_array_script(const std::filesystem::path& script);
/// sbatch --parsable --array=0-(tasks - 1) ...: returns the job id. Throws with sbatch's
/// message when the submission fails.
[[nodiscard]] std::string sbatch_array(const SlurmArray& a);
/// The tasks, as "<job>_<task>", of `jobs` that squeue lists for this user (pending, running
/// or completing; in every partition, hidden ones included). Throws with squeue's message when
/// it fails.
[[nodiscard]] std::set<std::string> squeue_tasks(const std::vector<std::string>& jobs);

/// The most tasks one array job may have: the cluster's MaxArraySize (`scontrol show config`;
/// task ids run from 0 to MaxArraySize - 1), or Slurm's default 1001 when it cannot be read.
[[nodiscard]] std::size_t max_array_tasks();

/// Refuses (std::invalid_argument, naming it) an sbatch option that `vsep compare` sets itself
/// or that would hide the jobs from it: --array, --output, --error, --chdir, --job-name,
/// --dependency, --parsable, --clusters, --wrap and their short forms.
void check_user_sbatch_option(const std::string& option);

}  // namespace vsep::cli
