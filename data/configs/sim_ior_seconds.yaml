# An option of sim.yaml: the inhibition-of-return decay runs on seconds of simulated time,
# as the paper's eq. 8 writes it (S e^(-beta dT), dT from timestamps), instead of on saliency
# frames as the released implementation counts it (DESIGN.md, Inhibition of return). With
# beta 0.0008 and 4 saliency frames per second, a voxel of value 255 stays salient for about
# 890 s instead of about 220 s. Everything else equals sim.yaml (README, Results). Format:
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
  ior_clock: seconds
