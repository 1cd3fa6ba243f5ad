// vsep map MAPFILE [--render OUT.png] [--ply OUT.ply] [--view AZ,EL | --eye X,Y,Z --look-at X,Y,Z]
//
// Prints what a stored map holds (voxel counts per state, inside V^E and stored, blocks,
// memory) and optionally exports it in the voxel colours of the paper's Fig. 6: a PNG
// rendered with Embree from an automatic oblique view or a chosen viewpoint, and/or a PLY
// (coloured cubes, or points with --points).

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
};

unsigned long long ull(uint64_t v) {
  return static_cast<unsigned long long>(v);
}

void print_counts(const std::string& name, const VoxelGrid& grid) {
  std::array<uint64_t, 5> stored{};
  grid.for_each_known_voxel([&](const VoxelKey&, VoxelState s) { ++stored[static_cast<int>(s)]; });
  const VoxelCounts& in = grid.counts_in_bounds();
  const uint64_t v_e = grid.voxels_in_bounds();
  const uint64_t in_normal = in.occupied - in.salient - in.inhibited;
  const Aabb& b = grid.bounds();
  std::printf("vsep map %s: r = %g m, bounds [%g %g %g] - [%g %g %g] m, %zu blocks, %.1f KiB\n",
              name.c_str(), grid.resolution(), b.min.x(), b.min.y(), b.min.z(), b.max.x(),
              b.max.y(), b.max.z(), grid.num_blocks(),
              static_cast<double>(grid.memory_bytes()) / 1024.0);
  std::printf("  %-19s %12s %12s\n", "state", "in V^E", "stored");
  std::printf("  %-19s %12llu %12s\n", to_string(VoxelState::kUnknown),
              ull(v_e - in.free - in.occupied), "-");
  std::printf("  %-19s %12llu %12llu\n", to_string(VoxelState::kFree), ull(in.free),
              ull(stored[static_cast<int>(VoxelState::kFree)]));
  std::printf("  %-19s %12llu %12llu\n", to_string(VoxelState::kOccupiedNormal), ull(in_normal),
              ull(stored[static_cast<int>(VoxelState::kOccupiedNormal)]));
  std::printf("  %-19s %12llu %12llu\n", to_string(VoxelState::kOccupiedSalient), ull(in.salient),
              ull(stored[static_cast<int>(VoxelState::kOccupiedSalient)]));
  std::printf("  %-19s %12llu %12llu\n", to_string(VoxelState::kOccupiedInhibited),
              ull(in.inhibited), ull(stored[static_cast<int>(VoxelState::kOccupiedInhibited)]));
  std::printf("  explored fraction eps = %.2f %%\n", 100.0 * grid.explored_fraction());
}

int run_map(const MapOptions& opt) {
  const VoxelGrid grid = io::load_map(opt.map);
  print_counts(opt.map, grid);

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
  return 0;
}

}  // namespace

void add_map(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<MapOptions>();
  CLI::App* cmd = app.add_subcommand(
      "map", "Print the voxel counts of a map file; render it (PNG) or export it (PLY)");
  cmd->add_option("map", opt->map, "Map file (.vsepmap)")->required()->check(CLI::ExistingFile);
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
