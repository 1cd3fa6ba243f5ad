// The Engine facade: a planning step on a simulated map, the deadline contract, thread
// safety of integrate() against plan(), determinism.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "support/sim_frames.hpp"
#include "support/test_paths.hpp"
#include "vsep/engine.hpp"

namespace vsep {
namespace {

EngineConfig engine_config(const sim::World& world, uint64_t seed) {
  EngineConfig c;
  c.perception.map.bounds = world.bounds();
  c.planner.seed = seed;
  c.gains.camera = CameraModel::table_i();
  return c;
}

class EngineEx : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim_ = new test::SimSetup(test::load_sim(test::data_path("scenes/e_x.yaml")));
    frames_ = new std::vector<CameraFrame>(
        test::fly(*sim_, sim_->world->start(), test::turn_on_the_spot(sim_->world->start())));
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete sim_;
  }
  static test::SimSetup* sim_;
  static std::vector<CameraFrame>* frames_;
};
test::SimSetup* EngineEx::sim_ = nullptr;
std::vector<CameraFrame>* EngineEx::frames_ = nullptr;

TEST_F(EngineEx, PlansACollisionFreePathAfterTheInitialTurn) {
  Engine engine(engine_config(*sim_->world, 1));
  for (const CameraFrame& f : *frames_)
    ASSERT_TRUE(engine.integrate(f).ok());
  const State4 xi = sim_->world->start();
  const PlanResult r = engine.plan({xi, frames_->back().stamp_s});
  ASSERT_TRUE(r.has_path()) << to_string(r.status) << ": " << r.message;
  EXPECT_EQ(r.status, PlanStatus::kPathFound);
  EXPECT_EQ(r.path.front().position, xi.position);
  EXPECT_GT(r.exploration_gain, 0.0);
  // Every segment is free in the map and in the true world.
  const auto map = engine.map_snapshot();
  const CollisionChecker cc(*map, engine.config().planner.collision, xi.position);
  for (std::size_t i = 1; i < r.path.size(); ++i) {
    EXPECT_TRUE(cc.segment_free(r.path[i - 1].position, r.path[i].position));
    for (int s = 0; s <= 10; ++s)
      EXPECT_TRUE(sim_->world->is_free(interpolate(r.path[i - 1], r.path[i], s / 10.0).position));
  }
  std::printf(
      "path of %zu waypoints, exploration gain %.2f m^3, planning %.1f ms (T^E %zu nodes, T^S %zu "
      "nodes)\n",
      r.path.size(), r.exploration_gain, r.timings.total_ms, r.exploration_tree.size(),
      r.saliency_tree.size());
}

TEST_F(EngineEx, SameSeedSameFramesSamePath) {
  auto run = [&](int threads) {
    EngineConfig c = engine_config(*sim_->world, 7);
    c.threads = threads;
    Engine engine(c);
    for (const CameraFrame& f : *frames_)
      EXPECT_TRUE(engine.integrate(f).ok());
    return engine.plan({sim_->world->start(), frames_->back().stamp_s});
  };
  const PlanResult a = run(1), b = run(2);
  ASSERT_EQ(a.path.size(), b.path.size());
  for (std::size_t i = 0; i < a.path.size(); ++i) {
    EXPECT_EQ(a.path[i].position, b.path[i].position);
    EXPECT_EQ(a.path[i].yaw_rad, b.path[i].yaw_rad);
  }
  EXPECT_EQ(a.exploration_gain, b.exploration_gain);
  EXPECT_EQ(a.saliency_gain, b.saliency_gain);
}

TEST_F(EngineEx, ReturnsWithinFiveMillisecondsOfTheDeadline) {
  EngineConfig c = engine_config(*sim_->world, 3);
  c.planner.exploration.n_min = 50000;  // far more than fit in the largest budget
  c.planner.exploration.n_max = 50000;
  Engine engine(c);
  for (const CameraFrame& f : *frames_)
    ASSERT_TRUE(engine.integrate(f).ok());
  // The contract is about the planner's own deadline checks. On a loaded machine (ctest -j2 on
  // two cores) the OS can deschedule the process for longer than the slack, which only ever
  // adds lateness, so each budget is tried kAttempts times and the least late attempt is
  // checked: a planner that ignored the deadline would be late by far more in every attempt.
  // Each attempt re-integrates a frame first, so the map snapshot copy is inside the timing.
  constexpr double kSlackMs = 5.0;
  constexpr int kAttempts = 3;
  double worst = -1e9;
  double stamp_s = frames_->back().stamp_s;
  for (const double budget_ms : {5.0, 20.0, 60.0}) {
    double least_late = 1e9;
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      CameraFrame again = frames_->back();  // frames must come in time order
      stamp_s += 0.25;
      again.stamp_s = stamp_s;
      ASSERT_TRUE(engine.integrate(again).ok());
      const auto deadline =
          SteadyClock::now() + std::chrono::microseconds(static_cast<int64_t>(budget_ms * 1000));
      const PlanResult r = engine.plan({sim_->world->start(), stamp_s}, deadline);
      const double late_ms =
          std::chrono::duration<double, std::milli>(SteadyClock::now() - deadline).count();
      least_late = std::min(least_late, late_ms);
      EXPECT_EQ(r.status, PlanStatus::kDeadlineBestSoFar)
          << to_string(r.status) << " " << r.message;
      std::printf("budget %4.0f ms, attempt %d: returned %6.2f ms after the deadline\n", budget_ms,
                  attempt, late_ms);
    }
    worst = std::max(worst, least_late);
    EXPECT_LE(least_late, kSlackMs) << "budget " << budget_ms << " ms";
  }
  std::printf("worst (over budgets) of the least late attempt: %.2f ms (contract: %.0f ms)\n",
              worst, kSlackMs);
}

TEST_F(EngineEx, IntegrateAndPlanFromTwoThreads) {
  Engine engine(engine_config(*sim_->world, 5));
  const std::size_t half = frames_->size() / 2;
  for (std::size_t i = 0; i < half; ++i)
    ASSERT_TRUE(engine.integrate((*frames_)[i]).ok());
  std::atomic<bool> done{false};
  std::atomic<int> plans{0}, bad{0};
  std::thread planner([&] {
    while (!done.load()) {
      const PlanResult r = engine.plan({sim_->world->start(), (*frames_)[half].stamp_s},
                                       SteadyClock::now() + std::chrono::milliseconds(30));
      if (r.status == PlanStatus::kInternalError || r.status == PlanStatus::kInvalidInput) ++bad;
      ++plans;
    }
  });
  for (std::size_t i = half; i < frames_->size(); ++i)
    EXPECT_TRUE(engine.integrate((*frames_)[i]).ok());
  // Let the planner run at least twice.
  while (plans.load() < 2)
    std::this_thread::yield();
  done = true;
  planner.join();
  EXPECT_EQ(bad.load(), 0);
  EXPECT_GE(plans.load(), 2);
}

TEST(Engine, RejectsInconsistentConfig) {
  EngineConfig c;
  c.perception.map.bounds = {Vec3d(0, 0, 0), Vec3d(4, 4, 2)};
  c.gains.resolution_m = 0.1;  // the map is at 0.2
  EXPECT_THROW(Engine{c}, std::invalid_argument);
}

}  // namespace
}  // namespace vsep
