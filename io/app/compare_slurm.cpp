#include "compare_slurm.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>
#include <thread>

#include "run_support.hpp"
#include "slurm.hpp"
#include "vsep/io/mission_report.hpp"

namespace vsep::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path slurm_dir(const Plan& p) {
  return p.out / "slurm";
}

void write_submissions(const Plan& p, const std::vector<Submission>& subs) {
  json j = json::array();
  for (const Submission& s : subs)
    j.push_back({{"job", s.job}, {"phase", s.phase}, {"missions", s.missions}});
  io::write_text_atomic(slurm_dir(p) / "submissions.json", j.dump(2) + "\n");
}

}  // namespace

std::vector<Submission> read_submissions(const Plan& p) {
  std::vector<Submission> subs;
  const fs::path file = slurm_dir(p) / "submissions.json";
  if (!fs::exists(file)) return subs;
  for (const json& s : io::read_json(file))
    subs.push_back({s.at("job").get<std::string>(), s.at("phase").get<int>(),
                    s.at("missions").get<std::vector<std::size_t>>()});
  return subs;
}

std::vector<std::string> latest_tasks(const std::vector<Submission>& subs, std::size_t missions) {
  std::vector<std::string> task(missions);
  for (const Submission& s : subs)  // oldest first: a later submission overrides
    for (std::size_t i = 0; i < s.missions.size(); ++i)
      if (s.missions[i] < missions) task[s.missions[i]] = s.job + "_" + std::to_string(i);
  return task;
}

fs::path log_of(const Plan& p, const std::string& task) {
  return slurm_dir(p) / "logs" / (task + ".log");
}

LogVerdict read_log(const fs::path& log) {
  std::ifstream in(log);
  if (!in) return {false, "no log (the task never started, or the filesystem does not show it)"};
  std::string line, last, error;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.find("error") != std::string::npos || line.find("CANCELLED") != std::string::npos ||
        line.find("TIME LIMIT") != std::string::npos || line.find("Killed") != std::string::npos ||
        line.find("oom") != std::string::npos)
      error = line;
  }
  if (!error.empty()) return {true, error};
  return {false, last.empty() ? "the log is empty" : "its log ends: " + last};
}

std::vector<std::string> submit(const Plan& p, const std::vector<std::size_t>& todo) {
  const fs::path sd = slurm_dir(p);
  fs::create_directories(sd / "logs");
  write_array_script(sd / "task.sh");
  std::vector<Submission> subs = read_submissions(p);
  // Phase 2 starts after every phase-1 job that may still fly one of its NBVP missions: this
  // call's, and earlier calls' that still have tasks queued.
  std::vector<std::string> phase1;
  {
    const std::set<std::string> queued = queued_tasks(subs);
    for (const Submission& s : subs)
      if (s.phase == 1)
        for (std::size_t i = 0; i < s.missions.size(); ++i)
          if (queued.count(s.job + "_" + std::to_string(i))) {
            phase1.push_back(s.job);
            break;
          }
  }
  const std::size_t chunk = max_array_tasks();
  std::vector<std::string> jobs;
  for (int phase : {1, 2}) {
    std::vector<std::size_t> these;
    for (std::size_t m : todo)
      if (p.missions[m].phase == phase) these.push_back(m);
    std::string after;
    if (phase == 2)
      for (const std::string& j : phase1)
        after += (after.empty() ? "" : ":") + j;
    for (std::size_t begin = 0; begin < these.size(); begin += chunk) {
      Submission s;
      s.phase = phase;
      std::string lines;
      for (std::size_t k = begin; k < std::min(these.size(), begin + chunk); ++k) {
        s.missions.push_back(these[k]);
        lines += command_line(p.missions[these[k]].command) + "\n";
      }
      const fs::path list = sd / ("submission" + std::to_string(subs.size() + 1) + "_phase" +
                                  std::to_string(phase) + ".txt");
      io::write_text_atomic(list, lines);
      SlurmArray a;
      a.script = fs::absolute(sd / "task.sh");
      a.list = fs::absolute(list);
      a.tasks = s.missions.size();
      a.log_dir = fs::absolute(sd / "logs");
      a.chdir = p.cwd;
      a.job_name = "vsep-compare-p" + std::to_string(phase);
      a.partition = p.partition;
      a.after = after;
      a.options = p.slurm_opts;
      s.job = sbatch_array(a);
      std::fprintf(stderr, "  submitted job %s: %zu mission%s (phase %d%s), logs %s/%s_*.log\n",
                   s.job.c_str(), s.missions.size(), s.missions.size() == 1 ? "" : "s", phase,
                   after.empty() ? "" : (", after job " + after).c_str(),
                   a.log_dir.string().c_str(), s.job.c_str());
      if (phase == 1) phase1.push_back(s.job);
      jobs.push_back(s.job);
      subs.push_back(std::move(s));
      write_submissions(p, subs);  // at once: a later failure leaves the record of this one
    }
  }
  return jobs;
}

