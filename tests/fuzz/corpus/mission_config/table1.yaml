# The paper's experiment parameters (Dang, Papachristos, Alexis, ICRA 2018, Table I).
# These equal the library's defaults; this file spells them out. A variant lists only what it
# changes and follows this file: --config table1.yaml --config mine.yaml (later files override
# earlier ones). Format: io/include/vsep/io/mission_config.hpp.
mission:
  endurance_s: 300          # mission time
  frame_rate_hz: 4          # camera / saliency rate of the released system
camera:
  width: 1280               # f_x, f_y = 704.58, 705.71 for a 1280 x 720 image
  height: 720
  fx: 704.58
  fy: 705.71
  cx: 639.5
  cy: 359.5
  render_scale: 0.25        # the simulator renders at a quarter of the full size
  pitch_down_deg: 17.5      # eta^m
  fov_deg: [55, 85]         # [a_v, a_h]
  sensor_range_m: 5.0       # d_max^sensor
  planner_range_m: 4.5      # d_max^planner
map:
  resolution_m: 0.2         # r
saliency:
  gamma: 0.7
  threshold: 125            # S^thres
  ior_threshold: 125        # S^IOR
  beta: 0.0008              # per saliency frame (DESIGN.md)
  ior_clock: saliency_frames  # the unit of beta: saliency_frames (released code) or seconds (eq. 8)
gains:
  tau: 1.0e+5
planner:
  velocity_m_s: 0.125       # v_t
  yaw_rate_deg_s: 15        # psi_dot_max = pi/12 rad/s
  collision_box_m: [0.85, 0.85, 0.25]
  exploration:
    n_max: 150              # N^E_max
    edge_length_m: 2.0      # l_E
    lambda: 0.5
  saliency:
    n_max: 500              # N^S_max
