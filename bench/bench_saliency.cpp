// Saliency model (kernels/saliency.hpp): the reference path against the camera path on the
// frozen 752 x 480 frame data/images/frame_752x480.jpg (do not change it, or results stop
// being comparable). Both produce the same S_l (tests/test_saliency*.cpp check agreement).
//
//   BM_Saliency/reference          reference_saliency(), full processing resolution
//   BM_Saliency/vsep               SaliencyModel::compute(), full processing resolution
//   BM_Saliency/vsep_quarter       SaliencyModel::compute(), processing_scale 0.25 (released node)
//   BM_Saliency/reference_quarter  reference_saliency(), processing_scale 0.25
//   .../serial                     the same on one thread: tbb::task_arena(1) and
//                                  cv::setNumThreads(1) (OpenCV parallelises some resizes)
//
// Wall-clock time (UseRealTime): the fast path runs its channels and layers as TBB tasks.
// Counter page_faults: minor page faults per frame. The reference allocates every map per
// call and glibc hands large blocks back to the kernel, so each call first-touches fresh
// pages; the fast path reuses its buffers (0 after the first frame). See bench/README.md for
// the ratio with that cost removed (GLIBC_TUNABLES keeping freed memory in the heap).

#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/task_arena.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>

#include "vsep/kernels/saliency.hpp"

namespace vsep {
namespace {

const cv::Mat& frozen_frame() {
  static const cv::Mat frame = [] {
    const std::string path = std::string(VSEP_SOURCE_DIR) + "/data/images/frame_752x480.jpg";
    cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
    if (img.empty() || img.size() != cv::Size(752, 480)) {
      throw std::runtime_error("bench_saliency: cannot read the 752x480 frame " + path);
    }
    return img;
  }();
  return frame;
}

SaliencyConfig at_scale(double scale) {
  SaliencyConfig c;
  c.processing_scale = scale;
  return c;
}

long minor_page_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

/// Runs `body` either normally or on one thread (TBB and OpenCV).
template <typename Body>
void run(benchmark::State& state, bool serial, Body body) {
  if (!serial) {
    body();
    return;
  }
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  tbb::task_arena arena(1);
  arena.execute(body);
  cv::setNumThreads(opencv_threads);
  state.counters["threads"] = 1;
}

void reference(benchmark::State& state, double scale, bool serial) {
  const cv::Mat& frame = frozen_frame();
  const SaliencyConfig config = at_scale(scale);
  long faults = 0;
  run(state, serial, [&] {
    cv::Mat out;
    (void)reference_saliency(frame, config, out);  // as the fast path: one frame before timing
    const long start = minor_page_faults();
    for (auto _ : state) {
      if (reference_saliency(frame, config, out) != SaliencyStatus::kOk) {
        state.SkipWithError("reference_saliency failed");
      }
      benchmark::DoNotOptimize(out.data);
    }
    faults = minor_page_faults() - start;
  });
  state.SetItemsProcessed(state.iterations());
  state.counters["page_faults"] =
      benchmark::Counter(static_cast<double>(faults), benchmark::Counter::kAvgIterations);
}

void fast(benchmark::State& state, double scale, bool serial) {
  const cv::Mat& frame = frozen_frame();
  SaliencyModel model(at_scale(scale));
  long faults = 0;
  run(state, serial, [&] {
    cv::Mat out;
    (void)model.compute(frame, out);  // first frame of this size: buffers are sized here
    const long start = minor_page_faults();
    for (auto _ : state) {
      if (model.compute(frame, out) != SaliencyStatus::kOk) state.SkipWithError("compute failed");
      benchmark::DoNotOptimize(out.data);
    }
    faults = minor_page_faults() - start;
  });
  state.SetItemsProcessed(state.iterations());
  state.counters["page_faults"] =
      benchmark::Counter(static_cast<double>(faults), benchmark::Counter::kAvgIterations);
}

void BM_Saliency_reference(benchmark::State& s) {
  reference(s, 1.0, false);
}
void BM_Saliency_vsep(benchmark::State& s) {
  fast(s, 1.0, false);
}
void BM_Saliency_vsep_quarter(benchmark::State& s) {
  fast(s, 0.25, false);
}
void BM_Saliency_reference_quarter(benchmark::State& s) {
  reference(s, 0.25, false);
}
void BM_Saliency_reference_serial(benchmark::State& s) {
  reference(s, 1.0, true);
}
void BM_Saliency_vsep_serial(benchmark::State& s) {
  fast(s, 1.0, true);
}
void BM_Saliency_vsep_quarter_serial(benchmark::State& s) {
  fast(s, 0.25, true);
}

BENCHMARK(BM_Saliency_reference)
    ->Name("BM_Saliency/reference")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Saliency_vsep)->Name("BM_Saliency/vsep")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Saliency_vsep_quarter)
    ->Name("BM_Saliency/vsep_quarter")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Saliency_reference_quarter)
    ->Name("BM_Saliency/reference_quarter")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Saliency_reference_serial)
    ->Name("BM_Saliency/reference/serial")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Saliency_vsep_serial)
    ->Name("BM_Saliency/vsep/serial")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Saliency_vsep_quarter_serial)
    ->Name("BM_Saliency/vsep_quarter/serial")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace vsep
