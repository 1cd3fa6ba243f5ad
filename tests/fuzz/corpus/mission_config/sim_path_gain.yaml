# A delta over sim.yaml (use: --config data/configs/sim.yaml --config data/configs/sim_path_gain.yaml):
# the saliency gain (eq. 11) of a path is evaluated at the states the robot passes every 2 s
# of travel along each edge (planner.saliency.gain_sample_period_s), not only at the vertices
# as in the paper, in the second layer and in the saliency-driven phase (README, Results).
# Format: io/include/vsep/io/mission_config.hpp.
planner:
  saliency:
    gain_sample_period_s: 2.0
