#include "vsep/engine/motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsep {

void validate(const MotionLimits& m) {
  if (!std::isfinite(m.speed_m_s) || m.speed_m_s <= 0.0)
    throw std::invalid_argument("MotionLimits: speed_m_s must be > 0");
  if (!std::isfinite(m.yaw_rate_max_rad_s) || m.yaw_rate_max_rad_s <= 0.0)
    throw std::invalid_argument("MotionLimits: yaw_rate_max_rad_s must be > 0");
}

double travel_time_s(const State4& a, const State4& b, const MotionLimits& m) {
  const double translate = (b.position - a.position).norm() / m.speed_m_s;
  const double turn = std::abs(wrap_angle(b.yaw_rad - a.yaw_rad)) / m.yaw_rate_max_rad_s;
  return std::max(translate, turn);
}

State4 interpolate(const State4& a, const State4& b, double s) {
  s = std::clamp(s, 0.0, 1.0);
  return {a.position + s * (b.position - a.position),
          wrap_angle(a.yaw_rad + s * wrap_angle(b.yaw_rad - a.yaw_rad))};
}

}  // namespace vsep
