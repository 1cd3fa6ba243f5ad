// Concurrency soak (issue 25, label soak): an Engine fed camera frames at 30 Hz on one thread
// while another thread plans in a loop with deadlines drawn from 5-50 ms, for
// VSEP_SOAK_SECONDS (default 20 s; the long run of the closing note sets minutes). Checked:
// - every frame is integrated, no plan reports kInternalError, no exception escapes;
// - every plan returns within 5 ms of its deadline at p99.9 (not under the sanitizers, whose
//   slowdown is not the engine's);
// - resident memory does not grow after the warm-up (the first pass over the flight, after
//   which the map stops growing) by more than 16 MB;
// - the map does not depend on the planning beside it: the same frames integrated by a fresh
//   engine with no planner give the same map, byte for byte.
// The frames are rendered before the soak (a flight through the arena, replayed with new
// stamps), so that the two soak threads call nothing but the Engine.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <random>
#include <thread>

#include "support/sim_frames.hpp"
#include "support/test_paths.hpp"
#include "vsep/engine.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/io/scene_file.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

namespace vsep {
namespace {

double resident_mb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / 1048576.0;
}

/// VSEP_SOAK_SECONDS, or 20 s (40 s under the sanitizers, where a frame takes longer than
/// the 30 Hz period and one pass over the flight takes longer).
double soak_seconds() {
  const char* s = std::getenv("VSEP_SOAK_SECONDS");
  return s != nullptr ? std::atof(s) : (kSanitized ? 40.0 : 20.0);
}

EngineConfig soak_config(const sim::World& world) {
  EngineConfig c;
  c.map.bounds = world.bounds();
  c.camera.frame_scale = 0.25;
  c.threads = 1;                // one core per entry point
  c.planner.endurance_s = 1e6;  // the planner explores for the whole soak, never "mission over"
  return c;
}

void soak() {
  test::SimSetup sim;
  sim.world = std::make_unique<sim::World>(io::load_scene(test::data_path("scenes/arena.yaml")));
  sim.camera = std::make_unique<sim::SimCamera>(*sim.world, sim::CameraConfig{});
  const State4 start = sim.world->start();
  std::vector<State4> loop = test::turn_on_the_spot(start);
  State4 ahead = start;
  ahead.position.x() += 1.0;
  loop.push_back(ahead);
  for (const State4& s : test::turn_on_the_spot(ahead))
    loop.push_back(s);
  loop.push_back(start);
  const std::vector<CameraFrame> flight = test::fly(sim, start, loop);
  ASSERT_GT(flight.size(), 100u);

  Engine engine(soak_config(*sim.world));
  const double seconds = soak_seconds();
  const auto period = std::chrono::microseconds(33333);  // 30 Hz
  std::vector<CameraFrame> fed;                          // what was integrated, in order
  fed.reserve(static_cast<std::size_t>(seconds * 30.0) + 64);
  std::atomic<bool> done{false};
  std::atomic<int> bad_plans{0};
  std::vector<double> lateness_ms;  // reserved: the test's own growth is not the engine's
  lateness_ms.reserve(static_cast<std::size_t>(seconds * 2000.0) + 1024);
  // The robot as of the last frame integrated: the planner plans from there, as on board.
  std::mutex now_mutex;
  PlanRequest now{start, 1.0};
  std::thread planner([&] {
    tbb::task_arena one(1);
    one.execute([&] {
      std::mt19937 rng(25);
      std::uniform_int_distribution<int> deadline_ms(5, 50);
      while (!done.load()) {
        const auto deadline = SteadyClock::now() + std::chrono::milliseconds(deadline_ms(rng));
        const PlanRequest q = [&] {
          std::lock_guard lock(now_mutex);
          return now;
        }();
        const PlanResult r = engine.plan(q, deadline);
        const auto back = SteadyClock::now();
        if (lateness_ms.size() < lateness_ms.capacity())
          lateness_ms.push_back(std::chrono::duration<double, std::milli>(back - deadline).count());
        if (r.status == PlanStatus::kInternalError) ++bad_plans;
      }
    });
  });
  int rejected = 0;
  double rss_after_warmup = 0.0, rss_max = 0.0;
  const auto t0 = SteadyClock::now();
  auto next = t0;
  tbb::task_arena one(1);
  // For the soak's time, and at least one pass over the flight and a bit (a sanitized
  // build integrates slower than 30 Hz).
  for (std::size_t i = 0;
       SteadyClock::now() - t0 < std::chrono::duration<double>(seconds) || i < flight.size() + 30;
       ++i) {
    CameraFrame f = flight[i % flight.size()];
    f.stamp_s = 1.0 + static_cast<double>(i) / 30.0;  // the replayed flight, later each time
    rejected += one.execute([&] { return engine.integrate(f).ok(); }) ? 0 : 1;
    {
      // The body state of the frame: the camera sits at the body's origin, its optical axis
      // (third column) along the body's x axis pitched down.
      const Eigen::Matrix3d R = f.T_W_C.rotation();
      std::lock_guard lock(now_mutex);
      now = {{f.T_W_C.translation(), std::atan2(R(1, 2), R(0, 2))}, f.stamp_s};
    }
    fed.push_back(std::move(f));
    if (i + 1 == flight.size()) rss_after_warmup = resident_mb();
    if (i >= flight.size()) rss_max = std::max(rss_max, resident_mb());
    next += period;
    std::this_thread::sleep_until(next);
  }
  done = true;
  planner.join();

  ASSERT_GT(fed.size(), flight.size()) << "the soak must outlast the warm-up (one pass)";
  EXPECT_EQ(rejected, 0);
  EXPECT_EQ(bad_plans.load(), 0);
  std::vector<double> late = lateness_ms;
  std::sort(late.begin(), late.end());
  const double p999 = late[std::min(
      late.size() - 1, static_cast<std::size_t>(0.999 * static_cast<double>(late.size())))];
  const double growth = rss_max - rss_after_warmup;
  std::printf(
      "[ soak     ] %.0f s: %zu frames at 30 Hz, %zu plans; lateness past the deadline "
      "p50 %.2f ms, p99.9 %.2f ms, max %.2f ms; resident memory %.1f MB after the "
      "warm-up, at most %.1f MB after it (+%.1f MB)\n",
      seconds, fed.size(), late.size(), late[late.size() / 2], p999, late.back(), rss_after_warmup,
      rss_max, growth);
  if (!kSanitized) {
    EXPECT_LE(p999, 5.0) << "plans return within 5 ms of their deadline at p99.9";
  }
  if (!kSanitized) {  // the sanitizers' own shadow memory and histories grow
    EXPECT_LE(growth, 16.0) << "resident memory grew after the warm-up";
  }

  // The same frames, no planner: the same map.
  Engine alone(soak_config(*sim.world));
  one.execute([&] {
    for (const CameraFrame& f : fed)
      ASSERT_TRUE(alone.integrate(f).ok());
  });
  EXPECT_EQ(io::encode_map(*engine.map_snapshot()), io::encode_map(*alone.map_snapshot()))
      << "the map depends on the planning that ran beside it";
}

// As in test_engine_threads: everything in single-thread arenas (the engine's threads = 1
// too), so that no TBB worker runs, whose hand-overs inside the uninstrumented libtbb and
// libembree ThreadSanitizer would report as races (it did, in the world's scene build).
TEST(Soak, IntegrateAt30HzWhilePlanningWithDeadlines) {
  tbb::task_arena serial(1);
  serial.execute([] { soak(); });
}

}  // namespace
}  // namespace vsep
