// Wall time per iteration of the runs Google Benchmark reports, kept by the benchmarks that
// compare implementations so that a ratio benchmark run after them in the same process can
// print the ratio of their medians.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

namespace vsep::bench {

/// A benchmark without a fixed iteration count is first run with growing iteration counts
/// (1, 10, ...) until one run lasts --benchmark_min_time; only that run is reported, and the
/// later repetitions reuse its count (Google Benchmark 1.7, BenchmarkRunner). Those
/// calibration runs are short and cold, so a median that counted them would be biased
/// against the fast implementation. The reported runs are the ones with the largest
/// iteration count, and only they are kept. This does not hold with
/// --benchmark_min_warmup_time > 0 (default 0), whose warm-up runs also call the benchmark
/// function and may run as many iterations or more; the ratio benchmarks assume no warm-up.
class RunTimes {
 public:
  /// One run of `key`: `seconds` of wall time over `iterations` iterations.
  void record(const std::string& key, benchmark::IterationCount iterations, double seconds) {
    Runs& r = runs_[key];
    if (iterations < r.iterations) return;
    if (iterations > r.iterations) {
      r.iterations = iterations;
      r.per_iteration.clear();
    }
    r.per_iteration.push_back(seconds / static_cast<double>(iterations));
  }

  bool contains(const std::string& key) const { return runs_.contains(key); }

  /// Median wall time per iteration of the reported runs of `key` (the mean of the middle two
  /// for an even count); 0 if there are none.
  double median(const std::string& key) const {
    const auto it = runs_.find(key);
    if (it == runs_.end() || it->second.per_iteration.empty()) return 0.0;
    std::vector<double> v = it->second.per_iteration;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }

 private:
  struct Runs {
    benchmark::IterationCount iterations = 0;
    std::vector<double> per_iteration;
  };
  std::map<std::string, Runs> runs_;
};

}  // namespace vsep::bench
