#include "vsep/io/mission_config.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <numbers>
#include <sstream>

#include "vsep/io/atomic_file.hpp"
#include "yaml_reader.hpp"

namespace vsep::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

class Reader : public detail::YamlReader<ConfigFileError> {
 public:
  using YamlReader::YamlReader;

  /// Calls `f(node, path)` when `key` is present in `map`.
  template <class F>
  void opt(const YAML::Node& map, const std::string& path, const char* key, F&& f) const {
    if (const YAML::Node n = map[key]) {
      const std::string at = sub(path, key);
      f(n, at);
    }
  }
  double fraction(const YAML::Node& n, const std::string& path) const {
    const double v = number(n, path);
    if (v < 0.0 || v > 1.0) fail(n, path, "must be in [0, 1] (got " + n.Scalar() + ")");
    return v;
  }
  double non_negative(const YAML::Node& n, const std::string& path) const {
    const double v = number(n, path);
    if (v < 0.0) fail(n, path, "must be >= 0 (got " + n.Scalar() + ")");
    return v;
  }

  void mission(const YAML::Node& n, const std::string& p, MissionConfig& c) const {
    expect_map(n, p,
               {"endurance_s", "frame_rate_hz", "initial_turn", "stall_hover_s", "max_stalls"});
    opt(n, p, "endurance_s",
        [&](const auto& v, const auto& q) { c.engine.planner.endurance_s = positive(v, q); });
    opt(n, p, "frame_rate_hz",
        [&](const auto& v, const auto& q) { c.frame_rate_hz = positive(v, q); });
    opt(n, p, "initial_turn",
        [&](const auto& v, const auto& q) { c.initial_turn = boolean(v, q); });
    opt(n, p, "stall_hover_s",
        [&](const auto& v, const auto& q) { c.stall_hover_s = positive(v, q); });
    opt(n, p, "max_stalls",
        [&](const auto& v, const auto& q) { c.max_stalls = integer(v, q, 1, 1000000); });
  }

  void camera(const YAML::Node& n, const std::string& p, MissionConfig& c) const {
    expect_map(n, p,
               {"width", "height", "fx", "fy", "cx", "cy", "render_scale", "pitch_down_deg",
                "fov_deg", "sensor_range_m", "planner_range_m"});
    PinholeIntrinsics& K = c.engine.camera.intrinsics;
    opt(n, p, "width", [&](const auto& v, const auto& q) { K.width = integer(v, q, 1, 16384); });
    opt(n, p, "height", [&](const auto& v, const auto& q) { K.height = integer(v, q, 1, 16384); });
    opt(n, p, "fx", [&](const auto& v, const auto& q) { K.fx = positive(v, q); });
    opt(n, p, "fy", [&](const auto& v, const auto& q) { K.fy = positive(v, q); });
    opt(n, p, "cx", [&](const auto& v, const auto& q) { K.cx = number(v, q); });
    opt(n, p, "cy", [&](const auto& v, const auto& q) { K.cy = number(v, q); });
    opt(n, p, "render_scale", [&](const auto& v, const auto& q) {
      const double s = positive(v, q);
      if (s > 1.0) fail(v, q, "must be in (0, 1] (got " + v.Scalar() + ")");
      c.engine.camera.frame_scale = s;
    });
    opt(n, p, "pitch_down_deg", [&](const auto& v, const auto& q) {
      const double d = number(v, q);
      if (d < -90.0 || d > 90.0) fail(v, q, "must be in [-90, 90] (got " + v.Scalar() + ")");
      c.engine.camera.pitch_down_rad = d * kDeg;
    });
    opt(n, p, "fov_deg", [&](const auto& v, const auto& q) {
      const auto f = numbers(v, q, 2);
      for (double a : f)
        if (!(a > 0.0 && a <= 170.0)) fail(v, q, "angles must be in (0, 170]");
      c.engine.camera.fov_vertical_rad = f[0] * kDeg;
      c.engine.camera.fov_horizontal_rad = f[1] * kDeg;
    });
    opt(n, p, "sensor_range_m",
        [&](const auto& v, const auto& q) { c.engine.camera.sensor_range_m = positive(v, q); });
    opt(n, p, "planner_range_m",
        [&](const auto& v, const auto& q) { c.engine.camera.planner_range_m = positive(v, q); });
  }

