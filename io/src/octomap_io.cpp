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
#include <vector>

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

/// An OctoMap file checked before OctoMap reads it. OctoMap's readers follow the child bits
/// of each node into the stream without a bound: a truncated file makes them recurse on
/// uninitialised bytes, and a crafted one recurses and allocates children far below the
/// tree's 16 levels (until the stack or the memory runs out). So vsep walks the data itself
/// (iteratively, at most 16 levels, every byte present) and hands OctoMap a canonical copy:
/// its own header and the bytes of the nodes it walked, nothing else.
///
/// The formats, as OctoMap 1.9 writes them. Header: a first line naming the format, then
/// lines `id NAME`, `size N` (nodes), `res R` (metres), `# comment`, ending with `data`.
/// - .bt (OcTree::writeBinary): per node, depth first from the root, two bytes holding two
///   bits per child (children 0-3, then 4-7; bit 2i set and 2i+1 clear: a free leaf, the
///   reverse: an occupied leaf, both: an inner node, whose own two bytes follow in child
///   order; neither: no child).
/// - .ot (AbstractOcTree::write): per node, depth first, its value (a float log-odds), for a
///   ColorOcTree three colour bytes, then one byte with a bit per existing child.
struct TreeFile {
  bool binary = false;
  std::string id;
  double resolution_m = 0.0;
  uint64_t nodes = 0;     // nodes walked
  std::string canonical;  // header + the nodes' bytes, what OctoMap is given
};

constexpr int kTreeDepth = 16;
constexpr const char* kBinaryFirstLine = "# Octomap OcTree binary file";
constexpr const char* kFullFirstLine = "# Octomap OcTree file";

/// Walks the node data from `at`; returns the bytes used. Throws OctomapError.
std::size_t walk_nodes(const std::string& b, std::size_t at, bool binary, std::size_t value_bytes,
                       uint64_t& nodes, const std::string& name) {
  std::size_t pos = at;
  auto corrupt = [&](const std::string& why) {
    return OctomapError(name + ": truncated or corrupt " + (binary ? ".bt" : ".ot") + " file (" +
                        why + ", at byte " + std::to_string(pos) + ")");
  };
  const std::size_t node_bytes = binary ? 2 : value_bytes + 1;
  std::vector<int> stack{0};  // depths of the nodes still to read (the root first)
  while (!stack.empty()) {
    const int depth = stack.back();
    stack.pop_back();
    if (b.size() - pos < node_bytes)
      throw corrupt("node " + std::to_string(nodes) + " is cut short");
    ++nodes;
    int n_inner = 0;  // children that are inner nodes (their bytes follow)
    if (binary) {
      for (int half = 0; half < 2; ++half) {
        const auto bits = static_cast<unsigned char>(b[pos + static_cast<std::size_t>(half)]);
        for (int i = 0; i < 4; ++i) {
          const unsigned pair = (bits >> (2 * i)) & 3u;
          if (pair == 3u)
            ++n_inner;
          else if (pair != 0u)
            ++nodes;  // a leaf child, counted in OctoMap's size like every node
        }
      }
    } else {
      const auto bits = static_cast<unsigned char>(b[pos + value_bytes]);
      for (int i = 0; i < 8; ++i)
        if ((bits >> i) & 1u) ++n_inner;
    }
    pos += node_bytes;
    // .bt: an inner child of a node at depth d is itself at d + 1 and describes children at
    // d + 2, so d + 1 < 16; .ot: a child is at d + 1 <= 16.
    if (n_inner > 0 && (binary ? depth + 1 >= kTreeDepth : depth + 1 > kTreeDepth))
      throw corrupt("a node below the tree's " + std::to_string(kTreeDepth) + " levels");
    for (int i = n_inner - 1; i >= 0; --i)
      stack.push_back(depth + 1);
  }
  return pos - at;
}

