#pragma once
// A seeded generator of indoor scenes for campaigns and tests: rooms along a corridor, doors,
// clutter, salient objects at random places and a start pose in free space. The result is a
// scene file (data/scenes/README.md), so a generated scene can be read, flown, shown and
// kept like any other; `vsep generate-scene` writes one and `vsep campaign` flies many.
//
// Layout, in a frame whose u axis runs along the corridor (mapped to x or y at random):
//   - the shell: floor, ceiling and four walls just outside the bounds [0, W] x [0, D] x
//     [0, H], as in the repository's rooms;
//   - a corridor across the whole length, with rooms on one or both sides. Each side is split
//     into 1-3 rooms by partition walls; every room has a door to the corridor, and a
//     partition has a door to its neighbour with probability 1/2. One side may be an open hall
//     (no corridor wall). Doors are openings from floor to ceiling;
//   - clutter (tables, cabinets against walls, crates, pillars) in the rooms, never in the
//     corridor nor in front of a door (door_clearance_m out from the wall on both sides, over
//     the door's width and 0.3 m beyond each side), at least clutter_gap_m from each other;
//   - salient objects: posters (painting, landscape, portrait, warning, prohibition and fire
//     signs) on wall faces, and coloured furniture, people and fire extinguishers on the
//     floor, placed as the clutter is;
//   - the start: a position whose collision box (grown by start_margin_m) touches nothing,
//     and a random yaw.
// Doors and the corridor are wider than the collision box plus two voxels of the coarsest
// map the presets use (0.85 + 2 x 0.4 m), so the planner's occupancy checks can pass them.
//
// Everything follows from the options, the seed included: the same options give the same
// text on every machine (a private 64-bit generator, no std::*_distribution). The text is
// checked with io::parse_scene before it is returned.
//
// Threading: reentrant.

#include <array>
#include <cstdint>
#include <string>

namespace vsep::io {

struct SceneGeneratorOptions {
  uint64_t seed = 1;
  std::array<double, 2> length_m{9.0, 14.0};  // along the corridor (u), range
  std::array<double, 2> width_m{6.5, 10.0};   // across it (v), range
  std::array<double, 2> height_m{2.4, 3.0};
  std::array<double, 2> corridor_width_m{2.1, 2.7};
  std::array<double, 2> door_width_m{1.9, 2.4};
  double door_clearance_m = 1.3;  // nothing on the floor this far out from a door's gap
  double clutter_gap_m = 1.1;     // between floor objects (footprints)
  std::array<int, 2> clutter_per_room{0, 3};
  std::array<int, 2> salient_objects{3, 10};
  double start_margin_m = 0.3;

  /// Throws std::invalid_argument naming the field (ranges reversed or outside what the
  /// layout can hold, e.g. a door wider than a room can be).
  void validate() const;
};

/// The scene file's text ("vsep_scene: 1", name "gen_<seed>", the options in its header
/// comment, as vsep generate-scene's arguments). Throws std::invalid_argument for invalid options,
/// and std::logic_error if the result does not load (a defect of the generator).
[[nodiscard]] std::string generate_scene_yaml(const SceneGeneratorOptions& options);

/// A warehouse for large-environment studies (issue 24): one building of L x D x H m, its
/// length split into halls by fire walls with doors; in each hall, rows of pallet racks along
/// x with aisles between them and cross aisles that cut the rows into bays; a perimeter aisle
/// along the walls; salient warning, prohibition and fire signs on rack ends and walls, fire
/// extinguishers and coloured pallets by the walls; a start in the perimeter aisle.
///
/// Sizes are exact (not ranges), so that a scaling study can name them: `vsep
/// generate-scene --warehouse 120x80x5 --seed 1`. Every aisle, cross aisle and door is at
/// least aisle_min_m wide, wider than the collision box plus two voxels of the coarsest
/// map (0.85 + 2 x 0.4 m), and racks stop rack_headroom_m below the ceiling. The same options
/// give the same text on every machine; the text is checked with io::parse_scene.
struct WarehouseOptions {
  uint64_t seed = 1;
  double length_m = 30.0;          // x
  double width_m = 20.0;           // y
  double height_m = 5.0;           // z
  double hall_length_m = 40.0;     // a fire wall with doors about this often along x
  double aisle_min_m = 2.4;        // aisles are 2.4-3.2 m, cross aisles 3-3.6 m
  double perimeter_m = 3.4;        // free strip along the walls (pallets take <= 1 m of it)
  double rack_headroom_m = 1.0;    // racks end at least this far below the ceiling
  double salient_per_100m2 = 1.0;  // salient objects per 100 m^2 of floor

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// The scene file's text (name "warehouse_<L>x<D>x<H>_<seed>", the options in its header).
/// Throws as generate_scene_yaml does.
[[nodiscard]] std::string generate_warehouse_yaml(const WarehouseOptions& options);

}  // namespace vsep::io