  void map(const YAML::Node& n, const std::string& p, MissionConfig& c) const {
    expect_map(n, p,
               {"resolution_m", "margin_m", "prob_hit", "prob_miss", "clamp_min", "clamp_max",
                "occupied_threshold"});
    GridConfig& g = c.engine.map;
    opt(n, p, "resolution_m",
        [&](const auto& v, const auto& q) { g.resolution_m = positive(v, q); });
    opt(n, p, "margin_m", [&](const auto& v, const auto& q) { g.margin_m = non_negative(v, q); });
    auto prob = [&](float& out) {
      return [&](const auto& v, const auto& q) {
        const double x = number(v, q);
        if (!(x > 0.0 && x < 1.0)) fail(v, q, "a probability in (0, 1) (got " + v.Scalar() + ")");
        out = static_cast<float>(x);
      };
    };
    opt(n, p, "prob_hit", prob(g.occupancy.prob_hit));
    opt(n, p, "prob_miss", prob(g.occupancy.prob_miss));
    opt(n, p, "clamp_min", prob(g.occupancy.clamp_min));
    opt(n, p, "clamp_max", prob(g.occupancy.clamp_max));
    opt(n, p, "occupied_threshold", prob(g.occupancy.occupied_threshold));
  }

  void saliency(const YAML::Node& n, const std::string& p, MissionConfig& c) const {
    expect_map(n, p,
               {"gamma", "threshold", "ior_threshold", "beta", "ior_clock", "pixel_stride",
                "min_pixel_value", "sticky_labels", "processing_scale", "keep_top_fraction",
                "min_peak_over_median", "min_conspicuity", "spill_radius_px", "spill_depth_ratio",
                "source"});
    SaliencySpec& m = c.engine.saliency;
    opt(n, p, "gamma",
        [&](const auto& v, const auto& q) { m.gamma = static_cast<float>(fraction(v, q)); });
    auto value255 = [&](float& out) {
      return [&](const auto& v, const auto& q) {
        const double x = number(v, q);
        if (x < 0.0 || x > 255.0) fail(v, q, "must be in [0, 255] (got " + v.Scalar() + ")");
        out = static_cast<float>(x);
      };
    };
    opt(n, p, "threshold", value255(m.threshold));
    opt(n, p, "min_pixel_value", value255(m.min_pixel_value));
    opt(n, p, "sticky_labels",
        [&](const auto& v, const auto& q) { m.sticky_labels = boolean(v, q); });
    opt(n, p, "ior_threshold", value255(m.ior_threshold));
    opt(n, p, "beta", [&](const auto& v, const auto& q) { m.beta = non_negative(v, q); });
    opt(n, p, "ior_clock", [&](const auto& v, const auto& q) {
      const std::string s = string(v, q);
      if (s == "saliency_frames")
        m.ior_clock = IorClockUnit::kSaliencyFrames;
      else if (s == "seconds")
        m.ior_clock = IorClockUnit::kSeconds;
      else
        fail(v, q, "expected saliency_frames or seconds (got '" + s + "')");
    });
    opt(n, p, "pixel_stride",
        [&](const auto& v, const auto& q) { m.pixel_stride = integer(v, q, 1, 1024); });
    opt(n, p, "processing_scale", [&](const auto& v, const auto& q) {
      const double s = positive(v, q);
      if (s > 1.0) fail(v, q, "must be in (0, 1] (got " + v.Scalar() + ")");
      m.model.processing_scale = s;
    });
    opt(n, p, "min_peak_over_median",
        [&](const auto& v, const auto& q) { m.model.min_peak_over_median = non_negative(v, q); });
    opt(n, p, "min_conspicuity",
        [&](const auto& v, const auto& q) { m.model.min_conspicuity = non_negative(v, q); });
    opt(n, p, "spill_radius_px",
        [&](const auto& v, const auto& q) { m.spill_radius_px = non_negative(v, q); });
    opt(n, p, "spill_depth_ratio", [&](const auto& v, const auto& q) {
      const double r = number(v, q);
      if (!(r >= 1.0)) fail(v, q, "must be >= 1 (got " + v.Scalar() + ")");
      m.spill_depth_ratio = r;
    });
    opt(n, p, "keep_top_fraction",
        [&](const auto& v, const auto& q) { m.model.keep_top_fraction = fraction(v, q); });
    opt(n, p, "source", [&](const auto& v, const auto& q) {
      const std::string s = string(v, q);
      if (s == "model")
        c.saliency_source = sim::SaliencySource::kModel;
      else if (s == "scene_labels")
        c.saliency_source = sim::SaliencySource::kSceneLabels;
      else
        fail(v, q, "expected model or scene_labels (got '" + s + "')");
    });
  }

