# An option of sim.yaml: the yaw of every vertex of the saliency-aware tree T^S and of the
# saliency-driven tree T^SD is the best, by eq. (11) of its edge, of 8 yaws stratified over
# the turn the yaw rate allows (T^S) or over the circle (T^SD), instead of one uniform sample.
# The paper only bounds the yaw change by the yaw rate; the released code optimises the
# headings of each branch by sampling sets of them. Everything else equals sim.yaml (README,
# Results). Format: io/include/vsep/io/mission_config.hpp.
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
    yaw_candidates: 8
  saliency_driven:
    yaw_candidates: 8
