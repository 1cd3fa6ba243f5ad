#include <gtest/gtest.h>

#include "vsep/engine/planner/time_budget.hpp"

namespace vsep {
namespace {

// Eq. (10) and the windowed rate on hand values: exact up to double rounding.
constexpr double kTol = 1e-12;
// t_S^max = (1 + zeta) t_E with zeta = 1/3 from a division chain: a looser rounding slack.
constexpr double kMaxTimeTolerance_s = 1e-9;

TEST(TimeBudget, Eq10OnHandValues) {
  // ε = 0.5, e_rate = 0.01 /s → t_req = 50 s; t_r = 75 s → ζ = 0.5.
  EXPECT_NEAR(budget_zeta(0.5, 0.01, 75.0, 1.0), 0.5, kTol);
  // Clamped at ζ_max.
  EXPECT_NEAR(budget_zeta(0.5, 0.01, 500.0, 1.0), 1.0, kTol);
  EXPECT_NEAR(budget_zeta(0.5, 0.01, 500.0, 3.0), 3.0, kTol);
  // t_r < t_req: no spare time.
  EXPECT_NEAR(budget_zeta(0.5, 0.01, 20.0, 1.0), 0.0, kTol);
  // Stalled exploration: e_rate = 0 → t_req = ∞ → ζ = 0.
  EXPECT_NEAR(budget_zeta(0.5, 0.0, 1000.0, 1.0), 0.0, kTol);
  // Fully explored: t_req = 0 → ζ_max.
  EXPECT_NEAR(budget_zeta(1.0, 0.01, 10.0, 1.0), 1.0, kTol);
}

TEST(TimeBudget, RateOverTheLastNuIterations) {
  TimeBudgetConfig c;
  c.nu = 3;
  c.zeta_max = 2.0;
  TimeBudget b(c);
  EXPECT_LT(b.exploration_rate(), 0.0);
  EXPECT_NEAR(b.max_time_s(10.0, 100.0, 0.0), 30.0, kTol);  // no rate yet: ζ_max
  b.record(0.0, 0.00);
  b.record(10.0, 0.50);  // an early burst that falls out of the window
  b.record(20.0, 0.60);
  b.record(30.0, 0.65);
  b.record(40.0, 0.70);
  // Window of ν + 1 = 4 samples: (10, 0.5) .. (40, 0.7) → 0.2 / 30 s.
  EXPECT_NEAR(b.exploration_rate(), 0.2 / 30.0, kTol);
  // t_req = 0.3 / (0.2 / 30) = 45 s; t_r = 60 s → ζ = 1/3; t_S^max = 4/3 t_E.
  EXPECT_NEAR(b.zeta(60.0, 0.7), 1.0 / 3.0, kTol);
  EXPECT_NEAR(b.max_time_s(12.0, 60.0, 0.7), 16.0, kMaxTimeTolerance_s);
}

TEST(TimeBudget, FixedRatioMode) {
  TimeBudgetConfig c;
  c.mode = TimeBudgetConfig::Mode::kFixedRatio;
  c.fixed_ratio = 2.0;
  TimeBudget b(c);
  b.record(0.0, 0.1);
  b.record(10.0, 0.1);  // stalled, irrelevant in fixed mode
  EXPECT_NEAR(b.max_time_s(7.0, 5.0, 0.1), 14.0, kTol);
}

TEST(TimeBudget, RejectsBadConfig) {
  TimeBudgetConfig c;
  c.nu = 0;
  EXPECT_THROW(TimeBudget{c}, std::invalid_argument);
  c = {};
  c.zeta_max = -1;
  EXPECT_THROW(TimeBudget{c}, std::invalid_argument);
}

}  // namespace
}  // namespace vsep
