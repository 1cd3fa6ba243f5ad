// BM_SaveLoad: map file encode / decode and save / load of the frozen room map.
//
// Frozen input (do not change): the 8 demo scans of the analytic room (376 x 240, r = 0.2 m,
// 5 m range) rendered exactly and integrated into one map.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "support/room_scene.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/kernels/depth_integration.hpp"

namespace vsep {
namespace {

const VoxelGrid& frozen_map() {
  static const VoxelGrid g = [] {
    const test::BoxScene room = test::demo_room();
    GridConfig c;
    c.resolution_m = 0.2;
    c.bounds = room.bounds;
    VoxelGrid grid(c);
    const PinholeIntrinsics K = test::bench_camera().scaled(0.5);
    for (const Pose& T : test::demo_room_poses())
      (void)integrate_depth(grid, test::render_depth(room, K, T, 20.0), K, T, IntegrationConfig{});
    return grid;
  }();
  return g;
}

void BM_SaveLoad_encode(benchmark::State& state) {
  const VoxelGrid& g = frozen_map();
  std::size_t bytes = 0;
  for (auto _ : state) {
    const auto out = io::encode_map(g);
    bytes += out.size();
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(bytes));
  state.counters["blocks"] = static_cast<double>(g.num_blocks());
}

void BM_SaveLoad_decode(benchmark::State& state) {
  const auto bytes = io::encode_map(frozen_map());
  for (auto _ : state) {
    const VoxelGrid g = io::decode_map(bytes, "bench");
    benchmark::DoNotOptimize(g.num_blocks());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes.size()));
}

void BM_SaveLoad_file(benchmark::State& state) {
  const VoxelGrid& g = frozen_map();
  const auto path = std::filesystem::temp_directory_path() /
                    ("vsep_bench_" + std::to_string(::getpid()) + ".vsepmap");
  for (auto _ : state) {
    io::save_map(g, path);
    const VoxelGrid h = io::load_map(path);
    benchmark::DoNotOptimize(h.num_blocks());
  }
  state.SetBytesProcessed(
      static_cast<int64_t>(state.iterations() * std::filesystem::file_size(path)));
  std::filesystem::remove(path);
}

BENCHMARK(BM_SaveLoad_encode)->Name("BM_SaveLoad/encode")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SaveLoad_decode)->Name("BM_SaveLoad/decode")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SaveLoad_file)->Name("BM_SaveLoad/save_fsync_load")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace vsep
