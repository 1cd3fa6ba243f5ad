# A delta over sim.yaml (use: --config data/configs/sim.yaml --config data/configs/sim_scene_labels.yaml):
# the saliency image of every frame is the scene's ground truth (255 on the pixels of objects
# marked salient, 0 elsewhere) instead of the bottom-up model's output. An ablation that takes
# the attention model out of the loop, so that the planner's share of the result can be judged
# on its own (README, Results). Format: io/include/vsep/io/mission_config.hpp.
saliency:
  source: scene_labels