  void gains(const YAML::Node& n, const std::string& p, MissionConfig& c) const {
    expect_map(n, p, {"tau", "weights", "exploration_kernel"});
    opt(n, p, "tau", [&](const auto& v, const auto& q) { c.engine.gains.tau = positive(v, q); });
    opt(n, p, "exploration_kernel", [&](const auto& v, const auto& q) {
      const std::string s = string(v, q);
      if (s == "scan")
        c.engine.gains.exploration_kernel = ExplorationKernel::kShadowScan;
      else if (s == "rays")
        c.engine.gains.exploration_kernel = ExplorationKernel::kRays;
      else
        fail(v, q, "expected scan or rays (got '" + s + "')");
    });
    opt(n, p, "weights", [&](const auto& v, const auto& q) {
      const auto w = numbers(v, q, 3);
      c.engine.gains.weights = {w[0], w[1], w[2]};
    });
  }

  void planner(const YAML::Node& n, const std::string& p, MissionConfig& c) const {
    expect_map(n, p,
               {"velocity_m_s", "yaw_rate_deg_s", "collision_box_m", "exploration", "saliency",
                "saliency_driven", "gaze"});
    PlannerConfig& pc = c.engine.planner;
    opt(n, p, "velocity_m_s",
        [&](const auto& v, const auto& q) { pc.motion.v_t_m_s = positive(v, q); });
    opt(n, p, "yaw_rate_deg_s", [&](const auto& v, const auto& q) {
      pc.motion.yaw_rate_max_rad_s = positive(v, q) * kDeg;
    });
    opt(n, p, "collision_box_m", [&](const auto& v, const auto& q) {
      const Vec3d b = vec3(v, q);
      if ((b.array() <= 0.0).any()) fail(v, q, "sizes must be > 0");
      pc.collision.box_size_m = b;
    });
    opt(n, p, "exploration", [&](const auto& e, const auto& q) {
      expect_map(
          e, q,
          {"n_min", "n_max", "edge_length_m", "lambda", "min_gain_voxels", "goal_yaw_candidates"});
      ExplorationLayerConfig& x = pc.exploration;
      opt(e, q, "n_min",
          [&](const auto& v, const auto& r) { x.n_min = integer(v, r, 1, 1000000); });
      opt(e, q, "n_max",
          [&](const auto& v, const auto& r) { x.n_max = integer(v, r, 1, 1000000); });
      opt(e, q, "edge_length_m",
          [&](const auto& v, const auto& r) { x.edge_length_m = positive(v, r); });
      opt(e, q, "lambda", [&](const auto& v, const auto& r) { x.lambda = non_negative(v, r); });
      opt(e, q, "min_gain_voxels",
          [&](const auto& v, const auto& r) { x.min_gain_voxels = non_negative(v, r); });
      opt(e, q, "goal_yaw_candidates",
          [&](const auto& v, const auto& r) { x.goal_yaw_candidates = integer(v, r, 1, 360); });
    });
    opt(n, p, "saliency", [&](const auto& s, const auto& q) {
      expect_map(s, q,
                 {"n_max", "n_hard_max", "local_set_radius_m", "min_edge_length_m",
                  "gain_sample_period_s", "yaw_candidates", "budget"});
      SaliencyLayerConfig& x = pc.saliency;
      opt(s, q, "n_max",
          [&](const auto& v, const auto& r) { x.n_max = integer(v, r, 1, 1000000); });
      opt(s, q, "n_hard_max",
          [&](const auto& v, const auto& r) { x.n_hard_max = integer(v, r, 1, 1000000); });
      opt(s, q, "local_set_radius_m",
          [&](const auto& v, const auto& r) { x.local_set_radius_m = positive(v, r); });
      opt(s, q, "min_edge_length_m",
          [&](const auto& v, const auto& r) { x.min_edge_length_m = positive(v, r); });
      opt(s, q, "gain_sample_period_s",
          [&](const auto& v, const auto& r) { x.gain_sample_period_s = non_negative(v, r); });
      opt(s, q, "yaw_candidates",
          [&](const auto& v, const auto& r) { x.yaw_candidates = integer(v, r, 1, 360); });
      opt(s, q, "budget", [&](const auto& b, const auto& r) {
        expect_map(b, r, {"mode", "nu", "zeta_max", "fixed_ratio"});
        TimeBudgetConfig& t = x.budget;
        opt(b, r, "mode", [&](const auto& v, const auto& w) {
          const std::string m = string(v, w);
          if (m == "adaptive")
            t.mode = TimeBudgetConfig::Mode::kAdaptive;
          else if (m == "fixed_ratio")
            t.mode = TimeBudgetConfig::Mode::kFixedRatio;
          else
            fail(v, w, "expected adaptive or fixed_ratio (got '" + m + "')");
        });
        opt(b, r, "nu", [&](const auto& v, const auto& w) { t.nu = integer(v, w, 1, 1000); });
        opt(b, r, "zeta_max", [&](const auto& v, const auto& w) { t.zeta_max = positive(v, w); });
        opt(b, r, "fixed_ratio",
            [&](const auto& v, const auto& w) { t.fixed_ratio = positive(v, w); });
      });
    });
    opt(n, p, "gaze", [&](const auto& s, const auto& q) {
      expect_map(s, q, {"enabled", "period_s", "steps_per_period", "min_exploration_ratio"});
      GazeConfig& x = pc.gaze;
      opt(s, q, "enabled", [&](const auto& v, const auto& r) { x.enabled = boolean(v, r); });
      opt(s, q, "period_s", [&](const auto& v, const auto& r) {
        const double period = positive(v, r);
        if (period < 0.05 || period > 60.0)
          fail(v, r, "must be in [0.05, 60] (got " + v.Scalar() + ")");
        x.period_s = period;
      });
      opt(s, q, "steps_per_period",
          [&](const auto& v, const auto& r) { x.steps_per_period = integer(v, r, 1, 16); });
      opt(s, q, "min_exploration_ratio", [&](const auto& v, const auto& r) {
        const double ratio = number(v, r);
        if (!(ratio >= 0.0 && ratio <= 1.0))
          fail(v, r, "must be in [0, 1] (got " + v.Scalar() + ")");
        x.min_exploration_ratio = ratio;
      });
    });
    opt(n, p, "saliency_driven", [&](const auto& s, const auto& q) {
      expect_map(s, q, {"start_explored_fraction", "n_max", "edge_length_m", "yaw_candidates"});
      SaliencyDrivenConfig& x = pc.saliency_driven;
      opt(s, q, "start_explored_fraction",
          [&](const auto& v, const auto& r) { x.start_explored_fraction = fraction(v, r); });
      opt(s, q, "n_max",
          [&](const auto& v, const auto& r) { x.n_max = integer(v, r, 1, 1000000); });
      opt(s, q, "edge_length_m",
          [&](const auto& v, const auto& r) { x.edge_length_m = positive(v, r); });
      opt(s, q, "yaw_candidates",
          [&](const auto& v, const auto& r) { x.yaw_candidates = integer(v, r, 1, 360); });
    });
  }
};

