#include "support/demo_scans.hpp"

#include <cstdio>

#include "support/room_scene.hpp"

namespace vsep::test {

io::ScanDataset demo_scan_metadata() {
  io::ScanDataset d;
  d.resolution_m = 0.2;
  d.max_range_m = 5.0;
  d.depth_scale_m = 0.001;
  d.bounds = demo_room().bounds;
  d.K = bench_camera().scaled(0.5);  // 376 x 240, fx = fy = 230
  const std::vector<Pose> poses = demo_room_poses();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "depth_%03zu.png", i);
    d.scans.push_back({.depth_file = name, .T_W_C = poses[i], .colour_file = {}, .stamp_s = {}});
  }
  return d;
}

std::vector<cv::Mat> render_demo_scans(const io::ScanDataset& meta) {
  constexpr double kMaxDepthM = 20.0;  // the room's diagonal is < 11 m: everything is seen
  const BoxScene room = demo_room();
  std::vector<cv::Mat> depth;
  for (const io::ScanRecord& s : meta.scans)
    depth.push_back(render_depth(room, meta.K, s.T_W_C, kMaxDepthM));
  return depth;
}

}  // namespace vsep::test
