#include "slurm.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "vsep/io/mission_report.hpp"

extern char** environ;

namespace vsep::cli {
namespace {

namespace fs = std::filesystem;

/// Closes a descriptor when it goes out of scope.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' '))
    s.pop_back();
  return s;
}

/// "sbatch: error: ..." for an exception message.
std::string failure(const std::string& what, const ProcessResult& r) {
  std::string msg = what + " failed (exit code " + std::to_string(r.exit_code) + ")";
  const std::string err = trim(r.err.empty() ? r.out : r.err);
  if (!err.empty()) msg += ": " + err;
  return msg;
}

}  // namespace

ProcessResult run_process(const std::vector<std::string>& argv) {
  if (argv.empty()) throw std::invalid_argument("run_process: no program");
  std::array<int, 2> out{-1, -1}, err{-1, -1};
  if (::pipe2(out.data(), O_CLOEXEC) != 0 || ::pipe2(err.data(), O_CLOEXEC) != 0)
    throw std::runtime_error(argv[0] + ": cannot create a pipe: " + std::strerror(errno));
  Fd out_r{out[0]}, out_w{out[1]}, err_r{err[0]}, err_w{err[1]};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_w.fd, 1);
  posix_spawn_file_actions_adddup2(&actions, err_w.fd, 2);
  std::vector<char*> args;
  for (const std::string& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    throw std::runtime_error(argv[0] + ": cannot run it: " + std::strerror(rc) +
                             (rc == ENOENT ? " (is it installed and on PATH?)" : ""));
  ::close(out_w.fd);
  out_w.fd = -1;
  ::close(err_w.fd);
  err_w.fd = -1;

  ProcessResult r;
  std::array<pollfd, 2> fds{pollfd{out_r.fd, POLLIN, 0}, pollfd{err_r.fd, POLLIN, 0}};
  std::array<std::string*, 2> sinks{&r.out, &r.err};
  int open = 2;
  char buf[4096];
  while (open > 0) {
    if (::poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      const ssize_t n = ::read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[i]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        fds[i].fd = -1;  // closed by the destructor
        --open;
      }
    }
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::string shell_quote(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_not_of(
                                       "abcdefghijklmnopqrstuvwxyz"
                                       "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                       "_-.,/:=+@%") == std::string::npos;
  if (plain) return s;
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void write_array_script(const fs::path& script) {
  io::write_text_atomic(
      script,
      "#!/bin/sh\n"
      "# vsep compare --backend slurm: array task i runs line i + 1 of the mission list $1\n"
      "# (one `vsep run` each). Written by vsep; safe to submit by hand:\n"
      "#   sbatch --array=0-<lines - 1> " +
          script.filename().string() +
          " LIST\n"
          "set -eu\n"
          "line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" \"$1\")\n"
          "if [ -z \"$line\" ]; then\n"
          "  echo \"vsep: $1 has no line $((SLURM_ARRAY_TASK_ID + 1))\" >&2\n"
          "  exit 2\n"
          "fi\n"
          "echo \"vsep: task $SLURM_ARRAY_TASK_ID of job $SLURM_ARRAY_JOB_ID on $(hostname): "
          "$line\"\n"
          "exec sh -c \"$line\"\n");
  fs::permissions(script, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec);
}

std::string sbatch_array(const SlurmArray& a) {
  if (a.tasks == 0) throw std::invalid_argument("sbatch_array: no tasks");
  std::vector<std::string> argv{"sbatch",
                                "--parsable",
                                "--job-name=" + a.job_name,
                                "--array=0-" + std::to_string(a.tasks - 1),
                                "--chdir=" + a.chdir.string(),
                                "--output=" + (a.log_dir / "%A_%a.log").string(),
                                "--cpus-per-task=1"};
  if (!a.partition.empty()) argv.push_back("--partition=" + a.partition);
  if (!a.after.empty()) argv.push_back("--dependency=afterany:" + a.after);
  for (const std::string& o : a.options)
    argv.push_back(o);
  argv.push_back(a.script.string());
  argv.push_back(a.list.string());
  const ProcessResult r = run_process(argv);
  if (r.exit_code != 0) throw std::runtime_error(failure("sbatch", r));
  // --parsable: "<job id>" or "<job id>;<cluster>".
  const std::string line = trim(r.out);
  const std::string id = line.substr(0, line.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error("sbatch printed no job id (it printed \"" + line + "\")");
  return id;
}

std::set<std::string> squeue_tasks(const std::vector<std::string>& jobs) {
  // All of this user's tasks, one per line (-r expands pending arrays), filtered here: a job
  // id that the controller has already forgotten would make `squeue -j` fail.
  const ProcessResult r =
      run_process({"squeue", "--noheader", "--array", "--all", "--me", "--format=%i"});
  if (r.exit_code != 0) throw std::runtime_error(failure("squeue", r));
  std::set<std::string> tasks;
  std::size_t begin = 0;
  while (begin < r.out.size()) {
    std::size_t end = r.out.find('\n', begin);
    if (end == std::string::npos) end = r.out.size();
    const std::string task = trim(r.out.substr(begin, end - begin));
    begin = end + 1;
    const std::string job = task.substr(0, task.find('_'));
    for (const std::string& j : jobs)
      if (job == j) tasks.insert(task);
  }
  return tasks;
}

std::size_t max_array_tasks() {
  constexpr std::size_t kDefault = 1001;
  ProcessResult r;
  try {
    r = run_process({"scontrol", "show", "config"});
  } catch (const std::exception&) {
    return kDefault;
  }
  if (r.exit_code != 0) return kDefault;
  // A line "MaxArraySize            = 1001".
  const std::size_t at = r.out.find("MaxArraySize");
  if (at == std::string::npos) return kDefault;
  const std::size_t eq = r.out.find('=', at);
  if (eq == std::string::npos) return kDefault;
  try {
    const long n = std::stol(r.out.substr(eq + 1));
    return n > 0 ? static_cast<std::size_t>(n) : kDefault;
  } catch (const std::exception&) {
    return kDefault;
  }
}

void check_user_sbatch_option(const std::string& option) {
  static const char* const kLong[] = {"--array",    "--output",     "--error",    "--chdir",
                                      "--job-name", "--dependency", "--parsable", "--clusters",
                                      "--cluster",  "--wrap",       "--open-mode"};
  static const char* const kShort[] = {"-a", "-o", "-e", "-D", "-J", "-d", "-M"};
  for (const char* name : kLong) {
    const std::string n = name;
    if (option == n || option.rfind(n + "=", 0) == 0)
      throw std::invalid_argument(
          "--slurm-opt " + option + ": vsep compare sets " + n +
          " itself (one array job per phase, logs in DIR/slurm/logs, the jobs visible to squeue)");
  }
  for (const char* name : kShort)
    if (option.rfind(name, 0) == 0 && option.rfind("--", 0) != 0)
      throw std::invalid_argument("--slurm-opt " + option + ": vsep compare sets " + name +
                                  " itself (one array job per phase, logs in DIR/slurm/logs)");
}

}  // namespace vsep::cli
