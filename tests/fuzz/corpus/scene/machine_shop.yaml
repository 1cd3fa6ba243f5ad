# MACHINE SHOP: the paper's second experiment (§VI, Fig. 6 and 7). A 15 x 4 x 1.5 m hall with
# machinery in grey and blue, warning signs (yellow/black, red/white), a hazard stripe and fire
# extinguishers with their signs. Format: data/scenes/README.md.
vsep_scene: 1
name: machine_shop
bounds: {min: [0, 0, 0], max: [15, 4, 1.5]}
start: {position: [1.0, 2.0, 0.75], yaw_deg: 0}

textures:
  wall: {pattern: noise, colour: "#cfcfc8", amplitude: 0.05, feature_px: 24, size_px: [128, 128], seed: 31}
  concrete: {pattern: noise, colour: "#8f8f8b", amplitude: 0.09, feature_px: 8, size_px: [128, 128], seed: 32}
  ceiling: {pattern: noise, colour: "#dcdcda", amplitude: 0.03, feature_px: 32, size_px: [64, 64], seed: 33}
  metal_grey: {pattern: noise, colour: "#80878c", amplitude: 0.04, feature_px: 6, size_px: [64, 64], seed: 34}
  metal_blue: {pattern: noise, colour: "#2f5d8a", amplitude: 0.04, feature_px: 6, size_px: [64, 64], seed: 35}
  warning: {pattern: warning, size_px: [128, 128]}
  prohibition: {pattern: prohibition, size_px: [128, 128]}
  fire: {pattern: fire, size_px: [96, 96]}
  hazard: {pattern: stripes, colours: ["#f7c600", "#111111"], feature_px: 8, angle_deg: 45, size_px: [64, 64]}

