# The paper's simulation study (§V, Fig. 4), as the released `sim` preset sets it:
# FoV [60, 90] deg, pitch 15 deg, r 0.4 m, sensor range 6 m, extension range 2.5 m,
# saliency-gain range 6 m, tau 5e4, mission 400 s. Everything not listed is Table I
# (table1.yaml). Format: io/include/vsep/io/mission_config.hpp.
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
