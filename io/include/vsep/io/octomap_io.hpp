#pragma once
// OctoMap files in and out (octomap::OcTree .bt, octomap::ColorOcTree .ot), so that maps can
// be compared with planners that map with OctoMap (NBVP, AEP, the released VSEP) and looked
// at in octovis. A separate library (vsep::octomap_io) so that vsep::io does not pull
// OctoMap into find_package(vsep) users.
//
// Cells: OctoMap's key of a coordinate c at resolution r is floor(c / r) + 2^15 and its
// centre (key - 2^15 + 0.5) r, vsep's key floor(c / r) and centre (key + 0.5) r; so the cells
// coincide and OctoMap key = vsep key + 32768 on each axis, negative coordinates included.
// A vsep key outside [-32768, 32767] has no OctoMap cell: the export throws.
//
// Values: every known voxel of the grid becomes a leaf at depth 16 with the voxel's log-odds
// as stored (vsep clamps them to the map's [clamp_min, clamp_max], as OctoMap does); the tree's
// occupancy threshold, clamping thresholds and hit/miss probabilities are the map's, so
// isNodeOccupied() agrees with vsep's occupied test. The .bt format holds one bit of
// occupancy per leaf (OctoMap's writeBinary stores the maximum-likelihood tree: occupied
// leaves at clamp_max, free at clamp_min); the .ot format keeps the log-odds and adds the
// colour of the paper's Fig. 6 (occupied salient orange, inhibited green, normal blue; free
// leaves white). Files are written atomically (atomic_file.hpp).
//
// Import (.bt or .ot): every leaf (pruned inner leaves expanded to depth-16 cells) becomes a
// known voxel with the leaf's log-odds, clamped to the map's range. Leaves outside the map's
// extent (bounds + margin) are counted and not imported; saliency labels are not imported.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "vsep/kernels/voxel_grid.hpp"

namespace vsep::io {

class OctomapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OctomapExportStats {
  std::size_t occupied = 0;  // leaves written occupied
  std::size_t free = 0;      // leaves written free
};

/// Writes `grid`'s known voxels as an OcTree (.bt). Throws OctomapError (a key beyond
/// OctoMap's range) or AtomicWriteError (the file); the previous file is then intact.
OctomapExportStats write_octomap_bt(const VoxelGrid& grid, const std::filesystem::path& path);
/// The same as a ColorOcTree (.ot) in Fig. 6 colours, with the log-odds as stored.
OctomapExportStats write_octomap_ot(const VoxelGrid& grid, const std::filesystem::path& path);

struct OctomapImport {
  VoxelGrid grid;
  std::size_t imported = 0;        // depth-16 cells set
  std::size_t outside_extent = 0;  // depth-16 cells outside bounds + margin, dropped
  double tree_resolution_m = 0.0;
};

/// Reads a .bt or .ot file into a grid with `config` (its bounds and margin; its resolution
/// must equal the tree's within 1e-9 relative, otherwise OctomapError names both; <= 0: the
/// tree's). Throws OctomapError naming the file for a missing, unreadable or non-OctoMap
/// file, std::invalid_argument for a bad config.
[[nodiscard]] OctomapImport read_octomap(const std::filesystem::path& path, GridConfig config);

}  // namespace vsep::io
