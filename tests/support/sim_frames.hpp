#pragma once
// Camera frames of a simulated flight through a scene, for tests and benchmarks of the
// perception pipeline, the engine and the planner.

#include <filesystem>
#include <memory>
#include <vector>

#include "vsep/engine/frame.hpp"
#include "vsep/sim/camera.hpp"
#include "vsep/sim/robot.hpp"
#include "vsep/sim/world.hpp"

namespace vsep::test {

/// A loaded scene with its camera (Table I defaults, render scale 0.25).
struct SimSetup {
  std::unique_ptr<sim::World> world;
  std::unique_ptr<sim::SimCamera> camera;
};
[[nodiscard]] SimSetup load_sim(const std::filesystem::path& scene_file);

/// Frames the robot takes flying from `start` through `waypoints` at the default 4 Hz.
[[nodiscard]] std::vector<CameraFrame> fly(const SimSetup& sim, const State4& start,
                                           const std::vector<State4>& waypoints);

/// Pixels of `view` (rendered with object ids) that show object `id` with a depth in
/// (0, max_depth_m]: how much of the object a camera within that range sees.
[[nodiscard]] int object_pixels(const RenderedView& view, uint32_t id, double max_depth_m);

/// Waypoints of a full turn on the spot (four quarter turns), starting at yaw `s.yaw_rad`.
[[nodiscard]] std::vector<State4> turn_on_the_spot(const State4& s);

}  // namespace vsep::test
