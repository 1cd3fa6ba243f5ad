#include "vsep/engine/planner/time_budget.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsep {

void validate(const TimeBudgetConfig& c) {
  if (c.nu < 1) throw std::invalid_argument("TimeBudgetConfig: nu must be >= 1");
  if (!std::isfinite(c.zeta_max) || c.zeta_max < 0.0)
    throw std::invalid_argument("TimeBudgetConfig: zeta_max must be finite and >= 0");
  if (!std::isfinite(c.fixed_ratio) || c.fixed_ratio < 1.0)
    throw std::invalid_argument("TimeBudgetConfig: fixed_ratio must be finite and >= 1");
}

double budget_zeta(double eps, double e_rate, double t_r, double zeta_max) {
  if (e_rate <= 0.0 || !std::isfinite(e_rate)) return 0.0;  // stalled: no time to spare
  const double t_req = std::max(0.0, 1.0 - eps) / e_rate;   // eq. (10)
  if (t_req <= 0.0) return zeta_max;
  return std::clamp((t_r - t_req) / t_req, 0.0, zeta_max);
}

TimeBudget::TimeBudget(const TimeBudgetConfig& config) : config_(config) {
  validate(config_);
}

void TimeBudget::record(double t, double eps) {
  samples_.push_back({t, eps});
  while (samples_.size() > static_cast<std::size_t>(config_.nu) + 1)
    samples_.pop_front();
}

double TimeBudget::exploration_rate() const {
  if (samples_.size() < 2) return -1.0;
  const Sample& a = samples_.front();
  const Sample& b = samples_.back();
  const double dt = b.t - a.t;
  if (dt <= 0.0) return -1.0;
  return (b.eps - a.eps) / dt;
}

double TimeBudget::zeta(double t_r, double eps) const {
  if (samples_.size() < 2) return config_.zeta_max;
  const double rate = exploration_rate();
  return budget_zeta(eps, rate < 0.0 ? 0.0 : rate, t_r, config_.zeta_max);
}

double TimeBudget::max_time_s(double t_E, double t_r, double eps) const {
  if (config_.mode == TimeBudgetConfig::Mode::kFixedRatio) return config_.fixed_ratio * t_E;
  return (1.0 + zeta(t_r, eps)) * t_E;  // eq. (10)
}

}  // namespace vsep
