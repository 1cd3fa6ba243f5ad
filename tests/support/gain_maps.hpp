#pragma once
// The fixed maps of the gain tests and benchmarks (data/maps/box_room_*.vsepmap), built from
// an analytic box room: depth images are ray-cast against axis-aligned boxes and integrated
// with integrate_depth from a fixed list of poses; then the voxels on a few "posters" and on
// one crate are given saliency directly with set_saliency (one poster inhibited).
//
// Room: V^E = [0, 10] x [0, 6] x [0, 3] m; walls, floor and ceiling 0.1 m outside V^E (so
// their voxels block but are not counted); a crate, a low box, a T-shaped partition with a
// passage, a column. Faces sit off the voxel grid (at .05 / .15 / .25 ...) so that no depth
// endpoint falls on a voxel boundary at r = 0.2 or 0.1. The camera is Table I's (a 1280 x 720
// pinhole at 1/8 scale, 160 x 90, pitched 17.5° down) with d_max^sensor = 5 m.
//   kExplored:     6 x 3 positions at two heights, 8 yaws each: most of the room mapped.
//   kHalfExplored: 2 x 3 positions in the west part (x < 4), 6 yaws: about half mapped.
// Everything is deterministic; gen_gain_maps writes the files (see data/README.md).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vsep/kernels/gains.hpp"

namespace vsep::test {

enum class RoomCoverage { kExplored, kHalfExplored };

struct BoxRoom {
  Aabb bounds;               // V^E
  Aabb interior;             // inside faces of walls, floor and ceiling
  std::vector<Aabb> solids;  // obstacles inside the room
};

[[nodiscard]] BoxRoom box_room();

/// Depth (z, metres) along the ray o + t d, d with unit z in the camera: distance to the first
/// surface, or +inf when none (never happens inside the room).
[[nodiscard]] double cast_depth(const BoxRoom& room, const Vec3d& o, const Vec3d& d);

/// The camera poses (xi) used to map the room for a coverage.
[[nodiscard]] std::vector<State4> mapping_poses(RoomCoverage coverage);

/// Builds the map: empty grid over the room, integrate every pose, assign saliency.
[[nodiscard]] VoxelGrid build_box_room_map(double resolution_m, RoomCoverage coverage);

/// The maps the gain tests run on: data/maps/box_room_{explored,half}.vsepmap and the
/// simulated flights data/maps/{arena,machine_shop}_half.vsepmap (env_maps.hpp), plus the
/// path in the environment variable VSEP_GAIN_TEST_MAP when set.
[[nodiscard]] std::vector<std::filesystem::path> gain_test_map_paths();

/// File name of a stored map under data/maps/ ("box_room_explored.vsepmap", ...).
[[nodiscard]] std::string map_file_name(RoomCoverage coverage);

/// n viewpoints in V^E (0.3 m inside its faces) whose voxel and 6 face neighbours are free,
/// yaw uniform in [-π, π); deterministic for a seed with a given standard library.
[[nodiscard]] std::vector<State4> sample_free_viewpoints(const VoxelGrid& grid, std::size_t n,
                                                         uint64_t seed);

/// Golden gains: viewpoint, its visible-voxel counts and gains, one per line of
/// data/maps/<map>.gains.csv (the counts catch visibility changes on fully explored maps,
/// where the default exploration gain is 0).
struct GoldenGain {
  State4 xi;
  ExplorationCounts counts;
  double exploration_gain_m3 = 0.0;
  double saliency_gain = 0.0;
};
/// The golden rows of a map: sample_free_viewpoints(grid, n, seed) and what `evaluator`
/// gives there.
[[nodiscard]] std::vector<GoldenGain> golden_gains(const VoxelGrid& grid,
                                                   const GainEvaluator& evaluator, std::size_t n,
                                                   uint64_t seed);
void save_golden(const std::filesystem::path& path, const std::vector<GoldenGain>& rows);
[[nodiscard]] std::vector<GoldenGain> load_golden(const std::filesystem::path& path);

/// The gain configuration of the stored goldens and benchmarks: Table I at resolution r.
[[nodiscard]] GainConfig table_i_gain_config(double resolution_m);

}  // namespace vsep::test
