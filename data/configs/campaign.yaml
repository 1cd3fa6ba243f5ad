# The robustness campaign's settings (vsep campaign, README "Reliability"), over sim.yaml:
#   vsep campaign --config data/configs/sim.yaml --config data/configs/campaign.yaml ...
# The simulator renders at a quarter of the 1280 x 720 camera (320 x 180), the library's
# default, pinned here so that a change of the default does not change the campaign. A
# 400 s mission is then about 10 s of wall time. The invariants the campaign checks
# (collisions, ends, exploration, determinism) hold the planner and the map to account, not
# the image quality; at an eighth (160 x 90) the depth images leave holes and VSEP explored
# 92 % of a generated scene that it explores to 99.7 % at a quarter.
camera:
  render_scale: 0.25
