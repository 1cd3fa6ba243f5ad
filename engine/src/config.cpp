#include "vsep/engine/config.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace vsep {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument("EngineConfig." + field + ": " + what);
}

bool finite_positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

/// A module validator's message as one of EngineConfig's: its module name ("GridConfig: ",
/// "SaliencyConfig.") dropped and the field it names put under `section`, e.g.
/// "PlannerConfig: exploration.lambda must be >= 0" under "planner" becomes
/// "EngineConfig.planner.exploration.lambda: must be >= 0".
[[noreturn]] void fail_in(const std::string& section, std::string message) {
  // The configs that PlannerConfig nests validate themselves under their own names.
  static constexpr std::pair<const char*, const char*> kNested[] = {
      {"MotionLimits", ".motion"},
      {"TimeBudgetConfig", ".saliency.budget"},
      {"CollisionConfig", ".collision"}};
  const std::size_t colon = message.find(": ");
  const std::size_t space = message.find(' ');
  std::string module;
  if (colon != std::string::npos && colon < space) {
    module = message.substr(0, colon);  // "Module: field ..." or "Module.field: ..."
    message.erase(0, colon + 2);
    if (const std::size_t dot = module.find('.'); dot != std::string::npos) {
      message = module.substr(dot + 1) + ": " + message;
      module.resize(dot);
    }
  } else if (!message.empty() && std::isupper(static_cast<unsigned char>(message[0]))) {
    const std::size_t dot = message.find('.');  // "Module.field ..."
    if (dot != std::string::npos && dot < space) {
      module = message.substr(0, dot);
      message.erase(0, dot + 1);
    }
  }
  std::string section_path = section;
  for (const auto& [name, sub] : kNested)
    if (module == name) section_path += sub;
  const std::size_t end = message.find(' ');
  if (end == std::string::npos) fail(section_path, message);
  std::string field = message.substr(0, end);
  if (!field.empty() && field.back() == ':') field.pop_back();
  const bool is_field = !field.empty() && std::all_of(field.begin(), field.end(), [](char ch) {
    return std::islower(static_cast<unsigned char>(ch)) ||
           std::isdigit(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.';
  });
  if (!is_field) fail(section_path, message);
  fail(section_path + "." + field, message.substr(end + 1));
}

/// Runs a module's own validator for what EngineConfig holds in `section`.
template <class F>
void section(const std::string& name, F&& check) {
  try {
    check();
  } catch (const std::invalid_argument& e) {
    fail_in(name, e.what());
  }
}

/// The quantities held here under their own names (the modules see them renamed or
/// derived, so their validators would name other fields). FoV and pitch keep their names
/// in the planner's CameraModel, so the kernels' validate(CameraModel) checks them.
void check_camera(const CameraSpec& c) {
  if (!c.intrinsics.valid())
    fail("camera.intrinsics", "fx, fy, cx, cy must be finite, fx, fy > 0, width, height > 0");
  if (!finite_positive(c.sensor_range_m)) fail("camera.sensor_range_m", "must be finite and > 0");
  if (!finite_positive(c.planner_range_m)) fail("camera.planner_range_m", "must be finite and > 0");
  if (!finite_positive(c.frame_scale)) fail("camera.frame_scale", "must be finite and > 0");
  section("camera", [&] { validate(planner_camera(c)); });
}

void check_saliency(const SaliencySpec& s) {
  const auto in_255 = [](float v) { return std::isfinite(v) && v >= 0.0f && v <= 255.0f; };
  if (!(std::isfinite(s.gamma) && s.gamma >= 0.0f && s.gamma <= 1.0f))
    fail("saliency.gamma", "must lie in [0, 1]");
  if (!in_255(s.threshold)) fail("saliency.threshold", "must lie in [0, 255]");
  if (!in_255(s.ior_threshold)) fail("saliency.ior_threshold", "must lie in [0, 255]");
  if (!in_255(s.min_pixel_value)) fail("saliency.min_pixel_value", "must lie in [0, 255]");
  if (!(std::isfinite(s.beta) && s.beta >= 0.0)) fail("saliency.beta", "must be finite and >= 0");
  if (s.ior_clock != IorClockUnit::kSaliencyFrames && s.ior_clock != IorClockUnit::kSeconds)
    fail("saliency.ior_clock", "has an unknown value");
  if (s.pixel_stride < 1) fail("saliency.pixel_stride", "must be >= 1");
  if (!(std::isfinite(s.spill_radius_px) && s.spill_radius_px >= 0.0))
    fail("saliency.spill_radius_px", "must be finite and >= 0");
  if (!(std::isfinite(s.spill_depth_ratio) && s.spill_depth_ratio >= 1.0))
    fail("saliency.spill_depth_ratio", "must be finite and >= 1");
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
  if (c.depth.pixel_stride < 1) fail("depth.pixel_stride", "must be >= 1");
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
  p.saliency_mapping.spill_radius_px = c.saliency.spill_radius_px;
  p.saliency_mapping.spill_depth_ratio = c.saliency.spill_depth_ratio;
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

/// Every check. Without `with_bounds` the map is checked with bounds of its own (a box of
/// 16 voxels a side at the origin), so that all but the bounds' own checks still run.
ModuleConfigs checked(const EngineConfig& c, bool with_bounds) {
  check_camera(c.camera);
  check_saliency(c.saliency);
  check_cross(c);
  ModuleConfigs m = assemble(c);
  GridConfig map = c.map;
  if (!with_bounds) map.bounds = {Vec3d::Zero(), Vec3d::Constant(16.0 * c.map.resolution_m)};
  section("map", [&] { validate(map); });
  section("saliency.model", [&] { validate(c.saliency.model); });
  section("gains", [&] { validate(m.gains); });
  section("planner", [&] { validate(c.planner); });
  return m;  // each module validates its part again when it is constructed
}

}  // namespace

SaliencyConfig default_saliency_model() {
  SaliencyConfig c;
  c.min_conspicuity = kDefaultMinConspicuity;
  return c;
}

PlannerConfig default_planner() {
  PlannerConfig c;
  c.gaze.enabled = true;
  return c;
}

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
