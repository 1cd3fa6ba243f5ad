#pragma once
// The robot motion model shared by the simulated robot and the planner (paper §IV: straight
// paths at constant velocity v_t; yaw rate at most ψ̇_max).
//
// A segment a → b takes travel_time_s(a, b) = max(|Δp| / v_t, |wrap(Δψ)| / ψ̇_max); position
// and yaw are interpolated linearly over that time, so neither limit is exceeded.

#include "vsep/kernels/geometry.hpp"

namespace vsep {

struct MotionLimits {
  double speed_m_s = 0.125;                        // v_t
  double yaw_rate_max_rad_s = 0.2617993877991494;  // ψ̇_max = π/12
};

void validate(const MotionLimits& m);

[[nodiscard]] double travel_time_s(const State4& a, const State4& b, const MotionLimits& m);

/// The state at fraction s in [0, 1] of the segment a → b (yaw along the shorter arc).
[[nodiscard]] State4 interpolate(const State4& a, const State4& b, double s);

}  // namespace vsep
