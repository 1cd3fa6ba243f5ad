// BM_Perception/vsep: one camera frame through the whole perception pipeline
// (Perception::integrate: saliency image, depth integration, map-scene update, saliency
// projection, IOR) on the arena map, at render scale 0.25 (320 x 180) and at the full
// 1280 x 720, on one thread (the target of issue #5 is for one core): a TBB arena of one
// thread and cv::setNumThreads(1); wall time.
//
// Frozen inputs (do not change, or results stop being comparable): data/scenes/arena.yaml
// with the Table I camera (noiseless), r = 0.2 m; the map is built by the frames of a full
// turn on the spot at the scene's start followed by a flight to (4.0, 3.0, 1.0) yaw 0; the
// timed frame is the last of them, integrated again and again with its stamp advanced by
// 0.25 s per iteration (the map is in its steady state: the frame changes few voxels, as a
// frame of a hovering robot would). The per-step split is reported as counters (ms per
// frame, from PerceptionTimings). BM_Perception/vsep_moving flies the whole flight instead.

#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <map>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <optional>
#include <string>
#include <vector>

#include "support/sim_frames.hpp"
#include "support/test_paths.hpp"
#include "vsep/engine/perception.hpp"
#include "vsep/io/scene_file.hpp"

namespace vsep {
namespace {

struct Fixture {
  std::unique_ptr<sim::World> world;
  std::unique_ptr<sim::SimCamera> camera;
  std::vector<CameraFrame> frames;
};

const Fixture& fixture(double scale) {
  static std::map<double, Fixture> cache;
  auto it = cache.find(scale);
  if (it != cache.end()) return it->second;
  Fixture f;
  f.world = std::make_unique<sim::World>(io::load_scene(test::data_path("scenes/arena.yaml")));
  sim::CameraConfig cc;
  cc.render_scale = scale;
  f.camera = std::make_unique<sim::SimCamera>(*f.world, cc);
  const State4 start = f.world->start();
  std::vector<State4> path = test::turn_on_the_spot(start);
  path.push_back({Vec3d(4.0, 3.0, 1.0), 0.0});
  sim::SimRobot robot(*f.camera, start, sim::RobotConfig{});
  (void)robot.follow(path, [&](const CameraFrame& frame) { f.frames.push_back(frame); });
  return cache.emplace(scale, std::move(f)).first->second;
}

/// OpenCV's own worker threads limited to the benchmark's thread count while it lives, as the
/// TBB arena limits vsep's (bench_saliency.cpp does the same).
struct OpenCvThreads {
  explicit OpenCvThreads(int n) : saved(cv::getNumThreads()) { cv::setNumThreads(n); }
  ~OpenCvThreads() { cv::setNumThreads(saved); }
  int saved;
};

/// Adds a frame's per-step timings to `sum`.
void add(PerceptionTimings& sum, const PerceptionTimings& t) {
  sum.saliency_ms += t.saliency_ms;
  sum.integration_ms += t.integration_ms;
  sum.scene_ms += t.scene_ms;
  sum.projection_ms += t.projection_ms;
  sum.ior_ms += t.ior_ms;
}

/// The per-step counters, ms per frame: `sum` over `frames` frames.
void report_steps(benchmark::State& state, const PerceptionTimings& sum, double frames) {
  state.counters["saliency_ms"] = sum.saliency_ms / frames;
  state.counters["integration_ms"] = sum.integration_ms / frames;
  state.counters["scene_ms"] = sum.scene_ms / frames;
  state.counters["projection_ms"] = sum.projection_ms / frames;
  state.counters["ior_ms"] = sum.ior_ms / frames;
}

void BM_Perception(benchmark::State& state) {
  const double scale = static_cast<double>(state.range(0)) / 100.0;
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  const OpenCvThreads cv_threads(static_cast<int>(state.range(1)));
  const Fixture& fx = fixture(scale);
  PerceptionConfig pc;
  pc.map.bounds = fx.world->bounds();
  pc.map.resolution_m = 0.2;
  pc.render_scale = scale;
  Perception p(pc);
  arena.execute([&] {
    for (const CameraFrame& f : fx.frames)
      if (!p.integrate(f).ok()) state.SkipWithError("a warm-up frame was rejected");
  });
  CameraFrame frame = fx.frames.back();
  PerceptionTimings sum;
  FrameResult r;
  for (auto _ : state) {
    frame.stamp_s += 0.25;
    arena.execute([&] { r = p.integrate(frame); });
    if (!r.ok()) {
      state.SkipWithError(r.message.c_str());
      break;
    }
    add(sum, r.timings);
    benchmark::DoNotOptimize(r);
  }
  report_steps(state, sum, static_cast<double>(state.iterations()));
  state.counters["salient_voxels"] = static_cast<double>(p.map().salient_voxels().size());
  state.SetLabel(std::to_string(frame.K.width) + "x" + std::to_string(frame.K.height));
}
// The moving flight: one iteration flies the whole flight above (the turn on the spot, then
// the flight to (4, 3, 1)), every frame into a fresh Perception whose map grows as it goes,
// as on a flying robot. Every frame differs from the one before, so the map scene update and
// the projection see new voxels each time, unlike BM_Perception/vsep's hovering frame. The
// time is per flight; `ms_per_frame` divides it by the flight's frames (`flight_frames`).
void BM_PerceptionMoving(benchmark::State& state) {
  const double scale = static_cast<double>(state.range(0)) / 100.0;
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  const OpenCvThreads cv_threads(static_cast<int>(state.range(1)));
  const Fixture& fx = fixture(scale);
  PerceptionConfig pc;
  pc.map.bounds = fx.world->bounds();
  pc.map.resolution_m = 0.2;
  pc.render_scale = scale;
  std::optional<Perception> p;
  {  // one untimed flight first, as every comparing benchmark warms up
    p.emplace(pc);
    for (const CameraFrame& frame : fx.frames)
      arena.execute([&] { (void)p->integrate(frame); });
  }
  PerceptionTimings sum;
  double seconds = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    p.emplace(pc);  // the last flight's map is freed here, outside the timing
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    for (const CameraFrame& frame : fx.frames) {
      FrameResult r;
      arena.execute([&] { r = p->integrate(frame); });
      if (!r.ok()) {
        state.SkipWithError(r.message.c_str());
        return;
      }
      add(sum, r.timings);
      benchmark::DoNotOptimize(r);
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double frames = static_cast<double>(fx.frames.size() * state.iterations());
  state.counters["ms_per_frame"] = 1e3 * seconds / frames;
  report_steps(state, sum, frames);
  state.counters["flight_frames"] = static_cast<double>(fx.frames.size());
  state.SetItemsProcessed(static_cast<int64_t>(frames));
}
BENCHMARK(BM_PerceptionMoving)
    ->Name("BM_Perception/vsep_moving")
    ->ArgNames({"scale", "threads"})
    ->Args({25, 1})
    ->Args({100, 1})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Perception)
    ->Name("BM_Perception/vsep")
    ->ArgNames({"scale", "threads"})
    ->Args({25, 1})
    ->Args({100, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vsep
