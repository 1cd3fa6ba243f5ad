#include "vsep/engine/motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vsep {

void MotionLimits::validate() const {
  if (!std::isfinite(v_t_m_s) || v_t_m_s <= 0.0)
    throw std::invalid_argument("MotionLimits.v_t_m_s must be finite and > 0, got " +
                                std::to_string(v_t_m_s));
  if (!std::isfinite(yaw_rate_max_rad_s) || yaw_rate_max_rad_s <= 0.0)
    throw std::invalid_argument("MotionLimits.yaw_rate_max_rad_s must be finite and > 0, got " +
                                std::to_string(yaw_rate_max_rad_s));
}

double travel_time_s(const State4& a, const State4& b, const MotionLimits& limits) {
  const double t_translate = (b.position - a.position).norm() / limits.v_t_m_s;
  const double t_turn = std::abs(wrap_angle(b.yaw_rad - a.yaw_rad)) / limits.yaw_rate_max_rad_s;
  return std::max(t_translate, t_turn);
}

State4 interpolate(const State4& a, const State4& b, double s) {
  s = std::clamp(s, 0.0, 1.0);
  State4 out;
  if (s == 1.0) {  // exactly b, not a + (b - a) rounded
    out.position = b.position;
    out.yaw_rad = wrap_angle(b.yaw_rad);
    return out;
  }
  out.position = a.position + s * (b.position - a.position);
  out.yaw_rad = wrap_angle(a.yaw_rad + s * wrap_angle(b.yaw_rad - a.yaw_rad));
  return out;
}

State4 state_at(const State4& a, const State4& b, const MotionLimits& limits, double t_s) {
  const double T = travel_time_s(a, b, limits);
  if (T <= 0.0 || t_s >= T) return interpolate(a, b, 1.0);
  return interpolate(a, b, t_s / T);
}

}  // namespace vsep
