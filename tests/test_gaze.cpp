// The heading schedule along a path (planner/gaze.hpp): the limits hold, the path's
// positions and end yaws stay, and the schedule is the best one, checked against an
// exhaustive search over the same bins on small cases.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "vsep/engine/planner/gaze.hpp"

namespace vsep {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTimeTolerance_s = 1e-9;  // rounding of the segment times

/// The default schedule, switched on (the planner's default is off).
GazeConfig on() {
  GazeConfig c;
  c.enabled = true;
  return c;
}

/// A GainSource whose saliency gain (and exploration gain, 0 unless given) is a function
/// of the view.
class FunctionGains final : public GainSource {
 public:
  explicit FunctionGains(std::function<double(const State4&)> f,
                         std::function<double(const State4&)> e = nullptr)
      : f_(std::move(f)), e_(std::move(e)) {}
  void exploration_gains(std::span<const State4> views, std::span<double> out) const override {
    for (std::size_t i = 0; i < views.size(); ++i)
      out[i] = e_ ? e_(views[i]) : 0.0;
    exploration_calls += views.size();
  }
  void saliency_gains(std::span<const State4> views, std::span<double> out) const override {
    for (std::size_t i = 0; i < views.size(); ++i)
      out[i] = f_(views[i]);
    calls += views.size();
  }
  [[nodiscard]] bool any_salient() const override { return true; }
  mutable std::size_t calls = 0;              // saliency gains evaluated
  mutable std::size_t exploration_calls = 0;  // exploration gains evaluated

 private:
  std::function<double(const State4&)> f_;
  std::function<double(const State4&)> e_;
};

/// Gain of looking at `target` from the view: 1 when it is straight ahead, falling to 0 at 60°.
double look_at(const State4& v, const Vec3d& target) {
  const Vec3d d = target - v.position;
  const double off = std::abs(wrap_angle(std::atan2(d.y(), d.x()) - v.yaw_rad));
  return std::max(0.0, 1.0 - off / (kPi / 3.0));
}

double path_time(std::span<const State4> p, const MotionLimits& m) {
  double t = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i)
    t += travel_time_s(p[i - 1], p[i], m);
  return t;
}

/// Distance from q to the polyline through the positions of `p`.
double off_polyline(const std::vector<State4>& p, const Vec3d& q) {
  double best = 1e300;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const Vec3d a = p[i - 1].position, b = p[i].position;
    const double L2 = (b - a).squaredNorm();
    const double s = L2 > 0 ? std::clamp((q - a).dot(b - a) / L2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + s * (b - a) - q).norm());
  }
  return best;
}

TEST(Gaze, KeepsTheLimitsTheVerticesAndTheEndYaws) {
  const MotionLimits m;  // Table I: 0.125 m/s, 15°/s
  const std::vector<State4> path = {{Vec3d(0, 0, 1), 0.3},
                                    {Vec3d(1.0, 0.5, 1), 1.0},
                                    {Vec3d(2.0, 0.2, 1.2), -0.4},
                                    {Vec3d(3.1, 0.0, 1), 2.0}};
  const FunctionGains gains([](const State4& v) { return look_at(v, Vec3d(1.5, 3.0, 1)); });
  const GazeResult r = plan_gaze(path, m, on(), gains);
  ASSERT_TRUE(r.changed);
  EXPECT_GT(r.gain, 0.0);
  EXPECT_EQ(r.path.front().position, path.front().position);
  EXPECT_EQ(r.path.front().yaw_rad, path.front().yaw_rad);
  EXPECT_EQ(r.path.back().position, path.back().position);
  EXPECT_EQ(r.path.back().yaw_rad, path.back().yaw_rad);
  // Every vertex of the path is a waypoint, and every waypoint lies on the path.
  for (const State4& v : path) {
    bool found = false;
    for (const State4& w : r.path)
      found = found || w.position == v.position;
    EXPECT_TRUE(found) << v.position.transpose();
  }
  for (const State4& w : r.path)
    EXPECT_LT(off_polyline(path, w.position), 1e-9);
  // No longer than the path, but for the last segment's one bin of slack (7.5° at 15°/s).
  const double slack_s = (2.0 * kPi / 48.0) / m.yaw_rate_max_rad_s;
  EXPECT_LE(path_time(r.path, m), path_time(path, m) + slack_s + kTimeTolerance_s);
  // The headings look at the target more than the interpolated ones did.
  double before = 0.0, after = 0.0;
  for (double t = 0.0; t < path_time(path, m); t += 0.25) {
    auto at = [&](const std::vector<State4>& p) {
      double s = t;
      for (std::size_t i = 1; i < p.size(); ++i) {
        const double T = travel_time_s(p[i - 1], p[i], m);
        if (s <= T) return state_at(p[i - 1], p[i], m, s);
        s -= T;
      }
      return p.back();
    };
    before += look_at(at(path), Vec3d(1.5, 3.0, 1));
    after += look_at(at(r.path), Vec3d(1.5, 3.0, 1));
  }
  EXPECT_GT(after, 1.5 * before);
}

