// integrate() on one thread while plan() runs on another: run under ThreadSanitizer in CI
// (label tsan), and as an ordinary unit test. Small frames so it stays quick under TSan.
//
// Everything runs in single-thread arenas (the engine's threads = 1), so that no TBB worker
// thread is involved: TBB's own synchronisation lives in the uninstrumented libtbb, which
// ThreadSanitizer cannot see and would report as races. What remains is what the test is
// about: the engine's two entry points on two threads, synchronised by the engine alone.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <thread>

#include "support/sim_frames.hpp"
#include "support/test_paths.hpp"
#include "vsep/engine.hpp"
#include "vsep/io/scene_file.hpp"

namespace vsep {
namespace {

void integrate_while_planning() {
  test::SimSetup sim;
  sim.world = std::make_unique<sim::World>(io::load_scene(test::data_path("scenes/e_x.yaml")));
  sim::CameraConfig cam;
  cam.render_scale = 0.1;  // 128 x 72
  sim.camera = std::make_unique<sim::SimCamera>(*sim.world, cam);
  const State4 start = sim.world->start();
  const std::vector<CameraFrame> frames = test::fly(sim, start, test::turn_on_the_spot(start));
  ASSERT_GT(frames.size(), 20u);

  EngineConfig c;
  c.map.bounds = sim.world->bounds();
  c.camera.frame_scale = 0.1;
  c.planner.exploration.n_max = 40;
  c.planner.saliency.n_max = 60;
  c.planner.saliency.n_hard_max = 60;
  c.threads = 1;
  Engine engine(c);
  const std::size_t warmup = frames.size() / 2;
  for (std::size_t i = 0; i < warmup; ++i)
    ASSERT_TRUE(engine.integrate(frames[i]).ok());

  std::atomic<bool> done{false};
  std::atomic<int> plans{0}, bad{0};
  std::thread planner([&] {
    tbb::task_arena serial(1);
    serial.execute([&] {
      while (!done.load() || plans.load() < 2) {
        const PlanResult r = engine.plan({start, frames[warmup].stamp_s},
                                         SteadyClock::now() + std::chrono::milliseconds(50));
        if (r.status == PlanStatus::kInternalError || r.status == PlanStatus::kInvalidInput) ++bad;
        if (r.has_path() && r.path.front().position != start.position) ++bad;
        ++plans;
        (void)engine.map_snapshot();
        (void)engine.phase();
      }
    });
  });
  int rejected = 0;
  for (std::size_t i = warmup; i < frames.size(); ++i)
    rejected += engine.integrate(frames[i]).ok() ? 0 : 1;
  done = true;
  planner.join();
  EXPECT_EQ(rejected, 0);
  EXPECT_EQ(bad.load(), 0);
  std::printf("%zu frames integrated while %d plans ran\n", frames.size() - warmup, plans.load());
}

TEST(EngineThreads, IntegrateAndPlanConcurrently) {
  tbb::task_arena serial(1);
  serial.execute([] { integrate_while_planning(); });
}

}  // namespace
}  // namespace vsep