/// `root` (a whole config document) over `base`; errors name `source`.
MissionConfig read(const YAML::Node& root, const std::filesystem::path& source,
                   const MissionConfig& base, bool with_marks) {
  const Reader r(source, with_marks);
  MissionConfig c = base;
  if (root.IsNull()) return c;
  r.expect_map(root, "", {"mission", "camera", "map", "saliency", "gains", "planner"});
  r.opt(root, "", "mission", [&](const auto& n, const auto& p) { r.mission(n, p, c); });
  r.opt(root, "", "camera", [&](const auto& n, const auto& p) { r.camera(n, p, c); });
  r.opt(root, "", "map", [&](const auto& n, const auto& p) { r.map(n, p, c); });
  r.opt(root, "", "saliency", [&](const auto& n, const auto& p) { r.saliency(n, p, c); });
  r.opt(root, "", "gains", [&](const auto& n, const auto& p) { r.gains(n, p, c); });
  r.opt(root, "", "planner", [&](const auto& n, const auto& p) { r.planner(n, p, c); });
  try {  // the scene supplies the bounds, so they are checked when a mission starts
    validate(c);
    validate_parameters(c.engine);
  } catch (const std::invalid_argument& e) {
    throw ConfigFileError(source.string() + ": inconsistent configuration: " + e.what());
  }
  return c;
}

}  // namespace

