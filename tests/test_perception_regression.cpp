// Label regression: the stored map data/maps/e_x_start.vsepmap plus the stored frame
// sequence data/scans/e_x_flight, run through the perception pipeline resumed with the
// stored IOR clock, give the stored counts of occupied, salient and inhibited voxels after
// every frame (data/maps/e_x_start.labels.yaml). A change here means the labels changed:
// if intended, regenerate with gen_perception_regression (data/README.md) and commit.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cstdio>

#include "support/perception_regression.hpp"
#include "support/test_paths.hpp"
#include "vsep/io/map_file.hpp"

namespace vsep {
namespace {

TEST(PerceptionRegression, StoredMapAndFramesGiveTheStoredLabelCounts) {
  const VoxelGrid start = io::load_map(test::data_path("maps/e_x_start.vsepmap"));
  const test::LabelGolden golden =
      test::load_label_golden(test::data_path("maps/e_x_start.labels.yaml"));
  const std::vector<CameraFrame> frames =
      test::load_frames(io::load_scan_dataset(test::data_path("scans/e_x_flight")));
  ASSERT_EQ(frames.size(), golden.after.size());

  // The data exercises what it is meant to: salient voxels at the start, and inhibitions
  // during the sequence.
  const VoxelCounts& s = start.counts_in_bounds();
  EXPECT_GT(s.salient, 0u);
  EXPECT_GT(golden.after.back().inhibited, s.inhibited);

  for (const int threads : {1, 2}) {
    std::vector<test::LabelCounts> got;
    tbb::task_arena(threads).execute([&] { got = test::replay(start, golden.clock, frames); });
    ASSERT_EQ(got.size(), golden.after.size());
    for (std::size_t k = 0; k < got.size(); ++k) {
      std::printf(
          "threads %d, frame %zu: occupied %llu (stored %llu), salient %llu (%llu), "
          "inhibited %llu (%llu)\n",
          threads, k, static_cast<unsigned long long>(got[k].occupied),
          static_cast<unsigned long long>(golden.after[k].occupied),
          static_cast<unsigned long long>(got[k].salient),
          static_cast<unsigned long long>(golden.after[k].salient),
          static_cast<unsigned long long>(got[k].inhibited),
          static_cast<unsigned long long>(golden.after[k].inhibited));
      EXPECT_EQ(got[k], golden.after[k]) << "frame " << k << ", " << threads << " threads";
    }
  }
}

}  // namespace
}  // namespace vsep
