# A delta over sim.yaml: sim_scene_labels.yaml and sim_path_gain.yaml together (the scene's
# ground-truth saliency; the saliency gain evaluated along the path every 2 s of travel).
# Use: --config data/configs/sim.yaml --config data/configs/sim_scene_labels_path_gain.yaml
# (README, Results). Format: io/include/vsep/io/mission_config.hpp.
saliency:
  source: scene_labels
planner:
  saliency:
    gain_sample_period_s: 2.0