MissionConfig load_mission_config(const std::filesystem::path& file, const MissionConfig& base) {
  const std::string text = read_whole_file_as<ConfigFileError>(file, " (the config file)");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigFileError(file.string() + ":" + std::to_string(e.mark.line + 1) + ":" +
                          std::to_string(e.mark.column + 1) + ": not valid YAML: " + e.msg);
  }
  return read(root, file, base, true);
}

MissionConfig parse_mission_config(const std::string& text, const std::string& source,
                                   const MissionConfig& base) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigFileError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                          std::to_string(e.mark.column + 1) + ": not valid YAML: " + e.msg);
  }
  return read(root, source, base, true);
}

MissionConfig load_mission_configs(const std::vector<std::string>& files,
                                   const std::vector<std::string>& sets,
                                   const MissionConfig& base) {
  MissionConfig c = base;
  for (const std::string& f : files)
    c = load_mission_config(f, c);
  return apply_overrides(c, sets);
}

MissionConfig apply_overrides(const MissionConfig& base, const std::vector<std::string>& sets) {
  if (sets.empty()) return base;
  // One document from all of them, read as a file would be: the checks are the same, and
  // values that are only consistent together (clamp_min with prob_miss) can be set together.
  YAML::Node root(YAML::NodeType::Map);
  for (const std::string& set : sets) {
    const auto bad = [&](const std::string& what) {
      throw ConfigFileError("--set '" + set + "': " + what);
    };
    const std::size_t eq = set.find('=');
    if (eq == std::string::npos || eq == 0) bad("expected key.path=value");
    std::vector<std::string> keys;
    for (std::size_t b = 0; b <= eq;) {
      const std::size_t e = std::min(set.find('.', b), eq);
      if (e == b) bad("empty key in '" + set.substr(0, eq) + "'");
      keys.push_back(set.substr(b, e - b));
      b = e + 1;
    }
    YAML::Node value;
    try {
      value = YAML::Load(set.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      bad("not a valid YAML value: " + e.msg);
    }
    if (value.IsNull()) bad("no value after '='");
    YAML::Node at = root;  // walked with reset(): assigning a yaml-cpp node copies into it
    for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
      YAML::Node next = at[keys[i]];
      if (!next) {
        at[keys[i]] = YAML::Node(YAML::NodeType::Map);
        next.reset(at[keys[i]]);
      } else if (!next.IsMap()) {
        bad("'" + keys[i] + "' is set to a value by another --set");
      }
      at.reset(next);
    }
    if (at[keys.back()]) bad("the key is set twice");
    at[keys.back()] = value;
  }
  return read(root, "--set", base, false);
}

