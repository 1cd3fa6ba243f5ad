// vsep map MAPFILE [--diff OTHER.vsepmap [--occupancy]] [--render OUT.png] [--ply OUT.ply] [--view
// AZ,EL | --eye X,Y,Z --look-at X,Y,Z]
//          [--bt OUT.bt] [--ot OUT.ot]
// vsep map --from-bt IN.bt|IN.ot --bounds MINX,MINY,MINZ,MAXX,MAXY,MAXZ --out MAP.vsepmap
//          [--resolution R] [--margin M] [the exports above]
//
// Prints what a stored map holds (voxel counts per state, inside V^E and stored, blocks,
// memory) and optionally exports it in the voxel colours of the paper's Fig. 6: a PNG
// rendered with Embree from an automatic oblique view or a chosen viewpoint, and/or a PLY
// (coloured cubes, or points with --points), and OctoMap files (octomap_io.hpp): an OcTree
// (.bt) and a ColorOcTree in the Fig. 6 colours (.ot). --from-bt builds a map from an OctoMap
// file (a .bt or an .ot) in the given V^E and writes it as a .vsepmap.

#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"
#include "vsep/io/map_export.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/io/octomap_io.hpp"

namespace vsep::cli {
namespace {

struct MapOptions {
  std::string map;
  std::string render;
  std::string ply;
  bool points = false;
  std::vector<double> view;     // azimuth, elevation in degrees
  std::vector<double> eye;      // x, y, z
  std::vector<double> look_at;  // x, y, z
  std::string size = "1280x720";
  double fov_v_deg = 50.0;
  int threads = 0;
  std::string bt, ot;          // OctoMap exports
  std::string from_bt;         // OctoMap import
  std::vector<double> bounds;  // with --from-bt: V^E
  std::string out;             // with --from-bt: the .vsepmap written
  double resolution = 0.0;     // with --from-bt: expected resolution (0: the tree's)
  double margin = GridConfig{}.margin_m;
  std::string diff;        // another map to compare with
  bool occupancy = false;  // with --diff: compare unknown / free / occupied only
};

unsigned long long ull(uint64_t v) {
  return static_cast<unsigned long long>(v);
}

/// The voxels whose state differs between `a` and `b` (the known voxels of either), by state
/// pair; with `occupancy`, the three occupied states count as one. Returns the differing count.
uint64_t print_diff(const VoxelGrid& a, const VoxelGrid& b, const std::string& name_b,
                    bool occupancy) {
  if (a.resolution() != b.resolution() || a.bounds().min != b.bounds().min ||
      a.bounds().max != b.bounds().max) {
    std::printf("diff %s: a different grid (resolution or bounds); every voxel differs\n",
                name_b.c_str());
    return 1;
  }
  auto cls = [&](VoxelState s) {
    return occupancy && is_occupied(s) ? VoxelState::kOccupiedNormal : s;
  };
  std::array<std::array<uint64_t, 5>, 5> pairs{};
  uint64_t compared = 0;
  auto visit = [&](const VoxelGrid& g, const VoxelGrid& other, bool second) {
    g.for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
      const VoxelState t = other.state(k);
      if (second && t != VoxelState::kUnknown) return;  // counted from the first map
      ++compared;
      const VoxelState x = second ? t : s, y = second ? s : t;
      ++pairs[static_cast<int>(cls(x))][static_cast<int>(cls(y))];
    });
  };
  visit(a, b, false);
  visit(b, a, true);
  uint64_t differ = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      if (i != j && pairs[i][j] > 0) {
        differ += pairs[i][j];
        std::printf("  %llu voxels %s here, %s in %s\n", ull(pairs[i][j]),
                    occupancy && i == 2 ? "occupied" : to_string(static_cast<VoxelState>(i)),
                    occupancy && j == 2 ? "occupied" : to_string(static_cast<VoxelState>(j)),
                    name_b.c_str());
      }
  std::printf("diff %s%s: %llu of %llu known voxels differ%s\n", name_b.c_str(),
              occupancy ? " (occupancy)" : "", ull(differ), ull(compared),
              differ == 0 ? " (identical)" : "");
  return differ;
}

