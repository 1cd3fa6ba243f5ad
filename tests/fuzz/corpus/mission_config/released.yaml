# A delta over sim.yaml (use: --config data/configs/sim.yaml --config
# data/configs/released.yaml): what vsep can express of the authors' released implementation
# (GitHub ntnu-arl/vseplanner and its visual_saliency submodules) where it differs from the
# paper. Read from its source and launch files, not measured against it.
#  - Mapping: only pixels >= S^thres are projected, and a voxel that is salient is not updated
#    again until inhibition retires it; the saliency node keeps the top 2.5 % of each frame
#    (1.25 % in its arena launch file).
#  - The saliency-driven phase starts at an explored fraction of 0.87, with trees of 250 nodes.
#  - Headings: the released planner picks each vertex's yaw among sampled candidates after the
#    tree is built (5 per vertex, traced back from the exploration viewpoint); vsep's nearest
#    expression is the best of 5 yaws per new vertex by eq. (11).
#  - The exploration viewpoint ξ_RH is re-oriented to the best of 8 yaws by exploration gain,
#    in both planners (planner.exploration.goal_yaw_candidates).
#  - Not expressible here: the top 25 image rows cut in simulation, the backward heading
#    assignment with cloned vertices, and the e^(-0.1 d) discount of the saliency-driven
#    branch gain.
# Beyond-the-paper rules of vsep are off, as in paper_literal.yaml.
# Format: io/include/vsep/io/mission_config.hpp.
saliency:
  min_pixel_value: 125
  sticky_labels: true
  keep_top_fraction: 0.025
  min_conspicuity: 0
  spill_radius_px: 0
planner:
  exploration:
    goal_yaw_candidates: 8
  saliency:
    yaw_candidates: 5
  saliency_driven:
    start_explored_fraction: 0.87
    n_max: 250
    yaw_candidates: 5
  gaze:
    enabled: false
