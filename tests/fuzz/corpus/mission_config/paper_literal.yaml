# A delta over table1.yaml or sim.yaml (use: --config data/configs/sim.yaml --config
# data/configs/paper_literal.yaml): the method as the paper writes it, without what vsep adds
# beyond it. The gaze schedule is off (the yaw is interpolated between the path's vertices);
# every kept pixel of the saliency model may label the map (no absolute conspicuity floor, no
# background-spill rule; docs/kernels/saliency_labels.md). Everything else is as the file it
# is applied over. Format: io/include/vsep/io/mission_config.hpp.
saliency:
  min_conspicuity: 0
  spill_radius_px: 0
planner:
  gaze:
    enabled: false
