#include "vsep/io/octomap_io.hpp"

#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "vsep/io/atomic_file.hpp"
#include "vsep/io/map_export.hpp"

namespace vsep::io {
namespace {

constexpr int32_t kTreeMaxVal = 32768;  // OctoMap's key offset at depth 16 (2^15)

octomap::OcTreeKey octomap_key(const VoxelKey& k) {
  auto axis = [&](int32_t v) {
    if (v < -kTreeMaxVal || v >= kTreeMaxVal)
      throw OctomapError("OctoMap export: voxel key (" + std::to_string(k.x) + ", " +
                         std::to_string(k.y) + ", " + std::to_string(k.z) +
                         ") lies beyond OctoMap's 2^16 cells per axis");
    return static_cast<octomap::key_type>(v + kTreeMaxVal);
  };
  return octomap::OcTreeKey(axis(k.x), axis(k.y), axis(k.z));
}

/// The map's occupancy model on the tree, so that isNodeOccupied() is vsep's occupied test.
template <class Tree>
void set_model(Tree& tree, const OccupancyParams& p) {
  tree.setProbHit(p.prob_hit);
  tree.setProbMiss(p.prob_miss);
  tree.setClampingThresMin(p.clamp_min);
  tree.setClampingThresMax(p.clamp_max);
  tree.setOccupancyThres(p.occupied_threshold);
}

/// Every known voxel into the tree at its log-odds; f(node, state) per leaf set.
template <class Tree, class F>
OctomapExportStats fill(const VoxelGrid& grid, Tree& tree, F&& on_leaf) {
  OctomapExportStats stats;
  grid.for_each_block([&](const BlockKey& b, const VoxelBlock& block) {
    for (int v = 0; v < kBlockVoxels; ++v) {
      if (!block.is_known(v)) continue;
      const VoxelKey k = voxel_of(b, v);
      auto* node = tree.setNodeValue(octomap_key(k), block.log_odds[static_cast<std::size_t>(v)],
                                     /*lazy_eval=*/true);
      const VoxelState s = grid.state(k);
      (is_occupied(s) ? stats.occupied : stats.free) += 1;
      on_leaf(node, s);
    }
  });
  tree.updateInnerOccupancy();
  return stats;
}

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string first_line(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw OctomapError(path.string() + ": cannot open");
  std::string line;
  std::getline(in, line);
  return line;
}

/// What kind of OctoMap file `path` is, from its first line (OctoMap's own headers).
bool is_binary_tree(const std::filesystem::path& path) {
  const std::string line = first_line(path);
  if (line.rfind("# Octomap OcTree binary file", 0) == 0) return true;
  if (line.rfind("# Octomap OcTree file", 0) == 0) return false;
  throw OctomapError(path.string() + ": not an OctoMap file (expected a .bt or .ot header, got '" +
                     line.substr(0, 60) + "')");
}

std::unique_ptr<octomap::AbstractOccupancyOcTree> read_tree(const std::filesystem::path& path) {
  if (is_binary_tree(path)) {
    auto tree = std::make_unique<octomap::OcTree>(0.1);
    std::ifstream in(path, std::ios::binary);
    if (!tree->readBinary(in) || in.fail())
      throw OctomapError(path.string() + ": truncated or corrupt .bt file");
    return tree;
  }
  // OctoMap's .ot reader follows each node's child bits without checking the stream, so a
  // truncated file makes it recurse on uninitialised bytes (a stack overflow under ASan).
  // Check first that the data holds the `size` nodes the header announces (value, [colour,]
  // child bits per node).
  std::ifstream file(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(file)), {});
  const std::size_t data = bytes.find("\ndata\n");
  auto header_value = [&](const std::string& key) -> std::string {
    const std::size_t at = bytes.find("\n" + key + " ");
    if (at == std::string::npos || at > data) return {};
    const std::size_t from = at + key.size() + 2;
    return bytes.substr(from, bytes.find('\n', from) - from);
  };
  if (data == std::string::npos)
    throw OctomapError(path.string() + ": truncated or corrupt .ot file (no data section)");
  const std::string id = header_value("id");
  const std::size_t node_bytes = id == "ColorOcTree" ? 8 : (id == "OcTree" ? 5 : 0);
  if (node_bytes == 0)
    throw OctomapError(path.string() + ": tree type '" + id +
                       "' is not an OcTree or a ColorOcTree");
  std::size_t nodes = 0;
  try {
    nodes = std::stoull(header_value("size"));
  } catch (const std::exception&) {
    throw OctomapError(path.string() + ": truncated or corrupt .ot file (no node count)");
  }
  if (bytes.size() - (data + 6) < nodes * node_bytes)
    throw OctomapError(path.string() + ": truncated or corrupt .ot file (" +
                       std::to_string(bytes.size() - (data + 6)) + " bytes of data for " +
                       std::to_string(nodes) + " nodes)");
  std::istringstream in(bytes, std::ios::binary);
  std::unique_ptr<octomap::AbstractOcTree> t(octomap::AbstractOcTree::read(in));
  auto* occ = dynamic_cast<octomap::AbstractOccupancyOcTree*>(t.get());
  if (occ == nullptr || in.fail())
    throw OctomapError(path.string() + ": truncated or corrupt .ot file, or not an occupancy tree");
  t.release();
  return std::unique_ptr<octomap::AbstractOccupancyOcTree>(occ);
}

template <class Tree>
void import_leaves(const Tree& tree, OctomapImport& out) {
  VoxelGrid& grid = out.grid;
  const double r = grid.resolution();
  const float lo_min = grid.log_odds_min(), lo_max = grid.log_odds_max();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const double size = it.getSize();
    const octomap::point3d c = it.getCoordinate();
    const int n = static_cast<int>(std::lround(size / r));  // cells per axis of this leaf
    const VoxelKey k0 = grid.key_of(Vec3d(
        c.x() - 0.5 * size + 0.5 * r, c.y() - 0.5 * size + 0.5 * r, c.z() - 0.5 * size + 0.5 * r));
    const float lo = std::clamp(it->getLogOdds(), lo_min, lo_max);
    // The leaf's cells clipped to the extent; the rest are counted, not visited (a coarse
    // pruned leaf may hold up to 2^48 cells).
    const VoxelKey lo_k = grid.extent_min_key(), hi_k = grid.extent_max_key();
    const int64_t x0 = std::max<int64_t>(k0.x, lo_k.x),
                  x1 = std::min<int64_t>(k0.x + n - 1, hi_k.x);
    const int64_t y0 = std::max<int64_t>(k0.y, lo_k.y),
                  y1 = std::min<int64_t>(k0.y + n - 1, hi_k.y);
    const int64_t z0 = std::max<int64_t>(k0.z, lo_k.z),
                  z1 = std::min<int64_t>(k0.z + n - 1, hi_k.z);
    const auto span = [](int64_t a, int64_t b) {
      return b >= a ? static_cast<uint64_t>(b - a + 1) : 0u;
    };
    const uint64_t inside = span(x0, x1) * span(y0, y1) * span(z0, z1);
    const uint64_t all =
        static_cast<uint64_t>(n) * static_cast<uint64_t>(n) * static_cast<uint64_t>(n);
    out.outside_extent += all - inside;
    for (int64_t z = z0; z <= z1; ++z)
      for (int64_t y = y0; y <= y1; ++y)
        for (int64_t x = x0; x <= x1; ++x) {
          const VoxelKey k{static_cast<int32_t>(x), static_cast<int32_t>(y),
                           static_cast<int32_t>(z)};
          if (!grid.in_extent(k)) {  // the extent is a box of keys: never, kept as a guard
            ++out.outside_extent;
            continue;
          }
          grid.set_log_odds(grid.get_or_allocate(block_of(k)), local_index(k), lo);
          ++out.imported;
        }
  }
}

}  // namespace

