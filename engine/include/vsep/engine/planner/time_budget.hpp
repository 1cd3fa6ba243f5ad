#pragma once
// The time budget of the saliency-aware second layer, eq. (10):
//
//   t_S^max = (1 + ζ) t_E,   ζ = clamp((t_r − t_req) / t_req, 0, ζ_max),
//   t_req = (1 − ε) / e_rate
//
// e_rate is the exploration rate (explored fraction per second of mission time) over the
// last ν planning iterations, ε the explored fraction now, t_r the remaining endurance and
// t_E the travel time of the straight edge ξ_0 → ξ_RH.
//
// Edge cases (decisions): with fewer than two samples of ε there is no rate yet and ζ = ζ_max
// (the mission has just begun and has its whole endurance); e_rate <= 0 (exploration
// stalled) gives t_req = ∞ and ζ = 0; ε = 1 gives t_req = 0 and ζ = ζ_max; t_r < t_req
// gives ζ = 0. The fixed-ratio mode (the released configurations used a factor of 2)
// returns t_S^max = ratio · t_E.
//
// Units: seconds of mission time, ε in [0, 1]. Threading: TimeBudget is not synchronised
// (owned by one Planner); budget_zeta() is pure.

#include <deque>

namespace vsep {

struct TimeBudgetConfig {
  enum class Mode { kAdaptive, kFixedRatio };
  Mode mode = Mode::kAdaptive;
  int nu = 3;             // ν: iterations the exploration rate is estimated over
  double zeta_max = 1.0;  // ζ_max
  double fixed_ratio = 2.0;
};

void validate(const TimeBudgetConfig& c);

/// ζ of eq. (10) from its inputs (pure; see the header comment for the edge cases).
[[nodiscard]] double budget_zeta(double explored_fraction, double exploration_rate_per_s,
                                 double remaining_s, double zeta_max);

/// Keeps the (time, ε) samples of the last ν + 1 iterations and computes t_S^max.
class TimeBudget {
 public:
  explicit TimeBudget(const TimeBudgetConfig& config);

  /// Records ε at mission time t (call once per planning iteration, t non-decreasing).
  void record(double mission_time_s, double explored_fraction);
  /// e_rate over the window, or a negative value when there are fewer than two samples.
  [[nodiscard]] double exploration_rate() const;
  /// t_S^max for a straight edge of travel time t_E, with remaining endurance t_r.
  [[nodiscard]] double max_time_s(double t_E, double remaining_s, double explored_fraction) const;
  [[nodiscard]] double zeta(double remaining_s, double explored_fraction) const;

  void reset() { samples_.clear(); }

 private:
  struct Sample {
    double t, eps;
  };
  TimeBudgetConfig config_;
  std::deque<Sample> samples_;
};

}  // namespace vsep