void print_counts(const std::string& name, const VoxelGrid& grid) {
  std::array<uint64_t, 5> stored{};
  grid.for_each_known_voxel([&](const VoxelKey&, VoxelState s) { ++stored[static_cast<int>(s)]; });
  const std::array<uint64_t, 5> in = grid.state_counts_in_bounds();
  auto of = [&](VoxelState s) { return ull(in[static_cast<std::size_t>(s)]); };
  const Aabb& b = grid.bounds();
  std::printf("vsep map %s: r = %g m, bounds [%g %g %g] - [%g %g %g] m, %zu blocks, %.1f KiB\n",
              name.c_str(), grid.resolution(), b.min.x(), b.min.y(), b.min.z(), b.max.x(),
              b.max.y(), b.max.z(), grid.num_blocks(),
              static_cast<double>(grid.memory_bytes()) / 1024.0);
  std::printf("  %-19s %12s %12s\n", "state", "in V^E", "stored");
  std::printf("  %-19s %12llu %12s\n", to_string(VoxelState::kUnknown), of(VoxelState::kUnknown),
              "-");
  for (const VoxelState s : {VoxelState::kFree, VoxelState::kOccupiedNormal,
                             VoxelState::kOccupiedSalient, VoxelState::kOccupiedInhibited})
    std::printf("  %-19s %12llu %12llu\n", to_string(s), of(s), ull(stored[static_cast<int>(s)]));
  std::printf("  explored fraction eps = %.2f %%\n", 100.0 * grid.explored_fraction());
}

VoxelGrid import_octomap(const MapOptions& opt) {
  GridConfig gc;
  gc.resolution_m = opt.resolution;  // 0: the tree's (read_octomap)
  gc.bounds = {Vec3d(opt.bounds[0], opt.bounds[1], opt.bounds[2]),
               Vec3d(opt.bounds[3], opt.bounds[4], opt.bounds[5])};
  gc.margin_m = opt.margin;
  io::OctomapImport in = io::read_octomap(opt.from_bt, gc);
  std::printf(
      "read %s: r = %g m, %zu cells imported, %zu outside the map's extent (bounds + %g m) "
      "not imported\n",
      opt.from_bt.c_str(), in.tree_resolution_m, in.imported, in.outside_extent, gc.margin_m);
  io::save_map(in.grid, opt.out);
  std::printf("wrote %s\n", opt.out.c_str());
  return std::move(in.grid);
}

int run_map(const MapOptions& opt) {
  if (opt.from_bt.empty() == opt.map.empty())
    throw std::invalid_argument("give a map file or --from-bt FILE, not both or neither");
  if (!opt.from_bt.empty() && (opt.bounds.empty() || opt.out.empty()))
    throw std::invalid_argument("--from-bt needs --bounds and --out");
  const VoxelGrid grid = opt.from_bt.empty() ? io::load_map(opt.map) : import_octomap(opt);
  print_counts(opt.from_bt.empty() ? opt.map : opt.out, grid);
  uint64_t differ = 0;
  if (!opt.diff.empty()) differ = print_diff(grid, io::load_map(opt.diff), opt.diff, opt.occupancy);

  if (!opt.bt.empty()) {
    const io::OctomapExportStats s = io::write_octomap_bt(grid, opt.bt);
    std::printf("wrote %s: OcTree, %zu occupied and %zu free leaves at r = %g m\n", opt.bt.c_str(),
                s.occupied, s.free, grid.resolution());
  }
  if (!opt.ot.empty()) {
    const io::OctomapExportStats s = io::write_octomap_ot(grid, opt.ot);
    std::printf("wrote %s: ColorOcTree (Fig. 6 colours), %zu occupied and %zu free leaves\n",
                opt.ot.c_str(), s.occupied, s.free);
  }

  if (!opt.ply.empty()) {
    io::PlyOptions po;
    po.geometry = opt.points ? io::PlyGeometry::kPoints : io::PlyGeometry::kCubes;
    const io::PlyStats s = io::write_map_ply(grid, opt.ply, po);
    std::printf("wrote %s: %zu occupied voxels as %s (%zu vertices, %zu faces)\n", opt.ply.c_str(),
                s.voxels, opt.points ? "points" : "cubes", s.vertices, s.faces);
  }
  if (!opt.render.empty()) {
    io::MapRenderOptions ro;
    int w = 0, h = 0;
    if (std::sscanf(opt.size.c_str(), "%dx%d", &w, &h) != 2)
      throw std::invalid_argument("--size: expected WIDTHxHEIGHT, got '" + opt.size + "'");
    ro.width_px = w;
    ro.height_px = h;
    ro.fov_v_deg = opt.fov_v_deg;
    if (!opt.view.empty()) {
      ro.azimuth_deg = opt.view[0];
      ro.elevation_deg = opt.view[1];
    }
    if (!opt.eye.empty()) {
      const Vec3d eye(opt.eye[0], opt.eye[1], opt.eye[2]);
      const Vec3d target(opt.look_at[0], opt.look_at[1], opt.look_at[2]);
      if ((target - eye).norm() < 1e-9)
        throw std::invalid_argument("--eye and --look-at must differ");
      ro.T_W_C = io::camera_looking_at(eye, target);
    }
    const int threads = opt.threads > 0 ? opt.threads : tbb::info::default_concurrency();
    tbb::task_arena arena(threads);
    arena.execute([&] { (void)io::render_map_png(grid, opt.render, ro); });
    const io::MapCamera cam = io::map_camera(grid, ro);
    const Vec3d e = cam.T_W_C.translation();
    std::printf("wrote %s: %dx%d, camera at [%.2f %.2f %.2f] m%s\n", opt.render.c_str(), w, h,
                e.x(), e.y(), e.z(), ro.T_W_C ? "" : " (automatic view)");
  }
  return differ == 0 ? 0 : 1;
}

}  // namespace

