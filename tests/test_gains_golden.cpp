// Regression tests on the fixed maps of data/maps/: stored viewpoints with stored gains
// (<map>.gains.csv, written by gen_gain_maps), and the stored box-room maps against their
// generator. A change that alters any gain, or the maps, fails here; regenerate with
// build/tests/gen_gain_maps (data/README.md) only when the change is intended.

#include <gtest/gtest.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "support/gain_maps.hpp"
#include "support/gain_reference.hpp"
#include "support/test_paths.hpp"
#include "vsep/io/map_file.hpp"

namespace vsep {
namespace {

/// The counts are integers and must match exactly; the saliency gain may move by rounding
/// (libm exp) only.
constexpr double kGoldenSaliencyRelTol = 1e-9;

class GainMaps : public ::testing::TestWithParam<std::filesystem::path> {
 protected:
  void SetUp() override {
    grid_ = std::make_unique<VoxelGrid>(io::load_map(GetParam()));
    config_ = test::table_i_gain_config(grid_->resolution());
  }
  std::string name() const { return GetParam().stem().string(); }
  std::unique_ptr<VoxelGrid> grid_;
  GainConfig config_;
};

TEST_P(GainMaps, GoldenGainsAreUnchanged) {
  std::filesystem::path golden = GetParam();
  golden.replace_extension(".gains.csv");
  if (!std::filesystem::exists(golden)) {
    // A map of the user's own (VSEP_GAIN_TEST_MAP) has no golden values; the repository's
    // maps must have theirs, or this check would pass having checked nothing.
    const char* extra = std::getenv("VSEP_GAIN_TEST_MAP");
    if (extra != nullptr && GetParam() == std::filesystem::path(extra))
      GTEST_SKIP() << "no golden file for the extra map " << golden;
    FAIL() << "no golden file " << golden << " (written by gen_env_maps / gen_gain_maps)";
  }
  const GainEvaluator eval(config_);
  const std::vector<test::GoldenGain> rows = test::load_golden(golden);
  ASSERT_FALSE(rows.empty());
  std::size_t nonzero_expl = 0, nonzero_sal = 0;
  for (const test::GoldenGain& g : rows) {
    EXPECT_EQ(eval.exploration_counts(*grid_, g.xi), g.counts);
    // The goldens are the definition's counts, not only the kernel's of the day.
    EXPECT_EQ(test::reference_exploration_counts(*grid_, config_, g.xi), g.counts);
    EXPECT_EQ(eval.exploration_gain(*grid_, g.xi), g.exploration_gain_m3);
    EXPECT_NEAR(eval.saliency_gain(*grid_, g.xi), g.saliency_gain,
                kGoldenSaliencyRelTol * g.saliency_gain);
    nonzero_expl += g.counts.total() > 0 ? 1 : 0;
    nonzero_sal += g.saliency_gain > 0.0 ? 1 : 0;
  }
  std::printf("%s: %zu golden viewpoints (%zu see voxels, %zu see salient ones)\n", name().c_str(),
              rows.size(), nonzero_expl, nonzero_sal);
}

INSTANTIATE_TEST_SUITE_P(Maps, GainMaps, ::testing::ValuesIn(test::gain_test_map_paths()),
                         [](const auto& param_info) {
                           std::string n = param_info.param.stem().string();
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

// The stored box-room maps are what the generator builds today (depth integration and the
// analytic scene unchanged). Regenerate with gen_gain_maps when a change is intended.
TEST(GainMapFiles, StoredBoxRoomMapsMatchTheGenerator) {
  for (const auto coverage : {test::RoomCoverage::kExplored, test::RoomCoverage::kHalfExplored}) {
    const VoxelGrid built = test::build_box_room_map(0.2, coverage);
    const VoxelGrid stored = io::load_map(test::data_path("maps") / test::map_file_name(coverage));
    EXPECT_TRUE(io::encode_map(built) == io::encode_map(stored)) << test::map_file_name(coverage);
  }
}

}  // namespace
}  // namespace vsep