TreeFile check_tree_file(const std::filesystem::path& path) {
  const std::string bytes = read_whole_file_as<OctomapError>(path);
  TreeFile t;
  const std::string first = bytes.substr(0, bytes.find('\n'));
  if (first.rfind(kBinaryFirstLine, 0) == 0)
    t.binary = true;
  else if (first.rfind(kFullFirstLine, 0) != 0)
    throw OctomapError(path.string() +
                       ": not an OctoMap file (expected a .bt or .ot header, got '" +
                       first.substr(0, 60) + "')");
  const std::string what = t.binary ? ".bt" : ".ot";
  // The header, token by token as OctoMap reads it, up to the line that starts the data.
  std::istringstream h(bytes);
  std::string line, token;
  std::getline(h, line);
  bool have_res = false, have_data = false, have_size = false;
  uint64_t size = 0;
  while (!have_data && h >> token) {
    if (token == "data") {
      std::getline(h, line);
      have_data = true;
    } else if (token == "id") {
      h >> t.id;
    } else if (token == "res") {
      have_res = static_cast<bool>(h >> t.resolution_m);
    } else if (token == "size") {
      have_size = static_cast<bool>(h >> size);
    } else {  // comments and keys OctoMap skips
      std::getline(h, line);
    }
  }
  if (!have_data || !h)
    throw OctomapError(path.string() + ": truncated or corrupt " + what +
                       " file (no data section)");
  if (!have_res || !std::isfinite(t.resolution_m) || t.resolution_m <= 0.0 ||
      t.resolution_m > 1000.0)
    throw OctomapError(path.string() + ": the header gives no resolution in (0, 1000] m");
  // A .bt holds occupancy only, whatever tree wrote it (OctoMap's readBinary does not look at
  // the id: a ColorOcTree's or an OcTreeStamped's .bt reads as an OcTree).
  if (t.binary) t.id = "OcTree";
  std::size_t value_bytes = 0;
  if (t.id == "OcTree")
    value_bytes = 4;
  else if (t.id == "ColorOcTree" && !t.binary)
    value_bytes = 7;
  else
    throw OctomapError(path.string() + ": tree type '" + t.id.substr(0, 40) +
                       "' is not an OcTree or a ColorOcTree");
  // Where the node data start (at the end when the `data` line is the file's last; tellg()
  // reports -1 once the stream has reached the end).
  const std::streamoff at = h.eof() ? -1 : static_cast<std::streamoff>(h.tellg());
  const std::size_t data =
      at < 0 ? bytes.size() : std::min(static_cast<std::size_t>(at), bytes.size());
  // An empty tree has no node data.
  const std::size_t used =
      data == bytes.size() ? 0
                           : walk_nodes(bytes, data, t.binary, value_bytes, t.nodes, path.string());
  // The header's node count is the file's own integrity check (OctoMap's readBinary fails
  // without it): a file cut after its header, or whose bytes form a smaller tree, is refused.
  if (have_size && size != t.nodes)
    throw OctomapError(path.string() + ": truncated or corrupt " + what +
                       " file (the header says " + std::to_string(size) + " nodes, the data hold " +
                       std::to_string(t.nodes) + ")");
  char res[40];
  std::snprintf(res, sizeof res, "%.17g", t.resolution_m);
  t.canonical = std::string(t.binary ? kBinaryFirstLine : kFullFirstLine) + "\nid " + t.id +
                "\nsize " + std::to_string(t.nodes) + "\nres " + res + "\ndata\n" +
                bytes.substr(data, used);
  return t;
}

std::unique_ptr<octomap::AbstractOccupancyOcTree> read_tree(const std::filesystem::path& path) {
  TreeFile t = check_tree_file(path);
  std::istringstream in(std::move(t.canonical), std::ios::binary);  // no third copy of the file
  if (t.binary) {
    auto tree = std::make_unique<octomap::OcTree>(t.resolution_m);
    if (!tree->readBinary(in) || in.fail())
      throw OctomapError(path.string() + ": OctoMap could not read the .bt file");
    return tree;
  }
  std::unique_ptr<octomap::AbstractOcTree> a(octomap::AbstractOcTree::read(in));
  auto* occ = dynamic_cast<octomap::AbstractOccupancyOcTree*>(a.get());
  if (occ == nullptr || in.fail())
    throw OctomapError(path.string() + ": OctoMap could not read the .ot file");
  a.release();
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
  const bool from_tree = config.resolution_m <= 0.0;
  if (from_tree) {
    // The tree's resolution with the caller's bounds: a file whose resolution does not fit
    // them is the file's fault, said as such (a bad config of the caller's stays
    // std::invalid_argument).
    config.resolution_m = res;
    try {
      validate(config);
    } catch (const std::invalid_argument& e) {
      throw OctomapError(path.string() + ": the tree's resolution (" + metres(res) +
                         " m) does not fit the map: " + e.what());
    }
  }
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
