#include "vsep/engine/planner/gaze.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace vsep {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kNone = -std::numeric_limits<double>::infinity();
constexpr int kMaxBins = 360;
constexpr double kMinPeriod_s = 0.05;
constexpr double kMaxPeriod_s = 60.0;
/// Views one schedule may evaluate (K - 1) B at most: a 40 s path at Table I's yaw rate and
/// the defaults is 39 x 48 = 1872. A longer or finer schedule is not made (path unchanged).
constexpr double kMaxViews = 20000.0;

/// Bins from i to j the short way round, signed, in (-B/2, B/2].
int bin_turn(int from, int to, int B) {
  int d = (to - from) % B;
  if (d < 0) d += B;
  return d > B / 2 ? d - B : d;
}

}  // namespace

void validate(const GazeConfig& c) {
  if (!(c.period_s >= kMinPeriod_s && c.period_s <= kMaxPeriod_s))
    throw std::invalid_argument("PlannerConfig: gaze.period_s must lie in [0.05, 60] s");
  if (c.steps_per_period < 1 || c.steps_per_period > 16)
    throw std::invalid_argument("PlannerConfig: gaze.steps_per_period must be in [1, 16]");
}

GazeResult plan_gaze(std::span<const State4> path, const MotionLimits& m, const GazeConfig& c,
                     const GainSource& gains) {
  GazeResult out;
  out.path.assign(path.begin(), path.end());
  if (!c.enabled || path.size() < 2 || !gains.any_salient()) return out;

  // The path as the robot flies it: the time of each vertex.
  std::vector<double> t_vertex(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i)
    t_vertex[i] = t_vertex[i - 1] + travel_time_s(path[i - 1], path[i], m);
  const double T = t_vertex.back();
  const double dt = c.period_s;
  const double stages = std::ceil(T / dt - 1e-9);
  if (!(T > 0.0) || !(stages >= 2.0)) return out;  // no stage to choose a heading at
  auto state_at_time = [&](double t) {
    const auto it = std::upper_bound(t_vertex.begin() + 1, t_vertex.end() - 1, t);
    const std::size_t i = static_cast<std::size_t>(it - t_vertex.begin());  // segment i-1 -> i
    return state_at(path[i - 1], path[i], m, t - t_vertex[i - 1]);
  };

  // Yaw bins: the widest that let `steps_per_period` bins fit the stage's turn.
  const double max_turn = m.yaw_rate_max_rad_s * dt;
  const int B = std::clamp(
      static_cast<int>(std::ceil(kTwoPi * c.steps_per_period / max_turn - 1e-9)), 8, kMaxBins);
  if ((stages - 1.0) * B > kMaxViews) return out;
  const int K = static_cast<int>(stages);
  auto stage_time = [&](int k) { return k == K ? T : k * dt; };
  const double delta = kTwoPi / B;
  const int steps = std::min(static_cast<int>(std::floor(max_turn / delta + 1e-9)), B / 2 - 1);
  if (steps < 1) return out;
  const double psi_0 = path.front().yaw_rad;
  const double psi_goal = path.back().yaw_rad;
  auto yaw_of = [&](int j) { return wrap_angle(psi_0 + j * delta); };
  // Bin j at stage k is feasible when reachable from the start and when the goal's yaw can
  // still be reached from it (one bin of slack at the end, see the header comment).
  auto feasible = [&](int k, int j) {
    const int from_start = std::abs(bin_turn(0, j, B));
    const double to_goal = std::abs(wrap_angle(psi_goal - yaw_of(j)));
    return from_start <= k * steps &&
           to_goal <= m.yaw_rate_max_rad_s * (T - stage_time(k)) + delta + 1e-12;
  };

  // The views of the free stages 1 .. K-1, evaluated in one batch.
  const auto cell = [&](int k, int j) { return static_cast<std::size_t>(k) * B + j; };
  std::vector<int> view_of(static_cast<std::size_t>(K) * B, -1);
  std::vector<State4> views;
  for (int k = 1; k < K; ++k) {
    const Vec3d p = state_at_time(stage_time(k)).position;
    for (int j = 0; j < B; ++j)
      if (feasible(k, j)) {
        view_of[cell(k, j)] = static_cast<int>(views.size());
        views.push_back({p, yaw_of(j)});
      }
  }
  if (views.empty()) return out;
  std::vector<double> gain(views.size(), 0.0);
  gains.saliency_gains(views, gain);
  out.views = static_cast<int>(views.size());

  // value[k][j]: the best Σ G_S of stages 1..k ending in bin j; from[k][j] its predecessor.
  std::vector<double> value(static_cast<std::size_t>(K) * B, kNone);
  std::vector<int> from(static_cast<std::size_t>(K) * B, -1);
  value[cell(0, 0)] = 0.0;
  for (int k = 1; k < K; ++k)
    for (int j = 0; j < B; ++j) {
      const int v = view_of[cell(k, j)];
      if (v < 0) continue;
      double best = kNone;
      int best_from = -1, best_turn = 0;
      for (int d = -steps; d <= steps; ++d) {
        const int i = ((j - d) % B + B) % B;
        const double x = value[cell(k - 1, i)];
        if (x == kNone) continue;
        // Larger value; on a tie the smaller turn, then the smaller bin.
        if (x > best || (x == best && (std::abs(d) < std::abs(best_turn) ||
                                       (std::abs(d) == std::abs(best_turn) && i < best_from)))) {
          best = x;
          best_from = i;
          best_turn = d;
        }
      }
      if (best_from < 0) continue;
      value[cell(k, j)] = best + gain[static_cast<std::size_t>(v)];
      from[cell(k, j)] = best_from;
    }
  // The last stage ends at the goal's yaw.
  const double last_turn = m.yaw_rate_max_rad_s * (T - stage_time(K - 1)) + delta + 1e-12;
  double best = kNone;
  int last = -1;
  double last_gap = 0.0;
  for (int j = 0; j < B; ++j) {
    const double x = value[cell(K - 1, j)];
    const double gap = std::abs(wrap_angle(psi_goal - yaw_of(j)));
    if (x == kNone || gap > last_turn) continue;
    if (x > best || (x == best && gap < last_gap)) {
      best = x;
      last = j;
      last_gap = gap;
    }
  }
  if (last < 0 || !(best > 0.0)) return out;

  // Headings at the stage boundaries, then the waypoints: the vertices and the boundaries.
  std::vector<double> psi(static_cast<std::size_t>(K) + 1);
  psi[static_cast<std::size_t>(K)] = psi_goal;
  for (int k = K - 1, j = last; k >= 0; j = from[cell(k, j)], --k)
    psi[static_cast<std::size_t>(k)] = k == 0 ? psi_0 : yaw_of(j);
  auto heading_at = [&](double t) {
    const int k = std::clamp(static_cast<int>(std::ceil(t / dt - 1e-9)), 1, K);  // stage (k-1, k]
    const double t0 = stage_time(k - 1);
    const double t1 = stage_time(k);
    const double a = psi[static_cast<std::size_t>(k - 1)], b = psi[static_cast<std::size_t>(k)];
    return wrap_angle(a + (t - t0) / (t1 - t0) * wrap_angle(b - a));
  };
  out.path.assign(1, path.front());
  auto add = [&](State4 w) {  // a turn-only stretch gives identical waypoints: one
    const State4& last_w = out.path.back();
    if (!(w.position == last_w.position && w.yaw_rad == last_w.yaw_rad)) out.path.push_back(w);
  };
  std::size_t next_vertex = 1;
  for (int k = 1; k <= K; ++k) {
    const double t_k = stage_time(k);
    for (; next_vertex + 1 < path.size() && t_vertex[next_vertex] < t_k - 1e-9; ++next_vertex)
      add({path[next_vertex].position, heading_at(t_vertex[next_vertex])});
    if (next_vertex + 1 < path.size() && std::abs(t_vertex[next_vertex] - t_k) <= 1e-9)
      ++next_vertex;  // the boundary falls on this vertex: one waypoint, at the vertex
    const Vec3d p =
        k == K ? path.back().position
               : (std::abs(t_vertex[next_vertex - 1] - t_k) <= 1e-9 ? path[next_vertex - 1].position
                                                                    : state_at_time(t_k).position);
    add({p, psi[static_cast<std::size_t>(k)]});
  }
  out.changed = true;
  out.gain = best;
  return out;
}

}  // namespace vsep