void wait_for(const Plan& p, const std::vector<std::string>& jobs,
              const std::vector<std::size_t>& todo) {
  std::fprintf(stderr,
               "  waiting for jobs %s (Ctrl-C stops the waiting, not the jobs; then vsep compare "
               "--collect %s)\n",
               join(jobs).c_str(), p.out.string().c_str());
  using Clock = std::chrono::steady_clock;
  const std::vector<std::string> task_of = latest_tasks(read_submissions(p), p.missions.size());
  std::set<std::size_t> reported;
  std::map<std::size_t, Clock::time_point> missing_since;  // out of the queue, no outputs yet
  std::size_t last_done = SIZE_MAX, last_queued = SIZE_MAX;
  int squeue_failures = 0;
  for (;;) {
    std::set<std::string> queued;
    try {
      queued = squeue_tasks(jobs);  // first the queue, then the files: no finished task is
      squeue_failures = 0;          // taken for a failed one
    } catch (const std::exception& e) {
      if (++squeue_failures >= 5)
        throw std::runtime_error(std::string(e.what()) +
                                 "; the jobs may still run: collect later with vsep compare "
                                 "--collect " +
                                 p.out.string());
      std::this_thread::sleep_for(std::chrono::seconds(5));
      continue;
    }
    std::size_t done = 0, pending = 0;
    for (std::size_t m : todo) {
      const MissionSpec& ms = p.missions[m];
      if (p.complete(ms)) {
        ++done;
        continue;
      }
      const std::string& task = task_of[m];
      if (queued.count(task) || reported.count(m)) continue;
      // A task that left the queue without outputs failed if its log says so. Otherwise the
      // shared filesystem may not show the directory yet (NFS caches lookups): wait a while.
      const LogVerdict v = read_log(log_of(p, task));
      const auto since = missing_since.emplace(m, Clock::now()).first->second;
      if (!v.failed && Clock::now() - since < kFilesystemGrace) {
        ++pending;
        continue;
      }
      reported.insert(m);
      std::fprintf(stderr, "  FAILED: %s %s seed %llu (task %s): %s\n",
                   p.scene_names[ms.scene].c_str(), ms.planner.c_str(),
                   static_cast<unsigned long long>(ms.seed), task.c_str(), v.reason.c_str());
    }
    if (done != last_done || queued.size() != last_queued) {
      std::fprintf(stderr,
                   "  [%zu/%zu] missions complete, %zu failed, %zu tasks queued or running\n", done,
                   todo.size(), reported.size(), queued.size());
      last_done = done;
      last_queued = queued.size();
    }
    if (queued.empty() && pending == 0) return;
    std::this_thread::sleep_for(std::chrono::seconds(2));
  }
}

std::set<std::string> queued_tasks(const std::vector<Submission>& subs) {
  if (subs.empty()) return {};
  std::vector<std::string> jobs;
  for (const Submission& s : subs)
    jobs.push_back(s.job);
  return squeue_tasks(jobs);
}

}  // namespace vsep::cli
