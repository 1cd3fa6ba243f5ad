# E_X: the simulation study's smaller environment with a single salient object (paper §V,
# Fig. 4, lower plot): a 6 x 5 x 2.5 m room with a plain cabinet and one painting.
# Format: data/scenes/README.md.
vsep_scene: 1
name: e_x
bounds: {min: [0, 0, 0], max: [6, 5, 2.5]}
start: {position: [1.0, 1.0, 1.0], yaw_deg: 30}

textures:
  wall: {pattern: noise, colour: "#d9d5cd", amplitude: 0.05, feature_px: 24, size_px: [128, 128], seed: 71}
  floor: {pattern: noise, colour: "#a8a096", amplitude: 0.07, feature_px: 12, size_px: [128, 128], seed: 72}
  ceiling: {pattern: noise, colour: "#e6e6e4", amplitude: 0.03, feature_px: 32, size_px: [64, 64], seed: 73}
  painting: {pattern: painting, size_px: [320, 240], seed: 74}

objects:
  - {name: floor, box: {center: [3.0, 2.5, -0.05], size: [6.2, 5.2, 0.1]}, texture: floor, texture_tile_m: [1.0, 1.0]}
  - {name: ceiling, box: {center: [3.0, 2.5, 2.55], size: [6.2, 5.2, 0.1]}, texture: ceiling, texture_tile_m: [2.0, 2.0]}
  - {name: wall_south, box: {center: [3.0, -0.05, 1.25], size: [6.2, 0.1, 2.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_north, box: {center: [3.0, 5.05, 1.25], size: [6.2, 0.1, 2.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_west, box: {center: [-0.05, 2.5, 1.25], size: [0.1, 5.0, 2.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_east, box: {center: [6.05, 2.5, 1.25], size: [0.1, 5.0, 2.5]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: cabinet, box: {center: [3.0, 4.7, 0.5], size: [1.2, 0.6, 1.0]}, colour: "#8d8a84"}

  - name: painting
    salient: true
    quad: {center: [5.99, 3.6, 1.3], size: [1.2, 0.9], normal: [-1, 0, 0]}
    texture: painting
