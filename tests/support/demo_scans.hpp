#pragma once
// The demo scan dataset of data/scans/room, as generated from the analytic room.

#include <opencv2/core/mat.hpp>
#include <vector>

#include "vsep/io/scan_dataset.hpp"

namespace vsep::test {

/// Dataset metadata (r = 0.2 m, 5 m range, mm depth, 376 x 240 camera) with file names.
[[nodiscard]] io::ScanDataset demo_scan_metadata();
/// The exact (unquantised) depth images of the demo scans.
[[nodiscard]] std::vector<cv::Mat> render_demo_scans(const io::ScanDataset& meta);

}  // namespace vsep::test
