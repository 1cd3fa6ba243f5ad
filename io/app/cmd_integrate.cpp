// vsep integrate DATASET_DIR [--out MAP.vsepmap] [--threads N]
//
// Integrates the depth scans of a scan dataset (e.g. data/scans/room) into a voxel map and
// prints what it built: voxel counts per state, the explored fraction, blocks, memory and
// bytes per voxel, time per scan. Optionally saves the map.

#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "commands.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/io/scan_dataset.hpp"
#include "vsep/kernels/depth_integration.hpp"

namespace vsep::cli {
namespace {

struct IntegrateOptions {
  std::string dataset;
  std::string out;
  int threads = 0;  // 0: all hardware threads
};

double pct(uint64_t part, uint64_t whole) {
  return whole == 0 ? 0.0 : 100.0 * static_cast<double>(part) / static_cast<double>(whole);
}

int run_integrate(const IntegrateOptions& opt) {
  using Clock = std::chrono::steady_clock;
  const io::ScanDataset d = io::load_scan_dataset(opt.dataset);
  GridConfig gc;
  gc.resolution_m = d.resolution_m;
  gc.bounds = d.bounds;
  VoxelGrid grid(gc);
  IntegrationConfig ic;
  ic.max_range_m = d.max_range_m;
  const int threads = opt.threads > 0 ? opt.threads : tbb::info::default_concurrency();
  tbb::task_arena arena(threads);

  std::printf(
      "vsep integrate %s: %zu scans of %dx%d, r = %g m, range %g m, bounds [%g %g %g] - [%g %g %g] "
      "m, "
      "%d thread%s\n",
      opt.dataset.c_str(), d.scans.size(), d.K.width, d.K.height, d.resolution_m, d.max_range_m,
      d.bounds.min.x(), d.bounds.min.y(), d.bounds.min.z(), d.bounds.max.x(), d.bounds.max.y(),
      d.bounds.max.z(), threads, threads == 1 ? "" : "s");
  double total_ms = 0.0, min_ms = 1e300, max_ms = 0.0;
  std::size_t rays = 0;
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    const cv::Mat depth = io::load_depth(d, i);
    const auto t0 = Clock::now();
    IntegrationResult res;
    arena.execute([&] { res = integrate_depth(grid, depth, d.K, d.scans[i].T_W_C, ic); });
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (!res.ok()) {
      std::fprintf(stderr, "vsep integrate: scan %zu (%s) rejected: %s: %s\n", i,
                   d.scans[i].depth_file.string().c_str(), to_string(res.status),
                   res.message.c_str());
      return 1;
    }
    total_ms += ms;
    min_ms = std::min(min_ms, ms);
    max_ms = std::max(max_ms, ms);
    rays += res.rays;
    std::printf(
        "  [%zu/%zu] %-14s %7zu rays (%4.1f %% beyond range, %zu no return) %7.2f ms   explored "
        "%5.1f %%\n",
        i + 1, d.scans.size(), d.scans[i].depth_file.string().c_str(), res.rays,
        pct(res.rays_clipped_range, res.rays), res.rays_skipped, ms,
        100.0 * grid.explored_fraction());
    std::fflush(stdout);
  }

  uint64_t by_state[5] = {};
  grid.for_each_known_voxel(
      [&](const VoxelKey&, VoxelState s) { ++by_state[static_cast<int>(s)]; });
  const VoxelCounts& in = grid.counts_in_bounds();
  const uint64_t v_e = grid.voxels_in_bounds();
  const uint64_t allocated = grid.num_blocks() * static_cast<uint64_t>(kBlockVoxels);
  const std::size_t mem = grid.memory_bytes();
  std::printf("map:\n");
  std::printf(
      "  voxels in V^E   %8llu: free %llu, occupied %llu (%s %llu, %s %llu, %s %llu), unknown "
      "%llu\n",
      static_cast<unsigned long long>(v_e), static_cast<unsigned long long>(in.free),
      static_cast<unsigned long long>(in.occupied), to_string(VoxelState::kOccupiedNormal),
      static_cast<unsigned long long>(in.occupied - in.salient - in.inhibited),
      to_string(VoxelState::kOccupiedSalient), static_cast<unsigned long long>(in.salient),
      to_string(VoxelState::kOccupiedInhibited), static_cast<unsigned long long>(in.inhibited),
      static_cast<unsigned long long>(v_e - in.free - in.occupied));
  std::printf("  explored fraction eps = (V_free + V_occ) / V^E = %.2f %%\n",
              100.0 * grid.explored_fraction());
  std::printf(
      "  stored voxels   %8llu known (free %llu, occupied %llu) incl. the %.1f m margin, in %zu "
      "blocks of 8^3\n",
      static_cast<unsigned long long>(by_state[1] + by_state[2] + by_state[3] + by_state[4]),
      static_cast<unsigned long long>(by_state[1]),
      static_cast<unsigned long long>(by_state[2] + by_state[3] + by_state[4]), gc.margin_m,
      grid.num_blocks());
  std::printf(
      "  memory          %8.1f KiB: %.2f bytes per allocated voxel (%zu B per block of %d voxels + "
      "index)\n",
      static_cast<double>(mem) / 1024.0,
      allocated ? static_cast<double>(mem) / static_cast<double>(allocated) : 0.0,
      VoxelGrid::bytes_per_block(), kBlockVoxels);
  std::printf(
      "  time            %8.2f ms per scan (min %.2f, max %.2f), %.1f ms total, %.1f Mrays/s\n",
      total_ms / static_cast<double>(d.scans.size()), min_ms, max_ms, total_ms,
      total_ms > 0 ? static_cast<double>(rays) / (total_ms * 1e3) : 0.0);
  if (!opt.out.empty()) {
    io::save_map(grid, opt.out);
    std::printf("wrote %s (%ju bytes)\n", opt.out.c_str(),
                static_cast<uintmax_t>(std::filesystem::file_size(opt.out)));
  }
  return 0;
}

}  // namespace

void add_integrate(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<IntegrateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "integrate", "Integrate the depth scans of a scan dataset into a voxel map");
  cmd->add_option("dataset", opt->dataset,
                  "Dataset directory with scans.yaml (e.g. data/scans/room)")
      ->required();
  cmd->add_option("--out", opt->out, "Save the map to this .vsepmap file");
  cmd->add_option("--threads", opt->threads, "Worker threads (default: all hardware threads)")
      ->check(CLI::Range(1, 1024));
  cmd->callback([opt, &run] { run = [opt] { return run_integrate(*opt); }; });
}

}  // namespace vsep::cli
