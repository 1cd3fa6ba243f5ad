// The Engine facade: a planning step on a simulated map, the deadline contract, thread
// safety of integrate() against plan(), determinism.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>

#include "support/sim_frames.hpp"
#include "support/test_paths.hpp"
#include "vsep/engine.hpp"

namespace vsep {
namespace {

EngineConfig engine_config(const sim::World& world, uint64_t seed) {
  EngineConfig c;
  c.map.bounds = world.bounds();
  c.planner.seed = seed;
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

/// The message of the std::invalid_argument that Engine's constructor throws ("" if none).
std::string rejection(const EngineConfig& c) {
  try {
    const Engine engine(c);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(EngineConfig, EachModuleGetsTheOneValueOfEachQuantity) {
  EngineConfig c;
  c.map.bounds = {Vec3d(0, 0, 0), Vec3d(4, 4, 2)};
  c.map.resolution_m = 0.25;
  c.camera.sensor_range_m = 6.5;
  c.camera.planner_range_m = 5.5;
  c.camera.pitch_down_rad = 0.3;
  c.camera.fov_vertical_rad = 0.9;
  c.camera.fov_horizontal_rad = 1.4;
  c.camera.intrinsics.fx = 600.0;
  c.camera.intrinsics.fy = 610.0;
  c.camera.frame_scale = 0.5;
  c.saliency.threshold = 140.0f;
  c.gains.tau = 3e4;
  const ModuleConfigs m = derive(c);
  EXPECT_EQ(m.perception.map.resolution_m, 0.25);
  EXPECT_EQ(m.gains.resolution_m, 0.25);
  EXPECT_EQ(m.perception.integration.max_range_m, 6.5);
  EXPECT_EQ(m.perception.saliency_mapping.max_range_m, 6.5);
  EXPECT_EQ(m.gains.camera.max_range_m, 5.5);
  EXPECT_EQ(m.gains.camera.pitch_down_rad, 0.3);
  EXPECT_EQ(m.gains.camera.fov_vertical_rad, 0.9);
  EXPECT_EQ(m.gains.camera.fov_horizontal_rad, 1.4);
  EXPECT_EQ(m.gains.fx, 600.0);
  EXPECT_EQ(m.gains.fy, 610.0);
  EXPECT_EQ(m.perception.render_scale, 0.5);
  EXPECT_EQ(m.perception.saliency_mapping.s_thres, 140.0f);
  EXPECT_EQ(m.gains.tau, 3e4);
}

TEST(EngineConfig, DefaultsAreTheModulesDefaults) {
  EngineConfig c;
  c.map.bounds = {Vec3d(0, 0, 0), Vec3d(4, 4, 2)};
  const ModuleConfigs m = derive(c);
  const GainConfig g;
  EXPECT_EQ(m.gains.camera.max_range_m, g.camera.max_range_m);
  EXPECT_EQ(m.gains.camera.pitch_down_rad, g.camera.pitch_down_rad);
  EXPECT_EQ(m.gains.resolution_m, g.resolution_m);
  EXPECT_EQ(m.gains.fx, g.fx);
  EXPECT_EQ(m.gains.fy, g.fy);
  EXPECT_EQ(m.gains.tau, g.tau);
  const PerceptionConfig p;
  EXPECT_EQ(m.perception.integration.max_range_m, p.integration.max_range_m);
  EXPECT_EQ(m.perception.saliency_mapping.max_range_m, p.saliency_mapping.max_range_m);
  EXPECT_EQ(m.perception.saliency_mapping.full_res_pixel_stride,
            p.saliency_mapping.full_res_pixel_stride);
  EXPECT_EQ(m.perception.render_scale, p.render_scale);
}

TEST(EngineConfig, BadValuesAreRejectedNamingTheField) {
  EngineConfig ok;
  ok.map.bounds = {Vec3d(0, 0, 0), Vec3d(4, 4, 2)};
  EXPECT_EQ(rejection(ok), "");
  struct Case {
    void (*set)(EngineConfig&);
    const char* field;
  };
  const Case cases[] = {
      {[](EngineConfig& c) { c.camera.planner_range_m = -1.0; },
       "EngineConfig.camera.planner_range_m: "},
      {[](EngineConfig& c) { c.camera.fov_vertical_rad = 0.0; },
       "EngineConfig.camera.fov_vertical_rad: "},
      {[](EngineConfig& c) { c.camera.fov_horizontal_rad = 4.0; },
       "EngineConfig.camera.fov_horizontal_rad: "},
      {[](EngineConfig& c) { c.camera.pitch_down_rad = 2.0; },
       "EngineConfig.camera.pitch_down_rad: "},
      {[](EngineConfig& c) { c.camera.sensor_range_m = 0.0; },
       "EngineConfig.camera.sensor_range_m: "},
      {[](EngineConfig& c) { c.camera.intrinsics.fx = 0.0; }, "EngineConfig.camera.intrinsics: "},
      {[](EngineConfig& c) { c.camera.frame_scale = 0.0; }, "EngineConfig.camera.frame_scale: "},
      {[](EngineConfig& c) { c.map.resolution_m = 3.0; }, "EngineConfig.map.resolution_m: "},
      {[](EngineConfig& c) { c.map.resolution_m = 0.01; }, "EngineConfig.camera.planner_range_m: "},
      {[](EngineConfig& c) { c.map.bounds = {}; }, "EngineConfig.map.bounds: "},
      {[](EngineConfig& c) { c.map.margin_m = -1.0; }, "EngineConfig.map.margin_m: "},
      {[](EngineConfig& c) { c.map.occupancy.prob_hit = 0.4f; }, "EngineConfig.map.occupancy: "},
      {[](EngineConfig& c) { c.depth.min_range_m = 9.0; }, "EngineConfig.depth.min_range_m: "},
      {[](EngineConfig& c) { c.depth.pixel_stride = 0; }, "EngineConfig.depth.pixel_stride: "},
      {[](EngineConfig& c) { c.saliency.gamma = 2.0f; }, "EngineConfig.saliency.gamma: "},
      {[](EngineConfig& c) { c.saliency.threshold = 300.0f; }, "EngineConfig.saliency.threshold: "},
      {[](EngineConfig& c) { c.saliency.ior_threshold = -1.0f; },
       "EngineConfig.saliency.ior_threshold: "},
      {[](EngineConfig& c) { c.saliency.min_pixel_value = 256.0f; },
       "EngineConfig.saliency.min_pixel_value: "},
      {[](EngineConfig& c) { c.saliency.beta = -1.0; }, "EngineConfig.saliency.beta: "},
      {[](EngineConfig& c) { c.saliency.spill_radius_px = -1.0; },
       "EngineConfig.saliency.spill_radius_px: "},
      {[](EngineConfig& c) { c.saliency.spill_depth_ratio = 0.9; },
       "EngineConfig.saliency.spill_depth_ratio: "},
      {[](EngineConfig& c) { c.saliency.pixel_stride = 0; },
       "EngineConfig.saliency.pixel_stride: "},
      {[](EngineConfig& c) { c.saliency.ior_clock = static_cast<IorClockUnit>(7); },
       "EngineConfig.saliency.ior_clock: "},
      {[](EngineConfig& c) { c.saliency.model.processing_scale = 0.0; },
       "EngineConfig.saliency.model.processing_scale: "},
      {[](EngineConfig& c) { c.gains.tau = -1.0; }, "EngineConfig.gains.tau: "},
      {[](EngineConfig& c) { c.planner.exploration.lambda = -1.0; },
       "EngineConfig.planner.exploration.lambda: "},
      {[](EngineConfig& c) { c.planner.gaze.period_s = 0.0; },
       "EngineConfig.planner.gaze.period_s: "},
      {[](EngineConfig& c) { c.planner.motion.v_t_m_s = 0.0; },
       "EngineConfig.planner.motion.v_t_m_s: "},
      {[](EngineConfig& c) { c.planner.saliency.budget.nu = 0; },
       "EngineConfig.planner.saliency.budget.nu: "},
      {[](EngineConfig& c) { c.threads = -1; }, "EngineConfig.threads: "},
  };
  for (const Case& k : cases) {
    EngineConfig c = ok;
    k.set(c);
    const std::string e = rejection(c);
    EXPECT_EQ(e.rfind(k.field, 0), 0u) << "expected '" << k.field << "...', got '" << e << "'";
  }
}

}  // namespace
}  // namespace vsep