objects:
  - {name: floor, box: {center: [7.5, 2.0, -0.05], size: [15.2, 4.2, 0.1]}, texture: concrete, texture_tile_m: [1.0, 1.0]}
  - {name: ceiling, box: {center: [7.5, 2.0, 1.55], size: [15.2, 4.2, 0.1]}, texture: ceiling, texture_tile_m: [2.0, 2.0]}
  - {name: wall_south, box: {center: [7.5, -0.05, 0.75], size: [15.2, 0.1, 1.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_north, box: {center: [7.5, 4.05, 0.75], size: [15.2, 0.1, 1.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_west, box: {center: [-0.05, 2.0, 0.75], size: [0.1, 4.0, 1.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_east, box: {center: [15.05, 2.0, 0.75], size: [0.1, 4.0, 1.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}

  # Machinery (not salient): grey and blue metal.
  - name: lathe
    texture: metal_grey
    texture_tile_m: [0.5, 0.5]
    parts:
      - box: {center: [3.0, 0.45, 0.45], size: [2.2, 0.6, 0.9]}
      - {box: {center: [2.15, 0.45, 1.05], size: [0.5, 0.5, 0.3]}, texture: metal_blue}
      - {box: {center: [3.8, 0.45, 1.0], size: [0.3, 0.35, 0.2]}, texture: metal_blue}
      - {cylinder: {center: [3.0, 0.45, 0.95], radius: 0.06, height: 0.1}}
  - name: milling_machine
    texture: metal_blue
    texture_tile_m: [0.5, 0.5]
    parts:
      - box: {center: [5.6, 3.5, 0.4], size: [0.8, 0.8, 0.8]}
      - box: {center: [5.6, 3.75, 1.05], size: [0.5, 0.4, 0.5]}
      - {box: {center: [5.6, 3.4, 1.15], size: [0.35, 0.3, 0.25]}, texture: metal_grey}
      - {cylinder: {center: [5.6, 3.4, 0.93], radius: 0.04, height: 0.2}, texture: metal_grey}
  - name: workbench
    colour: "#9a6b3f"
    parts:
      - box: {center: [6.8, 0.45, 0.85], size: [1.8, 0.8, 0.05]}
      - box: {center: [5.95, 0.1, 0.41], size: [0.06, 0.06, 0.82]}
      - box: {center: [7.65, 0.1, 0.41], size: [0.06, 0.06, 0.82]}
      - box: {center: [5.95, 0.8, 0.41], size: [0.06, 0.06, 0.82]}
      - box: {center: [7.65, 0.8, 0.41], size: [0.06, 0.06, 0.82]}
      - {box: {center: [7.0, 0.4, 0.95], size: [0.5, 0.3, 0.15]}, texture: metal_grey, texture_tile_m: [0.5, 0.5]}
  - name: cnc_machine
    texture: metal_blue
    texture_tile_m: [0.5, 0.5]
    parts:
      - box: {center: [9.2, 2.0, 0.5], size: [1.2, 0.9, 1.0]}
      - {box: {center: [9.2, 2.0, 1.05], size: [0.8, 0.6, 0.1]}, texture: metal_grey}
  - name: drill_press
    texture: metal_grey
    texture_tile_m: [0.5, 0.5]
    parts:
      - box: {center: [10.8, 3.55, 0.05], size: [0.5, 0.5, 0.1]}
      - cylinder: {center: [10.8, 3.65, 0.65], radius: 0.05, height: 1.1}
      - {box: {center: [10.8, 3.5, 1.1], size: [0.3, 0.5, 0.3]}, texture: metal_blue}
  - name: shelving
    texture: metal_grey
    texture_tile_m: [0.5, 0.5]
    parts:
      - box: {center: [12.6, 3.72, 0.6], size: [1.6, 0.5, 1.2]}
  - name: compressor
    texture: metal_blue
    texture_tile_m: [0.5, 0.5]
    parts:
      - cylinder: {center: [13.9, 0.6, 0.45], radius: 0.3, height: 0.9}
      - {box: {center: [13.9, 0.6, 0.95], size: [0.3, 0.3, 0.1]}, texture: metal_grey}
  - {name: pipe_a, cylinder: {center: [0.12, 0.12, 0.75], radius: 0.05, height: 1.5}, texture: metal_grey, texture_tile_m: [0.5, 0.5]}
  - {name: pipe_b, cylinder: {center: [14.88, 3.88, 0.75], radius: 0.05, height: 1.5}, texture: metal_grey, texture_tile_m: [0.5, 0.5]}

  # Warning signs (salient).
  - {name: sign_warning_north, salient: true, quad: {center: [3.0, 3.99, 0.95], size: [0.4, 0.4], normal: [0, -1, 0]}, texture: warning}
  - {name: sign_prohibition_west, salient: true, quad: {center: [0.01, 1.0, 0.9], size: [0.35, 0.35], normal: [1, 0, 0]}, texture: prohibition}
  - {name: sign_warning_cnc, salient: true, quad: {center: [8.595, 2.0, 0.6], size: [0.3, 0.3], normal: [-1, 0, 0]}, texture: warning}
  - {name: sign_warning_east, salient: true, quad: {center: [14.99, 2.0, 0.9], size: [0.4, 0.4], normal: [-1, 0, 0]}, texture: warning}
  - {name: sign_prohibition_south, salient: true, quad: {center: [11.5, 0.01, 0.9], size: [0.35, 0.35], normal: [0, 1, 0]}, texture: prohibition}
  - {name: hazard_stripe_lathe, salient: true, quad: {center: [3.0, 0.9, 0.003], size: [2.4, 0.1], normal: [0, 0, 1]}, texture: hazard, texture_tile_m: [0.2, 0.1]}

  # Fire extinguishers (salient): red body, black valve, the fire sign above.
  - name: fire_extinguisher_west
    salient: true
    parts:
      - {cylinder: {center: [0.2, 3.3, 0.27], radius: 0.08, height: 0.54}, colour: "#d01010"}
      - {cylinder: {center: [0.2, 3.3, 0.58], radius: 0.025, height: 0.08}, colour: "#151515"}
      - {quad: {center: [0.01, 3.3, 0.95], size: [0.25, 0.25], normal: [1, 0, 0]}, texture: fire}
  - name: fire_extinguisher_south
    salient: true
    parts:
      - {cylinder: {center: [10.3, 0.2, 0.27], radius: 0.08, height: 0.54}, colour: "#d01010"}
      - {cylinder: {center: [10.3, 0.2, 0.58], radius: 0.025, height: 0.08}, colour: "#151515"}
      - {quad: {center: [10.3, 0.01, 0.95], size: [0.25, 0.25], normal: [0, 1, 0]}, texture: fire}
  - name: fire_extinguisher_east
    salient: true
    parts:
      - {cylinder: {center: [14.75, 3.2, 0.27], radius: 0.08, height: 0.54}, colour: "#d01010"}
      - {cylinder: {center: [14.75, 3.2, 0.58], radius: 0.025, height: 0.08}, colour: "#151515"}
      - {quad: {center: [14.99, 3.2, 0.95], size: [0.25, 0.25], normal: [-1, 0, 0]}, texture: fire}
