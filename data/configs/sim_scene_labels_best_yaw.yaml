# sim_scene_labels.yaml (the scene's ground-truth saliency instead of the model's) with the
# yaw choice of sim_best_yaw.yaml: each vertex of T^S and T^SD takes the best of 8 stratified
# yaws by eq. (11). Everything else equals sim_scene_labels.yaml (README, Results). Format:
# io/include/vsep/io/mission_config.hpp.
mission:
  endurance_s: 400
camera:
  fx: 640.0
  fy: 623.54
  pitch_down_deg: 15
  fov_deg: [60, 90]
  sensor_range_m: 6.0
  planner_range_m: 6.0
map:
  resolution_m: 0.4
saliency:
  source: scene_labels
gains:
  tau: 5.0e+4
planner:
  exploration:
    edge_length_m: 2.5
  saliency:
    yaw_candidates: 8
  saliency_driven:
    yaw_candidates: 8
