# A delta over sim.yaml (use: --config data/configs/sim.yaml --config data/configs/sim_best_yaw.yaml):
# the yaw of every vertex of the saliency-aware tree T^S and of the saliency-driven tree T^SD
# is the best, by eq. (11) of its edge, of 8 yaws stratified over the turn the yaw rate allows
# (T^S) or over the circle (T^SD), instead of one uniform sample. The paper only bounds the yaw
# change by the yaw rate; the released code optimises the headings of each branch by sampling
# sets of them (README, Results). Format: io/include/vsep/io/mission_config.hpp.
planner:
  saliency:
    yaw_candidates: 8
  saliency_driven:
    yaw_candidates: 8