TEST(Gaze, NoSalientViewLeavesThePathUnchanged) {
  const MotionLimits m;
  const std::vector<State4> path = {{Vec3d(0, 0, 1), 0.0}, {Vec3d(2, 0, 1), 0.5}};
  const FunctionGains none([](const State4&) { return 0.0; });
  const GazeResult r = plan_gaze(path, m, on(), none);
  EXPECT_FALSE(r.changed);
  EXPECT_EQ(none.exploration_calls, 0u);  // nothing salient: the floor costs nothing
  ASSERT_EQ(r.path.size(), path.size());
  EXPECT_EQ(r.path[1].yaw_rad, path[1].yaw_rad);
  GazeConfig off;
  off.enabled = false;
  const FunctionGains some([](const State4& v) { return look_at(v, Vec3d(1, 3, 1)); });
  EXPECT_FALSE(plan_gaze(path, m, off, some).changed);
  EXPECT_EQ(some.calls, 0u);
}

/// (Σ G_S, Σ G_E) of every bin sequence that plan_gaze() may choose (same bins, same limits),
/// by exhaustive search.
std::vector<std::pair<double, double>> all_schedules(const std::vector<State4>& path,
                                                     const MotionLimits& m, double dt, int steps,
                                                     int B, const GainSource& gains) {
  const double T = path_time(path, m);
  const int K = static_cast<int>(std::ceil(T / dt - 1e-9));
  const double delta = 2.0 * kPi / B;
  std::vector<Vec3d> p(static_cast<std::size_t>(K));
  for (int k = 1; k < K; ++k) {
    double s = k * dt;
    for (std::size_t i = 1; i < path.size(); ++i) {
      const double Ti = travel_time_s(path[i - 1], path[i], m);
      if (s <= Ti) {
        p[static_cast<std::size_t>(k)] = state_at(path[i - 1], path[i], m, s).position;
        break;
      }
      s -= Ti;
    }
  }
  std::vector<std::pair<double, double>> out;
  std::vector<int> seq(static_cast<std::size_t>(K), 0);
  std::function<void(int, double, double)> go = [&](int k, double sum_s, double sum_e) {
    if (k == K) {
      const double gap =
          std::abs(wrap_angle(path.back().yaw_rad - (path[0].yaw_rad + seq[K - 1] * delta)));
      if (gap <= m.yaw_rate_max_rad_s * (T - (K - 1) * dt) + delta + 1e-12)
        out.emplace_back(sum_s, sum_e);
      return;
    }
    for (int d = -steps; d <= steps; ++d) {
      seq[static_cast<std::size_t>(k)] = seq[static_cast<std::size_t>(k - 1)] + d;
      const State4 v{p[static_cast<std::size_t>(k)],
                     wrap_angle(path[0].yaw_rad + seq[static_cast<std::size_t>(k)] * delta)};
      double g = 0.0, e = 0.0;
      gains.saliency_gains(std::span<const State4>(&v, 1), std::span<double>(&g, 1));
      gains.exploration_gains(std::span<const State4>(&v, 1), std::span<double>(&e, 1));
      go(k + 1, sum_s + g, sum_e + e);
    }
  };
  go(1, 0.0, 0.0);
  return out;
}

/// The best Σ G_S over all bin sequences that plan_gaze() may choose (-1: none).
double exhaustive_best(const std::vector<State4>& path, const MotionLimits& m, double dt, int steps,
                       int B, const GainSource& gains) {
  double best = -1.0;
  for (const auto& [s, e] : all_schedules(path, m, dt, steps, B, gains))
    best = std::max(best, s);
  return best;
}

/// Σ G_E of the path's own headings (interpolated between its vertices) at the stage times.
double reference_exploration(const std::vector<State4>& path, const MotionLimits& m, double dt,
                             const GainSource& gains) {
  const double T = path_time(path, m);
  const int K = static_cast<int>(std::ceil(T / dt - 1e-9));
  double sum = 0.0;
  for (int k = 1; k < K; ++k) {
    double s = k * dt;
    for (std::size_t i = 1; i < path.size(); ++i) {
      const double Ti = travel_time_s(path[i - 1], path[i], m);
      if (s <= Ti) {
        const State4 v = state_at(path[i - 1], path[i], m, s);
        double e = 0.0;
        gains.exploration_gains(std::span<const State4>(&v, 1), std::span<double>(&e, 1));
        sum += e;
        break;
      }
      s -= Ti;
    }
  }
  return sum;
}

TEST(Gaze, TheScheduleIsTheBestOneOverItsBins) {
  MotionLimits m;
  m.yaw_rate_max_rad_s = kPi / 4.0;  // 45°/s: 16 bins of 22.5° at 2 steps per second
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int scheduled = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const Vec3d target(u(rng) * 3, u(rng) * 3, 1.0);
    const std::vector<State4> path = {{Vec3d(0, 0, 1), u(rng) * kPi},
                                      {Vec3d(0.4 + 0.2 * u(rng), 0.3 * u(rng), 1), u(rng) * kPi},
                                      {Vec3d(0.8, 0.2 * u(rng), 1), u(rng) * kPi}};
    const FunctionGains gains([&](const State4& v) { return look_at(v, target); });
    const GazeResult r = plan_gaze(path, m, on(), gains);
    const double best = exhaustive_best(path, m, 1.0, 2, 16, gains);
    if (best > 0.0) {
      ASSERT_TRUE(r.changed) << trial;
      EXPECT_NEAR(r.gain, best, 1e-12) << trial;
      ++scheduled;
    } else {
      EXPECT_FALSE(r.changed) << trial;
    }
  }
  EXPECT_GE(scheduled, 4);  // most targets are in view of some schedule
}

