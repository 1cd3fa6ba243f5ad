# A delta over sim.yaml: sim_scene_labels.yaml and sim_best_yaw.yaml together (the scene's
# ground-truth saliency; each vertex of T^S and T^SD takes the best of 8 stratified yaws by
# eq. (11)). Use: --config data/configs/sim.yaml --config data/configs/sim_scene_labels_best_yaw.yaml
# (README, Results). Format: io/include/vsep/io/mission_config.hpp.
saliency:
  source: scene_labels
planner:
  saliency:
    yaw_candidates: 8
  saliency_driven:
    yaw_candidates: 8
