#pragma once
// The perception label regression (tests/test_perception_regression.cpp): a stored map of
// the e_x scene plus a stored camera-frame sequence give stored counts of salient and
// inhibited voxels. Shared by the test and its generator (tools/gen_perception_regression),
// which writes data/maps/e_x_start.vsepmap, data/maps/e_x_start.labels.yaml and
// data/scans/e_x_flight/ (see data/README.md).

#include <filesystem>
#include <vector>

#include "vsep/engine/perception.hpp"
#include "vsep/io/scan_dataset.hpp"

namespace vsep::test {

/// The pipeline configuration of the regression: defaults (Table I, r = 0.2 m, render
/// scale 0.25) except beta = 0.03 per saliency frame, so that salient voxels reach S^IOR
/// within the 26 frames of the regression (the default 0.0008 needs hundreds of frames).
[[nodiscard]] PerceptionConfig perception_regression_config(const Aabb& bounds);

/// Counts after one frame of the sequence (inside V^E, VoxelGrid::counts_in_bounds()).
struct LabelCounts {
  uint64_t occupied = 0;
  uint64_t salient = 0;
  uint64_t inhibited = 0;
  friend bool operator==(const LabelCounts&, const LabelCounts&) = default;
};

/// What the generator stores next to the map.
struct LabelGolden {
  IorClockState clock;             // of the pipeline that built the stored map
  std::vector<LabelCounts> after;  // after each stored frame
};

[[nodiscard]] LabelGolden load_label_golden(const std::filesystem::path& yaml);
void save_label_golden(const std::filesystem::path& yaml, const LabelGolden& g);

/// The frames of a version-2 scan dataset as CameraFrames (colour, depth, K, pose, stamp).
[[nodiscard]] std::vector<CameraFrame> load_frames(const io::ScanDataset& d);

/// Runs the stored frames through a pipeline resumed from the stored map and clock; returns
/// the counts after each frame. Throws if a frame is rejected.
[[nodiscard]] std::vector<LabelCounts> replay(const VoxelGrid& start, const IorClockState& clock,
                                              const std::vector<CameraFrame>& frames);

}  // namespace vsep::test
