# An ablation of sim.yaml: the same simulation study, but the saliency image of every frame
# is the scene's ground truth (255 on the pixels of objects marked salient, 0 elsewhere)
# instead of the bottom-up model's output. It takes the attention model out of the loop, so
# that the planner's share of the result can be judged on its own (README, Results).
# This one also evaluates the saliency gain along the path as sim_path_gain.yaml does.
# Everything else equals sim.yaml. Format: io/include/vsep/io/mission_config.hpp.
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
    gain_sample_period_s: 2.0