std::string to_yaml(const MissionConfig& c) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e.SetFloatPrecision(9);
  const auto& K = c.engine.camera.intrinsics;
  const auto& pc = c.engine.planner;
  const auto& sm = c.engine.saliency;
  const auto& occ = c.engine.map.occupancy;
  e << YAML::BeginMap;
  e << YAML::Key << "mission" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "endurance_s" << YAML::Value << pc.endurance_s;
  e << YAML::Key << "frame_rate_hz" << YAML::Value << c.frame_rate_hz;
  e << YAML::Key << "initial_turn" << YAML::Value << c.initial_turn;
  e << YAML::Key << "stall_hover_s" << YAML::Value << c.stall_hover_s;
  e << YAML::Key << "max_stalls" << YAML::Value << c.max_stalls;
  e << YAML::EndMap;
  e << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "width" << YAML::Value << K.width;
  e << YAML::Key << "height" << YAML::Value << K.height;
  e << YAML::Key << "fx" << YAML::Value << K.fx;
  e << YAML::Key << "fy" << YAML::Value << K.fy;
  e << YAML::Key << "cx" << YAML::Value << K.cx;
  e << YAML::Key << "cy" << YAML::Value << K.cy;
  e << YAML::Key << "render_scale" << YAML::Value << c.engine.camera.frame_scale;
  e << YAML::Key << "pitch_down_deg" << YAML::Value << c.engine.camera.pitch_down_rad / kDeg;
  e << YAML::Key << "fov_deg" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << c.engine.camera.fov_vertical_rad / kDeg << c.engine.camera.fov_horizontal_rad / kDeg
    << YAML::EndSeq;
  e << YAML::Key << "sensor_range_m" << YAML::Value << c.engine.camera.sensor_range_m;
  e << YAML::Key << "planner_range_m" << YAML::Value << c.engine.camera.planner_range_m;
  e << YAML::EndMap;
  e << YAML::Key << "map" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "resolution_m" << YAML::Value << c.engine.map.resolution_m;
  e << YAML::Key << "margin_m" << YAML::Value << c.engine.map.margin_m;
  e << YAML::Key << "prob_hit" << YAML::Value << occ.prob_hit;
  e << YAML::Key << "prob_miss" << YAML::Value << occ.prob_miss;
  e << YAML::Key << "clamp_min" << YAML::Value << occ.clamp_min;
  e << YAML::Key << "clamp_max" << YAML::Value << occ.clamp_max;
  e << YAML::Key << "occupied_threshold" << YAML::Value << occ.occupied_threshold;
  e << YAML::EndMap;
  e << YAML::Key << "saliency" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "gamma" << YAML::Value << sm.gamma;
  e << YAML::Key << "threshold" << YAML::Value << sm.threshold;
  e << YAML::Key << "ior_threshold" << YAML::Value << sm.ior_threshold;
  e << YAML::Key << "beta" << YAML::Value << sm.beta;
  e << YAML::Key << "ior_clock" << YAML::Value
    << (sm.ior_clock == IorClockUnit::kSeconds ? "seconds" : "saliency_frames");
  e << YAML::Key << "pixel_stride" << YAML::Value << sm.pixel_stride;
  e << YAML::Key << "min_pixel_value" << YAML::Value << sm.min_pixel_value;
  e << YAML::Key << "sticky_labels" << YAML::Value << sm.sticky_labels;
  e << YAML::Key << "processing_scale" << YAML::Value << sm.model.processing_scale;
  e << YAML::Key << "keep_top_fraction" << YAML::Value << sm.model.keep_top_fraction;
  e << YAML::Key << "min_peak_over_median" << YAML::Value << sm.model.min_peak_over_median;
  e << YAML::Key << "min_conspicuity" << YAML::Value << sm.model.min_conspicuity;
  e << YAML::Key << "spill_radius_px" << YAML::Value << sm.spill_radius_px;
  e << YAML::Key << "spill_depth_ratio" << YAML::Value << sm.spill_depth_ratio;
  e << YAML::Key << "source" << YAML::Value << sim::to_string(c.saliency_source);
  e << YAML::EndMap;
  e << YAML::Key << "gains" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "tau" << YAML::Value << c.engine.gains.tau;
  e << YAML::Key << "weights" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << c.engine.gains.weights.unmapped << c.engine.gains.weights.occupied
    << c.engine.gains.weights.free << YAML::EndSeq;
  e << YAML::Key << "exploration_kernel" << YAML::Value
    << (c.engine.gains.exploration_kernel == ExplorationKernel::kRays ? "rays" : "scan");
  e << YAML::EndMap;
  e << YAML::Key << "planner" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "velocity_m_s" << YAML::Value << pc.motion.v_t_m_s;
  e << YAML::Key << "yaw_rate_deg_s" << YAML::Value << pc.motion.yaw_rate_max_rad_s / kDeg;
  e << YAML::Key << "collision_box_m" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << pc.collision.box_size_m.x() << pc.collision.box_size_m.y() << pc.collision.box_size_m.z()
    << YAML::EndSeq;
  e << YAML::Key << "exploration" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "n_min" << YAML::Value << pc.exploration.n_min;
  e << YAML::Key << "n_max" << YAML::Value << pc.exploration.n_max;
  e << YAML::Key << "edge_length_m" << YAML::Value << pc.exploration.edge_length_m;
  e << YAML::Key << "lambda" << YAML::Value << pc.exploration.lambda;
  e << YAML::Key << "min_gain_voxels" << YAML::Value << pc.exploration.min_gain_voxels;
  e << YAML::Key << "goal_yaw_candidates" << YAML::Value << pc.exploration.goal_yaw_candidates;
  e << YAML::EndMap;
  e << YAML::Key << "saliency" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "n_max" << YAML::Value << pc.saliency.n_max;
  e << YAML::Key << "n_hard_max" << YAML::Value << pc.saliency.n_hard_max;
  e << YAML::Key << "local_set_radius_m" << YAML::Value << pc.saliency.local_set_radius_m;
  e << YAML::Key << "min_edge_length_m" << YAML::Value << pc.saliency.min_edge_length_m;
  e << YAML::Key << "gain_sample_period_s" << YAML::Value << pc.saliency.gain_sample_period_s;
  e << YAML::Key << "yaw_candidates" << YAML::Value << pc.saliency.yaw_candidates;
  e << YAML::Key << "budget" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "mode" << YAML::Value
    << (pc.saliency.budget.mode == TimeBudgetConfig::Mode::kAdaptive ? "adaptive" : "fixed_ratio");
  e << YAML::Key << "nu" << YAML::Value << pc.saliency.budget.nu;
  e << YAML::Key << "zeta_max" << YAML::Value << pc.saliency.budget.zeta_max;
  e << YAML::Key << "fixed_ratio" << YAML::Value << pc.saliency.budget.fixed_ratio;
  e << YAML::EndMap << YAML::EndMap;
  e << YAML::Key << "saliency_driven" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "start_explored_fraction" << YAML::Value
    << pc.saliency_driven.start_explored_fraction;
  e << YAML::Key << "n_max" << YAML::Value << pc.saliency_driven.n_max;
  e << YAML::Key << "edge_length_m" << YAML::Value << pc.saliency_driven.edge_length_m;
  e << YAML::Key << "yaw_candidates" << YAML::Value << pc.saliency_driven.yaw_candidates;
  e << YAML::EndMap;
  e << YAML::Key << "gaze" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "enabled" << YAML::Value << pc.gaze.enabled;
  e << YAML::Key << "period_s" << YAML::Value << pc.gaze.period_s;
  e << YAML::Key << "steps_per_period" << YAML::Value << pc.gaze.steps_per_period;
  e << YAML::Key << "min_exploration_ratio" << YAML::Value << pc.gaze.min_exploration_ratio;
  e << YAML::EndMap;
  e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace vsep::io
