# A delta over sim.yaml (use: --config data/configs/sim.yaml --config data/configs/sim_ior_seconds.yaml):
# the inhibition-of-return decay runs on seconds of simulated time, as the paper's eq. 8
# writes it (S e^(-beta dT), dT from timestamps), instead of on saliency frames as the
# released implementation counts it (DESIGN.md, Inhibition of return). With beta 0.0008 and 4
# saliency frames per second, a voxel of value 255 stays salient for about 890 s instead of
# about 220 s (README, Results). Format: io/include/vsep/io/mission_config.hpp.
saliency:
  ior_clock: seconds
