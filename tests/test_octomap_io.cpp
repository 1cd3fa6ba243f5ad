// OctoMap files in and out (io/octomap_io.hpp), checked with OctoMap's own readers: a .bt
// read back with octomap::OcTree::readBinary and expanded to its leaves holds exactly the
// map's known voxels, on the same cells (negative coordinates and the margin included), with
// the same occupied test; a .ot keeps the log-odds bit for bit and the Fig. 6 colours; reading
// either back gives the map's known voxels again; bad files and resolutions fail clearly.

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <fstream>
#include <map>
#include <memory>
#include <tuple>

#include "support/test_paths.hpp"
#include "vsep/io/map_export.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/io/octomap_io.hpp"

namespace vsep {
namespace {

using Cell = std::tuple<int32_t, int32_t, int32_t>;

/// vsep's known voxels: key -> (log-odds, state).
std::map<Cell, std::pair<float, VoxelState>> known(const VoxelGrid& g) {
  std::map<Cell, std::pair<float, VoxelState>> out;
  g.for_each_block([&](const BlockKey& b, const VoxelBlock& block) {
    for (int v = 0; v < kBlockVoxels; ++v)
      if (block.is_known(v)) {
        const VoxelKey k = voxel_of(b, v);
        out[{k.x, k.y, k.z}] = {block.log_odds[static_cast<std::size_t>(v)], g.state(k)};
      }
  });
  return out;
}

/// A small map around the origin: known voxels at negative and positive keys, some in the
/// margin outside V^E, occupied and free, with every saliency label.
VoxelGrid signed_grid() {
  GridConfig c;
  c.resolution_m = 0.25;
  c.bounds = {Vec3d(-2.0, -1.5, -1.0), Vec3d(1.0, 1.5, 1.0)};
  c.margin_m = 0.5;
  VoxelGrid g(c);
  const float occ = g.log_odds_max(), free = g.log_odds_min();
  int n = 0;
  for (int32_t z = -6; z <= 5; ++z)
    for (int32_t y = -8; y <= 7; y += 3)
      for (int32_t x = -10; x <= 5; x += 2) {
        const VoxelKey k{x, y, z};
        if (!g.in_extent(k)) continue;
        const uint32_t b = g.get_or_allocate(block_of(k));
        const bool occupied = (x + y + z) % 3 == 0;
        g.set_log_odds(b, local_index(k),
                       occupied ? occ - 0.01f * static_cast<float>(n % 7)
                                : free + 0.02f * static_cast<float>(n % 5));
        if (occupied && n % 4 != 0)
          g.set_saliency(b, local_index(k), 200.f,
                         n % 4 == 1
                             ? SaliencyState::kSalient
                             : (n % 4 == 2 ? SaliencyState::kInhibited : SaliencyState::kNormal),
                         0.f);
        ++n;
      }
  return g;
}

std::unique_ptr<octomap::OcTree> read_bt(const std::filesystem::path& p) {
  auto t = std::make_unique<octomap::OcTree>(0.1);
  std::ifstream in(p, std::ios::binary);
  EXPECT_TRUE(t->readBinary(in)) << p;
  return t;
}

void expect_same_cells_as_octomap_reads_them(const VoxelGrid& g, const std::string& name) {
  const auto dir = test::temp_dir("octomap_" + name);
  const auto want = known(g);
  const io::OctomapExportStats st = io::write_octomap_bt(g, dir / "m.bt");
  std::size_t occupied = 0;
  for (const auto& [k, v] : want)
    occupied += is_occupied(v.second);
  EXPECT_EQ(st.occupied, occupied);
  EXPECT_EQ(st.free, want.size() - occupied);

  // .bt: the leaves, expanded, are the known voxels; the cells coincide.
  auto bt = read_bt(dir / "m.bt");
  EXPECT_EQ(bt->getResolution(), g.resolution());
  bt->expand();
  std::size_t leaves = 0;
  for (auto it = bt->begin_leafs(); it != bt->end_leafs(); ++it, ++leaves) {
    ASSERT_EQ(it.getDepth(), 16u);
    const octomap::point3d c = it.getCoordinate();
    const VoxelKey k = g.key_of(Vec3d(c.x(), c.y(), c.z()));
    const Vec3d centre = g.center_of(k);
    EXPECT_NEAR(c.x(), centre.x(), 1e-5);  // OctoMap's centres are float
    EXPECT_NEAR(c.y(), centre.y(), 1e-5);
    EXPECT_NEAR(c.z(), centre.z(), 1e-5);
    EXPECT_EQ(it.getKey(), bt->coordToKey(octomap::point3d(static_cast<float>(centre.x()),
                                                           static_cast<float>(centre.y()),
                                                           static_cast<float>(centre.z()))));
    const auto found = want.find({k.x, k.y, k.z});
    ASSERT_NE(found, want.end()) << name << ": leaf at a cell vsep does not know";
    EXPECT_EQ(bt->isNodeOccupied(*it), is_occupied(found->second.second));
  }
  EXPECT_EQ(leaves, want.size()) << name;

  // .ot: log-odds bit for bit, colours per state, through OctoMap's generic reader.
  (void)io::write_octomap_ot(g, dir / "m.ot");
  std::ifstream in(dir / "m.ot", std::ios::binary);
  std::unique_ptr<octomap::AbstractOcTree> a(octomap::AbstractOcTree::read(in));
  auto* ot = dynamic_cast<octomap::ColorOcTree*>(a.get());
  ASSERT_NE(ot, nullptr);
  ot->expand();
  leaves = 0;
  for (auto it = ot->begin_leafs(); it != ot->end_leafs(); ++it, ++leaves) {
    const octomap::point3d c = it.getCoordinate();
    const VoxelKey k = g.key_of(Vec3d(c.x(), c.y(), c.z()));
    const auto found = want.find({k.x, k.y, k.z});
    ASSERT_NE(found, want.end());
    EXPECT_EQ(it->getLogOdds(), found->second.first);
    const std::optional<io::Rgb8> rgb = io::voxel_colour(found->second.second);
    const octomap::ColorOcTreeNode::Color col = it->getColor();
    EXPECT_EQ(col.r, rgb ? rgb->r : 255);
    EXPECT_EQ(col.g, rgb ? rgb->g : 255);
    EXPECT_EQ(col.b, rgb ? rgb->b : 255);
  }
  EXPECT_EQ(leaves, want.size());

  // Back in: the same known voxels; from the .ot with the same log-odds, from the .bt with
  // the same occupied test (the format keeps one bit).
  for (const char* f : {"m.bt", "m.ot"}) {
    const io::OctomapImport r = io::read_octomap(dir / f, g.config());
    EXPECT_EQ(r.imported, want.size()) << f;
    EXPECT_EQ(r.outside_extent, 0u) << f;
    const auto got = known(r.grid);
    ASSERT_EQ(got.size(), want.size()) << f;
    for (const auto& [k, v] : want) {
      const auto it = got.find(k);
      ASSERT_NE(it, got.end());
      EXPECT_EQ(is_occupied(it->second.second), is_occupied(v.second)) << f;
      if (std::string(f) == "m.ot") {
        EXPECT_EQ(it->second.first, v.first);
      }
    }
  }
}

TEST(OctomapIo, TheArenaMapAsOctomapReadsIt) {
  const VoxelGrid g = io::load_map(test::data_path("maps/arena_half.vsepmap"));
  expect_same_cells_as_octomap_reads_them(g, "arena");
}

TEST(OctomapIo, NegativeCoordinatesAndTheMarginLandOnTheSameCells) {
  const VoxelGrid g = signed_grid();
  ASSERT_GT(known(g).size(), 100u);
  bool negative = false, margin = false;
  for (const auto& [k, v] : known(g)) {
    negative = negative || std::get<0>(k) < 0;
    const Vec3d c = g.center_of({std::get<0>(k), std::get<1>(k), std::get<2>(k)});
    margin = margin || !g.bounds().contains(c);
  }
  ASSERT_TRUE(negative && margin);
  expect_same_cells_as_octomap_reads_them(g, "signed");
}

TEST(OctomapIo, CellsOutsideTheExtentAreCountedNotImported) {
  const VoxelGrid g = signed_grid();
  const auto dir = test::temp_dir("octomap_extent");
  (void)io::write_octomap_bt(g, dir / "m.bt");
  GridConfig small = g.config();
  small.bounds = {Vec3d(-0.5, -0.5, -0.5), Vec3d(0.5, 0.5, 0.5)};
  small.margin_m = 0.0;
  const io::OctomapImport r = io::read_octomap(dir / "m.bt", small);
  std::size_t inside = 0;
  for (const auto& [k, v] : known(g))
    inside += r.grid.in_extent({std::get<0>(k), std::get<1>(k), std::get<2>(k)});
  EXPECT_EQ(r.imported, inside);
  EXPECT_EQ(r.imported + r.outside_extent, known(g).size());
  EXPECT_GT(r.outside_extent, 0u);
}

TEST(OctomapIo, PrunedLeavesExpandAndAreClippedToTheExtent) {
  // The arena's free space prunes into coarse leaves; reading them back expands them, and a
  // small extent that cuts through them imports exactly its own known cells.
  const VoxelGrid g = io::load_map(test::data_path("maps/arena_half.vsepmap"));
  const auto dir = test::temp_dir("octomap_pruned");
  (void)io::write_octomap_bt(g, dir / "m.bt");
  auto bt = read_bt(dir / "m.bt");
  std::size_t leaves = 0, coarse = 0;
  for (auto it = bt->begin_leafs(); it != bt->end_leafs(); ++it, ++leaves)
    coarse += it.getDepth() < 16;
  const auto want = known(g);
  ASSERT_GT(coarse, 10u);  // the import below meets pruned leaves
  EXPECT_LT(leaves, want.size());
  GridConfig cut = g.config();
  cut.bounds = {Vec3d(1.1, 0.7, 0.3), Vec3d(3.3, 2.9, 1.7)};  // off the 8-cell boundaries
  cut.margin_m = 0.0;
  const io::OctomapImport r = io::read_octomap(dir / "m.bt", cut);
  std::size_t inside = 0;
  for (const auto& [k, v] : want) {
    const VoxelKey key{std::get<0>(k), std::get<1>(k), std::get<2>(k)};
    if (!r.grid.in_extent(key)) continue;
    ++inside;
    EXPECT_EQ(is_occupied(r.grid.state(key)), is_occupied(v.second));
  }
  EXPECT_GT(inside, 100u);
  EXPECT_EQ(r.imported, inside);
  EXPECT_EQ(r.imported + r.outside_extent, want.size());
}

TEST(OctomapIo, BadFilesAndAnotherResolutionFailNamingTheFile) {
  const VoxelGrid g = signed_grid();
  const auto dir = test::temp_dir("octomap_bad");
  (void)io::write_octomap_bt(g, dir / "m.bt");
  (void)io::write_octomap_ot(g, dir / "m.ot");
  auto message = [&](const std::filesystem::path& p, const GridConfig& c) {
    try {
      (void)io::read_octomap(p, c);
    } catch (const io::OctomapError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  GridConfig other = g.config();
  other.resolution_m = 0.1;
  EXPECT_NE(message(dir / "m.bt", other).find("resolution is 0.25 m, the map's 0.1 m"),
            std::string::npos);
  { std::ofstream(dir / "junk.bt") << "not a tree\n"; }
  EXPECT_NE(message(dir / "junk.bt", g.config()).find("not an OctoMap file"), std::string::npos);
  EXPECT_NE(message(dir / "missing.bt", g.config()).find("cannot open"), std::string::npos);
  for (const char* f : {"m.bt", "m.ot"}) {
    std::ifstream in(dir / f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const auto cut = dir / (std::string("cut_") + f);
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 2 / 3);
    EXPECT_NE(message(cut, g.config()).find("truncated or corrupt"), std::string::npos) << f;
  }
}

// The files the fuzzer found (tests/fuzz/regressions/octomap): before the reader checked
// the node data itself, OctoMap recursed below 16 levels until the memory ran out
// (bt_deep_recursion_oom), a resolution larger than the bounds escaped as
// std::invalid_argument, and a `data` line at the very end of the file was read at offset -1.
TEST(OctomapIo, TheFuzzersFindingsFailCleanlyOrReadAsEmpty) {
  GridConfig c;
  c.resolution_m = 0.0;  // the tree's, as the fuzz target reads them
  c.bounds = {{-2.0, -2.0, -1.0}, {2.0, 2.0, 1.0}};
  const auto dir = test::temp_dir("octomap_fuzz");
  int n = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(test::source_dir() / "tests/fuzz/regressions/octomap")) {
    // The fuzz target's input: the first byte picks the extension.
    std::ifstream in(e.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    ASSERT_FALSE(bytes.empty());
    const auto p = dir / (e.path().filename().string() + ((bytes[0] & 1) ? ".ot" : ".bt"));
    std::ofstream(p, std::ios::binary) << bytes.substr(1);
    // An OctomapError, or (bt_data_line_at_end_of_file: a header and no nodes) an empty tree.
    try {
      EXPECT_EQ(io::read_octomap(p, c).imported, 0u) << e.path();
    } catch (const io::OctomapError&) {
    }
    ++n;
  }
  EXPECT_GE(n, 3);
}

}  // namespace
}  // namespace vsep
