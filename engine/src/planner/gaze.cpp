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
/// Halvings of the weight interval when the exploration floor binds: 2^-24 of it.
constexpr int kBisections = 24;
/// The weight of the other gain when one gain's sum decides and the other breaks its ties.
constexpr double kTieWeight = 1e-9;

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
  if (!(c.min_exploration_ratio >= 0.0 && c.min_exploration_ratio <= 1.0))
    throw std::invalid_argument("PlannerConfig: gaze.min_exploration_ratio must lie in [0, 1]");
}

GazeResult plan_gaze(std::span<const State4> path, const MotionLimits& m, const GazeConfig& c,
                     const GainSource& gains, std::chrono::steady_clock::time_point deadline) {
  GazeResult out;
  // f(first, count) over [0, n) in chunks, the deadline checked before each; false (and
  // out.deadline_hit) when it passed first.
  // Without a deadline: one batch (the chunks would only cost fork-joins).
  const bool timed = deadline != std::chrono::steady_clock::time_point::max();
  auto in_chunks = [&](std::size_t n, auto&& f) {
    const std::size_t chunk = timed ? kGazeChunk : std::max<std::size_t>(n, 1);
    for (std::size_t i = 0; i < n; i += chunk) {
      if (timed && std::chrono::steady_clock::now() >= deadline) {
        out.deadline_hit = true;
        return false;
      }
      f(i, std::min(chunk, n - i));
    }
    return true;
  };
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

  // The views of the free stages 1 .. K-1 (their gains evaluated together, in chunks when
  // there is a deadline).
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
  // With the exploration floor, the reference: the headings the path flies without a
  // schedule, at the same stage times (views n_free + k - 1).
  const bool keep_exploration = c.min_exploration_ratio > 0.0;
  const std::size_t n_free = views.size();
  if (keep_exploration)
    for (int k = 1; k < K; ++k)
      views.push_back(state_at_time(stage_time(k)));
  std::vector<double> gain_s(n_free, 0.0), gain_e(views.size(), 0.0);
  const GazeResult unchanged = out;  // what a deadline leaves: the path's own headings
  auto late = [&] {
    GazeResult r = unchanged;
    r.deadline_hit = true;
    return r;
  };
  if (!in_chunks(n_free, [&](std::size_t i, std::size_t n) {
        gains.saliency_gains(std::span<const State4>(views.data() + i, n),
                             std::span<double>(gain_s.data() + i, n));
      }))
    return late();
  out.views = static_cast<int>(n_free);
  // G_E is evaluated lazily: the reference now, the most salient schedule's views next, and
  // every view only when that schedule does not keep the floor.
  auto evaluate_e = [&](std::span<const std::size_t> which) {
    std::vector<State4> v;
    v.reserve(which.size());
    for (const std::size_t i : which)
      v.push_back(views[i]);
    std::vector<double> e(v.size(), 0.0);
    const bool in_time = in_chunks(v.size(), [&](std::size_t i, std::size_t n) {
      gains.exploration_gains(std::span<const State4>(v.data() + i, n),
                              std::span<double>(e.data() + i, n));
    });
    for (std::size_t i = 0; i < which.size(); ++i)
      gain_e[which[i]] = e[i];
    out.views += static_cast<int>(which.size());
    return in_time;
  };
  // One dynamic programme: the schedule of the largest Σ (w_s G_S + w_e G_E) over stages
  // 1..K-1 that ends within the last stage's turn of the goal's yaw.
  const double last_turn = m.yaw_rate_max_rad_s * (T - stage_time(K - 1)) + delta + 1e-12;
  std::vector<double> value(static_cast<std::size_t>(K) * B);
  std::vector<int> from(static_cast<std::size_t>(K) * B);
  struct Schedule {
    std::vector<int> bins;  // bins[k] at stage k = 1..K-1 (bins[0] unused); empty: none
    double s = 0.0, e = 0.0;
  };
  auto solve = [&](double w_s, double w_e) {
    std::fill(value.begin(), value.end(), kNone);
    std::fill(from.begin(), from.end(), -1);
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
        const auto u = static_cast<std::size_t>(v);
        value[cell(k, j)] = best + w_s * gain_s[u] + w_e * gain_e[u];
        from[cell(k, j)] = best_from;
      }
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
    Schedule r;
    if (last < 0) return r;
    r.bins.assign(static_cast<std::size_t>(K), 0);
    for (int k = K - 1, j = last; k >= 1; j = from[cell(k, j)], --k) {
      r.bins[static_cast<std::size_t>(k)] = j;
      const auto u = static_cast<std::size_t>(view_of[cell(k, j)]);
      r.s += gain_s[u];
      r.e += gain_e[u];
    }
    return r;
  };
  // The most salient schedule; none sees a salient voxel: the path is unchanged (no G_E is
  // evaluated). With the floor, Σ G_E of its own views decides whether it keeps the floor.
  Schedule chosen = solve(1.0, 0.0);
  if (chosen.bins.empty() || !(chosen.s > 0.0)) return out;
  if (keep_exploration) {
    std::vector<std::size_t> reference(views.size() - n_free);
    for (std::size_t i = 0; i < reference.size(); ++i)
      reference[i] = n_free + i;
    if (!evaluate_e(reference)) return late();
  }
  double reference_e = 0.0;
  for (std::size_t v = n_free; v < views.size(); ++v)
    reference_e += gain_e[v];
  out.reference_exploration_gain = reference_e;
  const double required_e = c.min_exploration_ratio * reference_e;
  // Σ G_E may not fall below min_exploration_ratio × the reference: the smallest weight λ on
  // G_E (w_s = 1 - t, w_e = t, by bisection on t) whose schedule keeps it.
  auto keeps = [&](const Schedule& x) {
    return !x.bins.empty() && (!keep_exploration || x.e >= required_e - 1e-12 * reference_e);
  };
  if (keep_exploration) {
    std::vector<std::size_t> own;
    for (int k = 1; k < K; ++k)
      own.push_back(
          static_cast<std::size_t>(view_of[cell(k, chosen.bins[static_cast<std::size_t>(k)])]));
    if (!evaluate_e(own)) return late();
    chosen.e = 0.0;
    for (const std::size_t u : own)
      chosen.e += gain_e[u];
  }
  if (!keeps(chosen)) {
    std::vector<std::size_t> all(n_free);
    for (std::size_t i = 0; i < n_free; ++i)
      all[i] = i;
    if (!evaluate_e(all)) return late();   // (the schedule's own views again: 1/B of the work)
    Schedule hi = solve(kTieWeight, 1.0);  // the most exploring one, saliency breaking ties
    if (!keeps(hi)) return out;            // none keeps it on these bins: the path's own headings
    double t_lo = 0.0, t_hi = 1.0;
    for (int i = 0; i < kBisections; ++i) {
      const double t = 0.5 * (t_lo + t_hi);
      Schedule mid = solve(1.0 - t, t);
      if (keeps(mid)) {
        t_hi = t;
        hi = std::move(mid);
      } else {
        t_lo = t;
      }
    }
    chosen = std::move(hi);
  }
  if (!(chosen.s > 0.0)) return out;
  out.exploration_gain = chosen.e;

  // Headings at the stage boundaries, then the waypoints: the vertices and the boundaries.
  std::vector<double> psi(static_cast<std::size_t>(K) + 1);
  psi[0] = psi_0;
  psi[static_cast<std::size_t>(K)] = psi_goal;
  for (int k = 1; k < K; ++k)
    psi[static_cast<std::size_t>(k)] = yaw_of(chosen.bins[static_cast<std::size_t>(k)]);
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
  out.gain = chosen.s;
  return out;
}

}  // namespace vsep
