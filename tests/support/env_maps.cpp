#include "support/env_maps.hpp"

#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "support/sim_frames.hpp"
#include "support/test_paths.hpp"

namespace vsep::test {

namespace {

constexpr double kPi = std::numbers::pi;

}  // namespace

std::string env_map_name(EnvMap m) {
  return m == EnvMap::kArenaHalf ? "arena_half" : "machine_shop_half";
}

std::filesystem::path env_scene_path(EnvMap m) {
  return data_path(m == EnvMap::kArenaHalf ? "scenes/arena.yaml" : "scenes/machine_shop.yaml");
}

std::filesystem::path env_map_path(EnvMap m) {
  return data_path("maps") / (env_map_name(m) + ".vsepmap");
}

std::vector<State4> env_flight(EnvMap m) {
  // Both flights start with a full turn on the spot at the scene's start (the released
  // system's initialisation), then explore the west part of the scene only.
  if (m == EnvMap::kArenaHalf) {
    // Arena, start (1.2, 1.5, 1.0): the west room behind the vertical wall (x < 3.6), then
    // through the 2.5 m gap at the north wall, looking east and south into the middle.
    const State4 start{Vec3d(1.2, 1.5, 1.0), 0.0};
    std::vector<State4> w = turn_on_the_spot(start);
    w.push_back({Vec3d(2.0, 4.6, 1.0), 0.5 * kPi});
    w.push_back({Vec3d(2.0, 4.6, 1.0), 0.0});
    w.push_back({Vec3d(4.6, 4.6, 1.0), 0.0});
    w.push_back({Vec3d(4.6, 4.6, 1.0), -0.5 * kPi});
    return w;
  }
  // Machine shop, start (1.0, 2.0, 0.75): along the aisle to x = 5, looking at both sides.
  const State4 start{Vec3d(1.0, 2.0, 0.75), 0.0};
  std::vector<State4> w = turn_on_the_spot(start);
  w.push_back({Vec3d(4.5, 2.0, 0.75), 0.0});
  w.push_back({Vec3d(4.5, 2.0, 0.75), 0.5 * kPi});
  w.push_back({Vec3d(4.5, 2.0, 0.75), -0.5 * kPi});
  w.push_back({Vec3d(4.5, 2.0, 0.75), 0.0});
  return w;
}

State4 env_flight_end(EnvMap m) {
  return env_flight(m).back();
}

PerceptionConfig env_perception_config(const Aabb& bounds) {
  PerceptionConfig c;
  c.map.bounds = bounds;
  c.map.resolution_m = 0.2;
  return c;
}

VoxelGrid build_env_map(EnvMap m, std::size_t* frames_out, double* duration_s) {
  const SimSetup sim = load_sim(env_scene_path(m));
  Perception perception(env_perception_config(sim.world->bounds()));
  const std::vector<CameraFrame> frames = fly(sim, sim.world->start(), env_flight(m));
  for (const CameraFrame& f : frames) {
    const FrameResult r = perception.integrate(f);
    if (!r.ok()) throw std::runtime_error("build_env_map: frame rejected: " + r.message);
  }
  if (frames_out != nullptr) *frames_out = frames.size();
  if (duration_s != nullptr) *duration_s = frames.empty() ? 0.0 : frames.back().stamp_s;
  return perception.map();
}

PlannerConfig env_planner_config(PlannerMode mode, bool gaze) {
  PlannerConfig c;  // Table I defaults
  c.mode = mode;
  c.seed = 7;
  c.gaze.enabled = gaze;
  return c;
}

std::filesystem::path env_plan_path(EnvMap m, PlannerMode mode, bool gaze) {
  const std::string planner = mode == PlannerMode::kVsep ? (gaze ? "vsep_gaze" : "vsep") : "nbvp";
  return data_path("maps") / (env_map_name(m) + ".plan_" + planner + ".csv");
}

void save_path_csv(const std::filesystem::path& path, const std::vector<State4>& waypoints) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("save_path_csv: cannot write " + path.string());
  out << "# x_m,y_m,z_m,yaw_rad (written by gen_env_maps)\n";
  char line[160];
  for (const State4& s : waypoints) {
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g\n", s.position.x(), s.position.y(),
                  s.position.z(), s.yaw_rad);
    out << line;
  }
}

std::vector<State4> load_path_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("load_path_csv: cannot read " + path.string());
  std::vector<State4> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    double v[4];
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3]) != 4)
      throw std::runtime_error(path.string() + ":" + std::to_string(line_no) +
                               ": expected x,y,z,yaw");
    out.push_back({Vec3d(v[0], v[1], v[2]), v[3]});
  }
  return out;
}

}  // namespace vsep::test