void add_map(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<MapOptions>();
  CLI::App* cmd = app.add_subcommand(
      "map",
      "Print the voxel counts of a map file; render it (PNG) or export it (PLY, OctoMap); "
      "or build one from an OctoMap file");
  cmd->add_option("map", opt->map, "Map file (.vsepmap)")->check(CLI::ExistingFile);
  cmd->add_option("--diff", opt->diff,
                  "Compare with this map voxel by voxel; exit 1 when they differ")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--occupancy", opt->occupancy,
                "With --diff: compare unknown / free / occupied only (not the saliency labels)");
  cmd->add_option("--bt", opt->bt, "Write an OctoMap OcTree (.bt) of every known voxel");
  cmd->add_option("--ot", opt->ot,
                  "Write an OctoMap ColorOcTree (.ot) with log-odds and the Fig. 6 colours");
  auto* from = cmd->add_option("--from-bt", opt->from_bt,
                               "Build the map from an OctoMap file (.bt or .ot) instead")
                   ->check(CLI::ExistingFile);
  auto* bounds = cmd->add_option("--bounds", opt->bounds,
                                 "With --from-bt: V^E, MINX,MINY,MINZ,MAXX,MAXY,MAXZ in metres")
                     ->expected(6)
                     ->delimiter(',');
  auto* out = cmd->add_option("--out", opt->out, "With --from-bt: the .vsepmap to write");
  auto* res = cmd->add_option("--resolution", opt->resolution,
                              "With --from-bt: the resolution the tree must have, in metres "
                              "(default: the tree's)")
                  ->check(CLI::PositiveNumber);
  auto* margin = cmd->add_option("--margin", opt->margin,
                                 "With --from-bt: the map's margin around V^E, in metres "
                                 "(default 0.6)")
                     ->check(CLI::NonNegativeNumber);
  bounds->needs(from);
  out->needs(from);
  res->needs(from);
  margin->needs(from);
  cmd->add_option("--render", opt->render,
                  "Write a PNG rendered with Embree in the Fig. 6 colours (salient orange, "
                  "inhibited green, normal blue)");
  cmd->add_option("--ply", opt->ply, "Write the occupied voxels as binary PLY (coloured cubes)");
  cmd->add_flag("--points", opt->points, "PLY: one point per voxel instead of cubes");
  auto* view = cmd->add_option("--view", opt->view,
                               "Automatic view direction: azimuth,elevation in degrees "
                               "(default -135,40)")
                   ->expected(2)
                   ->delimiter(',');
  auto* eye = cmd->add_option("--eye", opt->eye, "Camera position x,y,z in metres (world)")
                  ->expected(3)
                  ->delimiter(',');
  auto* target = cmd->add_option("--look-at", opt->look_at, "Point the camera looks at, x,y,z")
                     ->expected(3)
                     ->delimiter(',');
  eye->needs(target);
  target->needs(eye);
  view->excludes(eye);
  cmd->add_option("--size", opt->size, "Image size WIDTHxHEIGHT (default 1280x720)");
  cmd->add_option("--fov", opt->fov_v_deg, "Vertical field of view in degrees (default 50)")
      ->check(CLI::Range(1.0, 160.0));
  cmd->add_option("--threads", opt->threads, "Worker threads (default: all hardware threads)")
      ->check(CLI::Range(1, 1024));
  cmd->callback([opt, &run] { run = [opt] { return run_map(*opt); }; });
}

}  // namespace vsep::cli
