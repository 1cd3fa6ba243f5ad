# E_L: the simulation study's environment of low density of salient objects (paper §V,
# Fig. 4): a 10 x 8 x 2.5 m room, 3 salient objects. Same room as e_medium and e_high.
# Format: data/scenes/README.md.
vsep_scene: 1
name: e_low
bounds: {min: [0, 0, 0], max: [10, 8, 2.5]}
start: {position: [1.0, 1.0, 1.0], yaw_deg: 45}

textures:
  wall: {pattern: noise, colour: "#d9d5cd", amplitude: 0.05, feature_px: 24, size_px: [128, 128], seed: 51}
  floor: {pattern: noise, colour: "#a8a096", amplitude: 0.07, feature_px: 12, size_px: [128, 128], seed: 52}
  ceiling: {pattern: noise, colour: "#e6e6e4", amplitude: 0.03, feature_px: 32, size_px: [64, 64], seed: 53}
  landscape: {pattern: landscape, size_px: [320, 240], seed: 61}
  portrait_a: {pattern: portrait, size_px: [240, 320], seed: 62}

objects:
  # Room (identical in e_low, e_medium and e_high): shell, two partial walls, a pillar.
  - {name: floor, box: {center: [5.0, 4.0, -0.05], size: [10.2, 8.2, 0.1]}, texture: floor, texture_tile_m: [1.0, 1.0]}
  - {name: ceiling, box: {center: [5.0, 4.0, 2.55], size: [10.2, 8.2, 0.1]}, texture: ceiling, texture_tile_m: [2.0, 2.0]}
  - {name: wall_south, box: {center: [5.0, -0.05, 1.25], size: [10.2, 0.1, 2.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_north, box: {center: [5.0, 8.05, 1.25], size: [10.2, 0.1, 2.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_west, box: {center: [-0.05, 4.0, 1.25], size: [0.1, 8.0, 2.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_east, box: {center: [10.05, 4.0, 1.25], size: [0.1, 8.0, 2.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_inner_west, box: {center: [2.0, 4.0, 1.25], size: [4.0, 0.12, 2.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_inner_north, box: {center: [6.5, 6.0, 1.25], size: [0.12, 4.0, 2.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: pillar, box: {center: [6.0, 2.0, 1.25], size: [0.4, 0.4, 2.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - name: cabinet
    colour: "#8d8a84"
    box: {center: [9.7, 7.0, 0.5], size: [0.5, 1.2, 1.0]}

  # Salient objects of e_low: two paintings and a sofa.
  - name: painting_landscape
    salient: true
    quad: {center: [2.0, 7.99, 1.3], size: [1.2, 0.9], normal: [0, -1, 0]}
    texture: landscape
  - name: portrait_east
    salient: true
    quad: {center: [9.99, 2.5, 1.4], size: [0.6, 0.8], normal: [-1, 0, 0]}
    texture: portrait_a
  - name: sofa_red
    salient: true
    colour: "#c62828"
    parts:
      - box: {center: [4.0, 0.45, 0.22], size: [1.8, 0.8, 0.44]}
      - box: {center: [4.0, 0.12, 0.6], size: [1.8, 0.2, 0.5]}
      - box: {center: [3.0, 0.45, 0.35], size: [0.2, 0.8, 0.7]}
      - box: {center: [5.0, 0.45, 0.35], size: [0.2, 0.8, 0.7]}
