// Rendering one RGB-D frame of the arena: the simulator's camera (coherent tiles through
// rtcIntersect1M) against one rtcIntersect1 call per pixel, at 1 and 2 threads.
//
// BM_RenderFrame/<impl>/<width>x<height>/threads:<n>, counters Mrays/s and Mrays/s/core (one
// primary ray per pixel; per CPU time of the calling thread at 1 thread, per wall-clock time
// at 2 threads). Frozen input: data/scenes/arena.yaml seen from (5.5, 1.2, 1.0)
// with yaw 80 degrees (the mannequin, the T-bar painting and the T wall in view). Do not
// change, or results stop being comparable.

#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <memory>
#include <numbers>
#include <string>

#include "vsep/io/scene_file.hpp"
#include "vsep/sim/camera.hpp"

namespace vsep {
namespace {

const sim::World& arena() {
  static const auto world = std::make_unique<sim::World>(
      io::load_scene(std::string(VSEP_SOURCE_DIR) + "/data/scenes/arena.yaml"));
  return *world;
}

Pose frozen_pose() {
  return body_pose({Vec3d(5.5, 1.2, 1.0), 80.0 * std::numbers::pi / 180.0}) *
         camera_mount(17.5 * std::numbers::pi / 180.0);
}

/// Baseline: the same image with one incoherent rtcIntersect1 per pixel, rows in parallel.
void render_single_rays(const WorldScene& scene, const PinholeIntrinsics& K, const Pose& T_W_C,
                        const RenderConfig& config, cv::Mat& bgr, cv::Mat& depth) {
  const Eigen::Matrix3f R = T_W_C.linear().cast<float>();
  const Vec3f o = T_W_C.translation().cast<float>();
  tbb::parallel_for(tbb::blocked_range<int>(0, K.height), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v < rows.end(); ++v)
      for (int u = 0; u < K.width; ++u) {
        WorldRay ray;
        ray.origin = o;
        ray.dir = R * K.unproject(u, v).cast<float>();
        const WorldHit h = scene.intersect(ray);
        const Vec3f rgb = shade(scene, h, config).cwiseMin(1.0f) * 255.0f;
        bgr.at<cv::Vec3b>(v, u) =
            cv::Vec3b(static_cast<uint8_t>(rgb.z()), static_cast<uint8_t>(rgb.y()),
                      static_cast<uint8_t>(rgb.x()));
        depth.at<float>(v, u) = h.hit() && h.t <= config.max_depth_m ? h.t : 0.0f;
      }
  });
}

void BM_RenderFrame(benchmark::State& state, bool coherent, double scale, int threads) {
  const sim::World& world = arena();
  const PinholeIntrinsics K = table_one_intrinsics().scaled(scale);
  const RenderConfig config;
  const Pose T_W_C = frozen_pose();
  cv::Mat bgr(K.height, K.width, CV_8UC3), depth(K.height, K.width, CV_32FC1);
  tbb::task_arena arena_threads(threads);
  for (auto _ : state) {
    arena_threads.execute([&] {
      if (coherent) {
        RenderedView view = render_rgbd(world.scene(), K, T_W_C, config);
        benchmark::DoNotOptimize(view.depth_m.data);
      } else {
        render_single_rays(world.scene(), K, T_W_C, config, bgr, depth);
        benchmark::DoNotOptimize(depth.data);
      }
    });
  }
  const double rays = static_cast<double>(K.width) * K.height;
  state.counters["Mrays/s"] = benchmark::Counter(
      rays * static_cast<double>(state.iterations()) / 1e6, benchmark::Counter::kIsRate);
  state.counters["Mrays/s/core"] = benchmark::Counter(
      rays * static_cast<double>(state.iterations()) / 1e6 / threads, benchmark::Counter::kIsRate);
}

[[maybe_unused]] const bool registered = [] {
  for (const auto& [impl, coherent] : {std::pair{"vsep", true}, std::pair{"embree1", false}})
    for (const double scale : {0.25, 1.0})
      for (const int threads : {1, 2}) {
        const PinholeIntrinsics K = table_one_intrinsics().scaled(scale);
        const std::string name = std::string("BM_RenderFrame/") + impl + "/" +
                                 std::to_string(K.width) + "x" + std::to_string(K.height) +
                                 "/threads:" + std::to_string(threads);
        auto* b = benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& s) {
          BM_RenderFrame(s, coherent, scale, threads);
        });
        b->Unit(benchmark::kMillisecond);
        // One thread: the calling thread does all the work in its arena, so CPU time is the
        // per-core cost even on a loaded machine. More threads: wall-clock time.
        if (threads > 1) b->UseRealTime();
      }
  return true;
}();

}  // namespace
}  // namespace vsep