OctomapExportStats write_octomap_bt(const VoxelGrid& grid, const std::filesystem::path& path) {
  octomap::OcTree tree(grid.resolution());
  set_model(tree, grid.config().occupancy);
  const OctomapExportStats stats = fill(grid, tree, [](auto*, VoxelState) {});
  std::ostringstream os(std::ios::binary);
  if (!tree.writeBinary(os))
    throw OctomapError(path.string() + ": OctoMap could not encode the tree");
  write_file_atomic(path, os.str());
  return stats;
}

OctomapExportStats write_octomap_ot(const VoxelGrid& grid, const std::filesystem::path& path) {
  octomap::ColorOcTree tree(grid.resolution());
  set_model(tree, grid.config().occupancy);
  const OctomapExportStats stats = fill(grid, tree, [](octomap::ColorOcTreeNode* n, VoxelState s) {
    const std::optional<Rgb8> c = voxel_colour(s);  // Fig. 6; free leaves white
    const Rgb8 rgb = c ? *c : Rgb8{255, 255, 255};
    n->setColor(rgb.r, rgb.g, rgb.b);
  });
  std::ostringstream os(std::ios::binary);
  if (!tree.write(os)) throw OctomapError(path.string() + ": OctoMap could not encode the tree");
  write_file_atomic(path, os.str());
  return stats;
}

OctomapImport read_octomap(const std::filesystem::path& path, GridConfig config) {
  const std::unique_ptr<octomap::AbstractOccupancyOcTree> tree = read_tree(path);
  const double res = tree->getResolution();
  if (config.resolution_m <= 0.0) config.resolution_m = res;
  if (!(std::abs(res - config.resolution_m) <= 1e-9 * config.resolution_m))
    throw OctomapError(path.string() + ": the tree's resolution is " + metres(res) +
                       " m, the map's " + metres(config.resolution_m) +
                       " m (vsep does not resample; set the map's resolution to the tree's)");
  OctomapImport out{VoxelGrid(config), 0, 0, res};
  if (const auto* t = dynamic_cast<const octomap::OcTree*>(tree.get()))
    import_leaves(*t, out);
  else if (const auto* c = dynamic_cast<const octomap::ColorOcTree*>(tree.get()))
    import_leaves(*c, out);
  else
    throw OctomapError(path.string() + ": tree type '" + tree->getTreeType() +
                       "' is not an OcTree or a ColorOcTree");
  return out;
}

}  // namespace vsep::io
