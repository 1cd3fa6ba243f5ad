# An option of sim.yaml: the saliency gain (eq. 11) of a path is evaluated at the states the
# robot passes every 2 s of travel along each edge (planner.saliency.gain_sample_period_s),
# not only at the vertices as in the paper, in the second layer and in the saliency-driven
# phase. Everything else equals sim.yaml (README, Results). Format:
# io/include/vsep/io/mission_config.hpp.
mission:
  endurance_s: 400
camera:
  # A 1280 x 720 pinhole camera with a [60, 90] deg field of view:
  # fx = 640 / tan(45 deg), fy = 360 / tan(30 deg).
  fx: 640.0
  fy: 623.54
  pitch_down_deg: 15
  fov_deg: [60, 90]
  sensor_range_m: 6.0
  planner_range_m: 6.0      # the released preset gives 6 m for the saliency gain only
map:
  resolution_m: 0.4
gains:
  tau: 5.0e+4
planner:
  exploration:
    edge_length_m: 2.5      # NBVP's extension range
  saliency:
    gain_sample_period_s: 2.0
