#pragma once
// The robot's motion model, shared by the simulator (which flies it) and the planner (which
// costs paths with it).
//
// The robot state is xi = [x, y, z, psi] (paper §IV). Between two states it flies a straight
// segment at constant speed v_t while turning at most psi_dot_max: the segment takes
//   t = max(|p_b - p_a| / v_t, |wrap(psi_b - psi_a)| / psi_dot_max)
// and position and yaw are interpolated linearly over that time (yaw along the shorter way
// round), so neither the speed nor the yaw rate is ever exceeded.

#include <numbers>

#include "vsep/kernels/geometry.hpp"

namespace vsep {

struct MotionLimits {
  double v_t_m_s = 0.125;                               // v_t, Table I
  double yaw_rate_max_rad_s = std::numbers::pi / 12.0;  // psi_dot_max, Table I

  /// Throws std::invalid_argument naming the field unless both limits are finite and > 0.
  void validate() const;
};

/// Time to fly from a to b under the limits (see above); 0 for identical states.
[[nodiscard]] double travel_time_s(const State4& a, const State4& b, const MotionLimits& limits);

/// The state a fraction s in [0, 1] of the way along the segment a -> b: position linear,
/// yaw linear in wrap(psi_b - psi_a) and wrapped to (-pi, pi]. s is clamped to [0, 1].
[[nodiscard]] State4 interpolate(const State4& a, const State4& b, double s);

/// The state t seconds after leaving a on the segment a -> b (b once t >= travel time).
[[nodiscard]] State4 state_at(const State4& a, const State4& b, const MotionLimits& limits,
                              double t_s);

}  // namespace vsep
