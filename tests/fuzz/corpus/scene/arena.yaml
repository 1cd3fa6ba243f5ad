# ARENA: the paper's first experiment (§VI, Fig. 5 and 7). An 11 x 6 x 2 m room with a
# vertical and a T-shaped wall, 5 posters of paintings (2 portraits), 3 colourful boxes and a
# dressed mannequin standing in front of a painting. Format: data/scenes/README.md.
vsep_scene: 1
name: arena
bounds: {min: [0, 0, 0], max: [11, 6, 2]}
start: {position: [1.2, 1.5, 1.0], yaw_deg: 0}

textures:
  wall: {pattern: noise, colour: "#d6d2ca", amplitude: 0.05, feature_px: 24, size_px: [128, 128], seed: 1}
  partition: {pattern: noise, colour: "#c9cdd0", amplitude: 0.05, feature_px: 24, size_px: [128, 128], seed: 2}
  floor: {pattern: noise, colour: "#a39d94", amplitude: 0.07, feature_px: 12, size_px: [128, 128], seed: 3}
  ceiling: {pattern: noise, colour: "#e4e4e2", amplitude: 0.03, feature_px: 32, size_px: [64, 64], seed: 4}
  landscape: {pattern: landscape, size_px: [320, 240], seed: 11}
  portrait_a: {pattern: portrait, size_px: [240, 320], seed: 3}
  portrait_b: {pattern: portrait, size_px: [240, 320], seed: 8}
  abstract_a: {pattern: painting, size_px: [320, 320], seed: 5}
  abstract_b: {pattern: painting, size_px: [360, 240], seed: 21}

objects:
  # Room shell: walls just outside the bounds, floor below, ceiling above.
  - {name: floor, box: {center: [5.5, 3.0, -0.05], size: [11.2, 6.2, 0.1]}, texture: floor, texture_tile_m: [1.0, 1.0]}
  - {name: ceiling, box: {center: [5.5, 3.0, 2.05], size: [11.2, 6.2, 0.1]}, texture: ceiling, texture_tile_m: [2.0, 2.0]}
  - {name: wall_south, box: {center: [5.5, -0.05, 1.0], size: [11.2, 0.1, 2.0]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_north, box: {center: [5.5, 6.05, 1.0], size: [11.2, 0.1, 2.0]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_west, box: {center: [-0.05, 3.0, 1.0], size: [0.1, 6.0, 2.0]}, texture: wall, texture_tile_m: [1.5, 1.5]}
  - {name: wall_east, box: {center: [11.05, 3.0, 1.0], size: [0.1, 6.0, 2.0]}, texture: wall, texture_tile_m: [1.5, 1.5]}

  # The vertical wall (from the south wall, 2.5 m gap to the north wall) and the T-shaped wall
  # (stem from the north wall, cross bar facing south).
  - {name: wall_vertical, box: {center: [3.6, 1.75, 1.0], size: [0.12, 3.5, 2.0]}, texture: partition, texture_tile_m: [1.5, 1.5]}
  - {name: wall_t_bar, box: {center: [7.6, 2.6, 1.0], size: [2.8, 0.12, 2.0]}, texture: partition, texture_tile_m: [1.5, 1.5]}
  - {name: wall_t_stem, box: {center: [7.6, 4.33, 1.0], size: [0.12, 3.34, 2.0]}, texture: partition, texture_tile_m: [1.5, 1.5]}

  # Five posters of paintings, 1 cm in front of their walls.
  - name: painting_landscape
    salient: true
    quad: {center: [0.01, 4.5, 1.1], size: [1.2, 0.9], normal: [1, 0, 0]}
    texture: landscape
  - name: portrait_south
    salient: true
    quad: {center: [2.0, 0.01, 1.15], size: [0.6, 0.8], normal: [0, 1, 0]}
    texture: portrait_a
  - name: portrait_partition
    salient: true
    quad: {center: [3.67, 1.5, 1.15], size: [0.6, 0.8], normal: [1, 0, 0]}
    texture: portrait_b
  - name: painting_t_bar
    salient: true
    quad: {center: [7.2, 2.53, 1.1], size: [1.0, 1.0], normal: [0, -1, 0]}
    texture: abstract_a
  - name: painting_north_east
    salient: true
    quad: {center: [9.4, 5.99, 1.1], size: [1.2, 0.8], normal: [0, -1, 0]}
    texture: abstract_b

  # Three colourful boxes.
  - name: box_red
    salient: true
    box: {center: [5.2, 4.8, 0.3], size: [0.6, 0.6, 0.6], yaw_deg: 20}
    colour: "#d42a2a"
  - name: box_blue
    salient: true
    box: {center: [10.2, 0.7, 0.35], size: [0.6, 0.8, 0.7]}
    texture: {pattern: stripes, colours: ["#1f4fd1", "#f2f2f2"], feature_px: 12, angle_deg: 0, size_px: [96, 96]}
    texture_tile_m: [0.3, 0.3]
  - name: box_checker
    salient: true
    box: {center: [1.3, 5.2, 0.25], size: [0.7, 0.5, 0.5], yaw_deg: -15}
    texture: {pattern: checker, colours: ["#f5d90a", "#18a84a"], feature_px: 16, size_px: [64, 64]}
    texture_tile_m: [0.25, 0.25]

  # A dressed mannequin in front of the T-bar painting, facing south (its local +x).
  - name: mannequin
    salient: true
    position: [7.45, 1.85, 0.0]
    yaw_deg: -90
    parts:
      - {cylinder: {center: [0, 0.1, 0.43], radius: 0.07, height: 0.86}, colour: "#1f3a93"}
      - {cylinder: {center: [0, -0.1, 0.43], radius: 0.07, height: 0.86}, colour: "#1f3a93"}
      - {box: {center: [0.04, 0.1, 0.04], size: [0.26, 0.1, 0.08]}, colour: "#151515"}
      - {box: {center: [0.04, -0.1, 0.04], size: [0.26, 0.1, 0.08]}, colour: "#151515"}
      - {box: {center: [0, 0, 1.15], size: [0.24, 0.44, 0.58]}, colour: "#e67e22"}
      - {box: {center: [0.125, 0, 1.25], size: [0.01, 0.08, 0.3]}, colour: "#b01020"}
      - {cylinder: {center: [0, 0.28, 1.12], radius: 0.055, height: 0.6}, colour: "#e67e22"}
      - {cylinder: {center: [0, -0.28, 1.12], radius: 0.055, height: 0.6}, colour: "#e67e22"}
      - {sphere: {center: [0, 0.28, 0.78], radius: 0.05}, colour: "#e8c4a0"}
      - {sphere: {center: [0, -0.28, 0.78], radius: 0.05}, colour: "#e8c4a0"}
      - {cylinder: {center: [0, 0, 1.49], radius: 0.05, height: 0.1}, colour: "#e8c4a0"}
      - {sphere: {center: [0, 0, 1.63], radius: 0.11}, colour: "#e8c4a0"}
      - {sphere: {center: [-0.025, 0, 1.67], radius: 0.105}, colour: "#3b2412"}
