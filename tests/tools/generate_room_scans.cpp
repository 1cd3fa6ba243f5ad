// Generates the demo scan dataset data/scans/room from the analytic room of
// tests/support/room_scene.cpp: 8 depth images (376 x 240, 16-bit PNG, millimetres,
// 0 = no return) and scans.yaml.
//
//   build/tests/generate_room_scans data/scans/room
//
// The test DemoScans.CommittedDataMatchesTheGenerator regenerates into a temporary
// directory and compares, so the committed files and this program cannot drift apart.

#include <cstdio>
#include <exception>

#include "support/demo_scans.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    const vsep::io::ScanDataset meta = vsep::test::demo_scan_metadata();
    const std::vector<cv::Mat> depth = vsep::test::render_demo_scans(meta);
    vsep::io::save_scan_dataset(argv[1], meta, depth);
    std::printf("wrote %zu scans (%dx%d) to %s\n", depth.size(), meta.K.width, meta.K.height,
                argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "generate_room_scans: %s\n", e.what());
    return 1;
  }
  return 0;
}
