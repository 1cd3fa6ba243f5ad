// gen_gain_maps: writes the fixed maps of the gain tests and their golden gains.
//
//   build/tests/gen_gain_maps [OUT_DIR]      (default: <source>/data/maps)
//
// For each coverage (explored, half-explored) of the analytic box room (gain_maps.hpp) at
// r = 0.2 m: <map>.vsepmap, and <map>.gains.csv with 16 free viewpoints, the visible-voxel
// counts, and the exploration and saliency gains GainEvaluator computes there with the Table I
// configuration. Rerun it (and commit the result) only when a change to the gains is intended.

#include <filesystem>
#include <iostream>

#include "support/gain_maps.hpp"
#include "support/test_paths.hpp"
#include "vsep/io/map_file.hpp"

namespace {

constexpr double kResolutionM = 0.2;
constexpr std::size_t kGoldenViewpoints = 16;
constexpr uint64_t kGoldenSeed = 20180521;  // ICRA 2018

}  // namespace

int main(int argc, char** argv) {
  using namespace vsep;
  const std::filesystem::path out =
      argc > 1 ? std::filesystem::path(argv[1]) : test::data_path("maps");
  std::filesystem::create_directories(out);
  const GainEvaluator evaluator(test::table_i_gain_config(kResolutionM));
  for (const auto coverage : {test::RoomCoverage::kExplored, test::RoomCoverage::kHalfExplored}) {
    const VoxelGrid grid = test::build_box_room_map(kResolutionM, coverage);
    const std::filesystem::path map_path = out / test::map_file_name(coverage);
    io::save_map(grid, map_path);
    const std::vector<test::GoldenGain> rows =
        test::golden_gains(grid, evaluator, kGoldenViewpoints, kGoldenSeed);
    std::filesystem::path golden = map_path;
    golden.replace_extension(".gains.csv");
    test::save_golden(golden, rows);
    std::cout << map_path.string() << ": " << grid.num_blocks() << " blocks, explored "
              << 100.0 * grid.explored_fraction() << " %, " << grid.salient_voxels().size()
              << " salient voxels\n"
              << golden.string() << ": " << rows.size() << " viewpoints\n";
  }
  return 0;
}
