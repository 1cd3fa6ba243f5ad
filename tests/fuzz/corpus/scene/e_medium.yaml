# E_M: the simulation study's environment of medium density of salient objects (paper §V,
# Fig. 4): the room of e_low with 6 salient objects (paintings, furniture, a person).
# Format: data/scenes/README.md.
vsep_scene: 1
name: e_medium
bounds: {min: [0, 0, 0], max: [10, 8, 2.5]}
start: {position: [1.0, 1.0, 1.0], yaw_deg: 45}

textures:
  wall: {pattern: noise, colour: "#d9d5cd", amplitude: 0.05, feature_px: 24, size_px: [128, 128], seed: 51}
  floor: {pattern: noise, colour: "#a8a096", amplitude: 0.07, feature_px: 12, size_px: [128, 128], seed: 52}
  ceiling: {pattern: noise, colour: "#e6e6e4", amplitude: 0.03, feature_px: 32, size_px: [64, 64], seed: 53}
  landscape: {pattern: landscape, size_px: [320, 240], seed: 61}
  portrait_a: {pattern: portrait, size_px: [240, 320], seed: 62}
  abstract_a: {pattern: painting, size_px: [320, 240], seed: 63}
  books: {pattern: stripes, colours: ["#c0392b", "#2471a3", "#f1c40f", "#27ae60", "#8e44ad", "#e67e22"], feature_px: 10, size_px: [120, 60]}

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

  # Added in e_medium: a painting, a bookshelf and a person.
  - name: painting_abstract
    salient: true
    quad: {center: [2.0, 3.93, 1.3], size: [1.2, 0.9], normal: [0, -1, 0]}
    texture: abstract_a
  - name: bookshelf
    salient: true
    parts:
      - {box: {center: [0.2, 2.2, 0.9], size: [0.4, 1.2, 1.8]}, colour: "#6d4c2f"}
      - {quad: {center: [0.405, 2.2, 0.9], size: [1.1, 1.6], normal: [1, 0, 0]}, texture: books, texture_tile_m: [0.6, 0.3]}
  - name: person
    salient: true
    position: [8.3, 5.8, 0.0]
    yaw_deg: 200
    parts: &mannequin
      - {cylinder: {center: [0, 0.1, 0.43], radius: 0.07, height: 0.86}, colour: "#2c3e50"}
      - {cylinder: {center: [0, -0.1, 0.43], radius: 0.07, height: 0.86}, colour: "#2c3e50"}
      - {box: {center: [0.04, 0.1, 0.04], size: [0.26, 0.1, 0.08]}, colour: "#151515"}
      - {box: {center: [0.04, -0.1, 0.04], size: [0.26, 0.1, 0.08]}, colour: "#151515"}
      - {box: {center: [0, 0, 1.15], size: [0.24, 0.44, 0.58]}, colour: "#16a085"}
      - {cylinder: {center: [0, 0.28, 1.12], radius: 0.055, height: 0.6}, colour: "#16a085"}
      - {cylinder: {center: [0, -0.28, 1.12], radius: 0.055, height: 0.6}, colour: "#16a085"}
      - {sphere: {center: [0, 0.28, 0.78], radius: 0.05}, colour: "#c69c6d"}
      - {sphere: {center: [0, -0.28, 0.78], radius: 0.05}, colour: "#c69c6d"}
      - {cylinder: {center: [0, 0, 1.49], radius: 0.05, height: 0.1}, colour: "#c69c6d"}
      - {sphere: {center: [0, 0, 1.63], radius: 0.11}, colour: "#c69c6d"}
      - {sphere: {center: [-0.025, 0, 1.67], radius: 0.105}, colour: "#1b1b1b"}
