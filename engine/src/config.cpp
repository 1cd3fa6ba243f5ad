#include "vsep/engine/config.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vsep {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument("EngineConfig." + field + ": " + what);
}

bool finite_positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

/// Runs a module's own validator; its message is prefixed with the EngineConfig section it
/// checked, so that every message starts with an EngineConfig field.
template <class F>
void section(const char* name, F&& check) {
  try {
    check();
  } catch (const std::invalid_argument& e) {
    fail(name, e.what());
  }
}

/// The checks of quantities that exist only here (the modules' validators see them derived).
void check_camera(const CameraSpec& c) {
  if (!c.intrinsics.valid())
    fail("camera.intrinsics", "fx, fy, cx, cy must be finite, fx, fy > 0, width, height > 0");
  section("camera", [&] { validate(planner_camera(c), "CameraModel"); });
  if (!finite_positive(c.sensor_range_m)) fail("camera.sensor_range_m", "must be finite and > 0");
  if (!finite_positive(c.frame_scale)) fail("camera.frame_scale", "must be finite and > 0");
}

void check_cross(const EngineConfig& c) {
  const double r = c.map.resolution_m;
  if (!finite_positive(r)) fail("map.resolution_m", "must be finite and > 0");
  if (r >= 0.5 * c.camera.planner_range_m)
    fail("map.resolution_m", "must be < camera.planner_range_m / 2");
  if (c.camera.planner_range_m / r > 256.0)
    fail("camera.planner_range_m",
         "camera.planner_range_m / map.resolution_m must be <= 256 (the gain kernels' scratch)");
  if (!std::isfinite(c.depth.min_range_m) || c.depth.min_range_m < 0.0 ||
      c.depth.min_range_m >= c.camera.sensor_range_m)
    fail("depth.min_range_m", "must be finite, >= 0 and < camera.sensor_range_m");
  if (c.threads < 0) fail("threads", "must be >= 0");
  if (c.mission_start_s && !std::isfinite(*c.mission_start_s))
    fail("mission_start_s", "must be finite");
}

ModuleConfigs assemble(const EngineConfig& c) {
  ModuleConfigs m;
  PerceptionConfig& p = m.perception;
  p.map = c.map;
  p.integration.max_range_m = c.camera.sensor_range_m;
  p.integration.min_range_m = c.depth.min_range_m;
  p.integration.pixel_stride = c.depth.pixel_stride;
  p.saliency = c.saliency.model;
  p.saliency_mapping.gamma = c.saliency.gamma;
  p.saliency_mapping.s_thres = c.saliency.threshold;
  p.saliency_mapping.s_ior = c.saliency.ior_threshold;
  p.saliency_mapping.beta = c.saliency.beta;
  p.saliency_mapping.clock_unit = c.saliency.ior_clock;
  p.saliency_mapping.full_res_pixel_stride = c.saliency.pixel_stride;
  p.saliency_mapping.min_pixel_value = c.saliency.min_pixel_value;
  p.saliency_mapping.sticky_salient = c.saliency.sticky_labels;
  p.saliency_mapping.max_range_m = c.camera.sensor_range_m;
  p.scene = c.scene;
  p.render_scale = c.camera.frame_scale;

  GainConfig& g = m.gains;
  g.camera = planner_camera(c.camera);
  g.resolution_m = c.map.resolution_m;
  g.weights = c.gains.weights;
  g.exploration_kernel = c.gains.exploration_kernel;
  g.tau = c.gains.tau;
  g.fx = c.camera.intrinsics.fx;
  g.fy = c.camera.intrinsics.fy;

  m.planner = c.planner;
  return m;
}

/// Every check; the map's own checks (bounds included) only when `with_map`.
ModuleConfigs checked(const EngineConfig& c, bool with_map) {
  check_camera(c.camera);
  check_cross(c);
  ModuleConfigs m = assemble(c);
  if (with_map) section("map", [&] { validate(c.map); });
  section("depth", [&] {
    if (c.depth.pixel_stride < 1) throw std::invalid_argument("pixel_stride must be >= 1");
  });
  section("saliency", [&] {
    validate(m.perception.saliency);
    validate(m.perception.saliency_mapping);
  });
  section("scene", [&] { validate(c.scene); });
  section("gains", [&] { validate(m.gains); });
  section("planner", [&] { validate(c.planner); });
  if (with_map) section("(derived perception)", [&] { validate(m.perception); });
  return m;
}

}  // namespace

PinholeIntrinsics table_one_intrinsics() {
  PinholeIntrinsics K;
  K.fx = 704.58;
  K.fy = 705.71;
  K.width = 1280;
  K.height = 720;
  K.cx = (K.width - 1) / 2.0;  // pixel centres at integers: the image centre is at 639.5
  K.cy = (K.height - 1) / 2.0;
  return K;
}

CameraModel planner_camera(const CameraSpec& c) {
  CameraModel m;
  m.fov_vertical_rad = c.fov_vertical_rad;
  m.fov_horizontal_rad = c.fov_horizontal_rad;
  m.pitch_down_rad = c.pitch_down_rad;
  m.max_range_m = c.planner_range_m;
  return m;
}

ModuleConfigs derive(const EngineConfig& c) {
  return checked(c, true);
}

void validate(const EngineConfig& c) {
  (void)checked(c, true);
}

void validate_parameters(const EngineConfig& c) {
  (void)checked(c, false);
}

}  // namespace vsep
