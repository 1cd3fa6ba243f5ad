// Regenerates the data of the perception label regression (tests/test_perception_regression):
//   data/maps/e_x_start.vsepmap      the map of 20 frames of a flight in e_x (to the painting)
//   data/scans/e_x_flight/           the next kStoredFrames frames (colour, depth, pose, stamp)
//   data/maps/e_x_start.labels.yaml  the IOR clock of the map and the counts after each
//                                    stored frame, replayed from the files as stored
// Usage: gen_perception_regression [DATA_DIR]   (default: the source tree's data/)

#include <cstdio>

#include "support/perception_regression.hpp"
#include "support/sim_frames.hpp"
#include "support/test_paths.hpp"
#include "vsep/io/map_file.hpp"

int main(int argc, char** argv) {
  using namespace vsep;
  constexpr std::size_t kStoredFrames = 6;
  constexpr std::size_t kMapFrames = 20;  // the last frames before the stored ones
  const std::filesystem::path data = argc > 1 ? argv[1] : test::data_path("");
  const test::SimSetup sim = test::load_sim(data / "scenes/e_x.yaml");
  const State4 start = sim.world->start();
  std::vector<State4> path = test::turn_on_the_spot(start);
  path.push_back({Vec3d(3.0, 2.5, 1.2), 0.2});
  path.push_back({Vec3d(3.5, 3.0, 1.2), 0.0});
  const std::vector<CameraFrame> frames = test::fly(sim, start, path);
  if (frames.size() < kStoredFrames + kMapFrames) throw std::runtime_error("flight too short");
  const std::size_t first = frames.size() - kStoredFrames;

  // The start map: the kMapFrames frames before the stored ones (the robot approaching and
  // facing the painting), integrated into an empty map.
  Perception p(test::perception_regression_config(sim.world->bounds()));
  for (std::size_t i = first - kMapFrames; i < first; ++i)
    if (!p.integrate(frames[i]).ok()) throw std::runtime_error("frame rejected");
  io::save_map(p.map(), data / "maps/e_x_start.vsepmap");

  io::ScanDataset d;
  d.resolution_m = p.config().map.resolution_m;
  d.max_range_m = p.config().integration.max_range_m;
  d.depth_scale_m = 0.001;
  d.bounds = sim.world->bounds();
  d.K = frames[first].K;
  std::vector<cv::Mat> depth, colour;
  for (std::size_t i = first; i < frames.size(); ++i) {
    io::ScanRecord r;
    const std::size_t k = i - first;
    char name[32];
    std::snprintf(name, sizeof name, "depth_%03zu.png", k);
    r.depth_file = name;
    std::snprintf(name, sizeof name, "colour_%03zu.png", k);
    r.colour_file = name;
    r.stamp_s = frames[i].stamp_s;
    r.T_W_C = frames[i].T_W_C;
    d.scans.push_back(r);
    depth.push_back(frames[i].depth_m);
    colour.push_back(frames[i].bgr);
  }
  io::save_scan_dataset(data / "scans/e_x_flight", d, depth, colour);

  // Golden counts from the files as stored (depth rounded to depth_scale_m).
  test::LabelGolden g;
  g.clock = p.clock_state();
  const io::ScanDataset stored = io::load_scan_dataset(data / "scans/e_x_flight");
  g.after = test::replay(io::load_map(data / "maps/e_x_start.vsepmap"), g.clock,
                         test::load_frames(stored));
  test::save_label_golden(data / "maps/e_x_start.labels.yaml", g);
  const VoxelCounts& c = p.map().counts_in_bounds();
  std::printf("start map after %zu frames (of %zu): occupied %llu, salient %llu, inhibited %llu\n",
              kMapFrames, frames.size(), static_cast<unsigned long long>(c.occupied),
              static_cast<unsigned long long>(c.salient),
              static_cast<unsigned long long>(c.inhibited));
  for (std::size_t k = 0; k < g.after.size(); ++k)
    std::printf("after stored frame %zu: occupied %llu, salient %llu, inhibited %llu\n", k,
                static_cast<unsigned long long>(g.after[k].occupied),
                static_cast<unsigned long long>(g.after[k].salient),
                static_cast<unsigned long long>(g.after[k].inhibited));
  return 0;
}
