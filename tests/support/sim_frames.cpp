#include "support/sim_frames.hpp"

#include <numbers>

#include "vsep/io/scene_file.hpp"

namespace vsep::test {

SimSetup load_sim(const std::filesystem::path& scene_file) {
  SimSetup s;
  s.world = std::make_unique<sim::World>(io::load_scene(scene_file));
  s.camera = std::make_unique<sim::SimCamera>(*s.world, sim::CameraConfig{});
  return s;
}

std::vector<CameraFrame> fly(const SimSetup& sim, const State4& start,
                             const std::vector<State4>& waypoints) {
  sim::SimRobot robot(*sim.camera, start, sim::RobotConfig{});
  std::vector<CameraFrame> frames;
  const auto result = robot.follow(waypoints, [&](const CameraFrame& f) { frames.push_back(f); });
  if (!result.ok()) throw std::runtime_error("fly: invalid waypoint");
  return frames;
}

std::vector<State4> turn_on_the_spot(const State4& s) {
  std::vector<State4> w;
  for (int q = 1; q <= 4; ++q)
    w.push_back({s.position, wrap_angle(s.yaw_rad + q * 0.5 * std::numbers::pi)});
  return w;
}

int object_pixels(const RenderedView& view, uint32_t id, double max_depth_m) {
  int pixels = 0;
  for (int v = 0; v < view.object_ids.rows; ++v)
    for (int u = 0; u < view.object_ids.cols; ++u) {
      const float d = view.depth_m.at<float>(v, u);
      pixels += view.object_ids.at<int32_t>(v, u) == static_cast<int32_t>(id) && d > 0.0f &&
                d <= max_depth_m;
    }
  return pixels;
}

}  // namespace vsep::test