TEST(Gaze, KeepsThePathsExplorationAndIsParetoOptimalOverItsBins) {
  MotionLimits m;
  m.yaw_rate_max_rad_s = kPi / 4.0;  // 16 bins, as above
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int bound = 0;  // trials where the most salient schedule would have cost exploration
  for (int trial = 0; trial < 8; ++trial) {
    const Vec3d salient(u(rng) * 3, u(rng) * 3, 1.0);
    const Vec3d unknown(u(rng) * 3, u(rng) * 3, 1.0);
    const std::vector<State4> path = {{Vec3d(0, 0, 1), u(rng) * kPi},
                                      {Vec3d(0.4 + 0.2 * u(rng), 0.3 * u(rng), 1), u(rng) * kPi},
                                      {Vec3d(0.8, 0.2 * u(rng), 1), u(rng) * kPi}};
    const FunctionGains gains([&](const State4& v) { return look_at(v, salient); },
                              [&](const State4& v) { return 10.0 * look_at(v, unknown); });
    for (const double ratio : {1.0, 0.7}) {
      GazeConfig c = on();
      c.min_exploration_ratio = ratio;
      const GazeResult r = plan_gaze(path, m, c, gains);
      const double reference = reference_exploration(path, m, 1.0, gains);
      if (r.changed) {
        EXPECT_NEAR(r.reference_exploration_gain, reference, 1e-9) << trial;
      }
      const auto all = all_schedules(path, m, 1.0, 2, 16, gains);
      if (!r.changed) {
        // Unchanged only when no weight t selects a schedule that sees a salient voxel and
        // keeps the floor (a schedule inside the hull of the sums is not found: the header).
        for (double t = 0.0; t <= 1.0; t += 1.0 / 64) {
          double top = -1e300;
          for (const auto& [s, e] : all)
            top = std::max(top, (1 - t) * s + t * e);
          for (const auto& [s, e] : all)
            if ((1 - t) * s + t * e >= top - 1e-12) {
              EXPECT_FALSE(s > 1e-9 && e >= ratio * reference - 1e-9) << trial << " " << t;
            }
        }
        continue;
      }
      EXPECT_GT(r.gain, 0.0);
      EXPECT_GE(r.exploration_gain, ratio * reference - 1e-9) << trial << " " << ratio;
      // No schedule is better in one sum and no worse in the other (when the most salient
      // schedule keeps the floor, it is taken as it is: none has more Σ G_S).
      double best_s = 0.0;
      for (const auto& [s, e] : all)
        best_s = std::max(best_s, s);
      const bool floor_bound = r.gain < best_s - 1e-9;
      bool found = false;
      for (const auto& [s, e] : all) {
        EXPECT_FALSE((s > r.gain + 1e-9 && e >= r.exploration_gain - 1e-9) ||
                     (floor_bound && s >= r.gain - 1e-9 && e > r.exploration_gain + 1e-9))
            << trial << " " << ratio;
        found = found || (std::abs(s - r.gain) < 1e-9 && std::abs(e - r.exploration_gain) < 1e-9);
      }
      EXPECT_TRUE(found) << trial;  // it is one of the schedules
      if (floor_bound) ++bound;
    }
  }
  EXPECT_GE(bound, 3);  // the floor was exercised, not only met by the most salient schedule
}

TEST(Gaze, ARatioOfZeroIsTheMostSalientSchedule) {
  MotionLimits m;
  m.yaw_rate_max_rad_s = kPi / 4.0;
  const std::vector<State4> path = {
      {Vec3d(0, 0, 1), 0.2}, {Vec3d(0.5, 0.1, 1), -0.3}, {Vec3d(0.8, 0.0, 1), 1.1}};
  const FunctionGains gains([](const State4& v) { return look_at(v, Vec3d(0.0, 2.0, 1)); },
                            [](const State4& v) { return 10.0 * look_at(v, Vec3d(0.0, -2.0, 1)); });
  GazeConfig c = on();
  c.min_exploration_ratio = 0.0;
  const GazeResult r = plan_gaze(path, m, c, gains);
  EXPECT_EQ(gains.exploration_calls, 0u);  // no G_E evaluated with the floor off
  ASSERT_TRUE(r.changed);
  EXPECT_NEAR(r.gain, exhaustive_best(path, m, 1.0, 2, 16, gains), 1e-12);
  EXPECT_EQ(r.exploration_gain, 0.0);
  GazeConfig bad = on();
  bad.min_exploration_ratio = 1.5;
  EXPECT_THROW(validate(bad), std::invalid_argument);
}

}  // namespace
}  // namespace vsep
