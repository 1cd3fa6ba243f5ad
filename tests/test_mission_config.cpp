// Mission config files: the presets load (sim.yaml and the deltas over it), each shared
// quantity reaches every module from its one field, later files override earlier ones, the
// YAML round-trips, and bad files fail naming file, line and key.

#include <gtest/gtest.h>

#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "support/test_paths.hpp"
#include "vsep/io/mission_config.hpp"

namespace vsep {
namespace {

// The sim preset's pitch in degrees converted to radians: the same product, up to rounding.
constexpr double kPitchTolerance_rad = 1e-15;
// camera.fov_deg given as a --set override, converted to radians: double rounding.
constexpr double kFovTolerance_rad = 1e-12;

namespace fs = std::filesystem;

fs::path write(const std::string& name, const std::string& text) {
  static const fs::path dir = test::temp_dir("mission_config");  // once: files live together
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

std::string error_of(const fs::path& p) {
  try {
    (void)io::load_mission_config(p);
  } catch (const io::ConfigFileError& e) {
    return e.what();
  }
  return "";
}

TEST(MissionConfigFile, Table1IsTheDefaults) {
  const MissionConfig c = io::load_mission_config(test::data_path("configs/table1.yaml"));
  EXPECT_EQ(io::to_yaml(c), io::to_yaml(MissionConfig{}));
}

/// sim.yaml, then each of `deltas` (data/configs/), as `--config` takes them.
MissionConfig sim_with(const std::vector<std::string>& deltas = {}) {
  std::vector<std::string> files{test::data_path("configs/sim.yaml").string()};
  for (const std::string& d : deltas)
    files.push_back(test::data_path("configs/" + d).string());
  return io::load_mission_configs(files, {});
}

TEST(MissionConfigFile, SimPresetReachesEveryModuleFromOneField) {
  const MissionConfig c = sim_with();
  EXPECT_DOUBLE_EQ(c.engine.map.resolution_m, 0.4);
  EXPECT_NEAR(c.engine.camera.pitch_down_rad, 15.0 * std::numbers::pi / 180.0, kPitchTolerance_rad);
  EXPECT_DOUBLE_EQ(c.engine.camera.sensor_range_m, 6.0);
  EXPECT_DOUBLE_EQ(c.engine.planner.endurance_s, 400.0);
  EXPECT_DOUBLE_EQ(c.engine.planner.exploration.edge_length_m, 2.5);
  EXPECT_DOUBLE_EQ(c.engine.gains.tau, 5e4);
  // Everything else stays Table I.
  EXPECT_DOUBLE_EQ(c.engine.planner.motion.v_t_m_s, 0.125);
  EXPECT_EQ(c.engine.planner.saliency.n_max, 500);
  // The modules and the simulated camera get those values.
  EngineConfig e = c.engine;
  e.map.bounds = {Vec3d(0, 0, 0), Vec3d(10, 6, 3)};  // a scene supplies them
  const ModuleConfigs m = derive(e);
  EXPECT_DOUBLE_EQ(m.gains.resolution_m, 0.4);
  EXPECT_DOUBLE_EQ(m.gains.camera.pitch_down_rad, c.engine.camera.pitch_down_rad);
  EXPECT_DOUBLE_EQ(camera_config(c).pitch_down_rad, c.engine.camera.pitch_down_rad);
  EXPECT_DOUBLE_EQ(m.gains.fx, camera_config(c).intrinsics.fx);
  EXPECT_DOUBLE_EQ(m.perception.integration.max_range_m, 6.0);
  EXPECT_DOUBLE_EQ(m.perception.saliency_mapping.max_range_m, 6.0);
  EXPECT_DOUBLE_EQ(m.perception.render_scale, camera_config(c).render_scale);
}

TEST(MissionConfigFile, LaterFilesOverrideEarlierOnes) {
  const std::string a =
      write("a.yaml", "map:\n  resolution_m: 0.3\ngains:\n  tau: 2.0e+4\n").string();
  const std::string b = write("b.yaml", "map:\n  resolution_m: 0.5\n").string();
  const MissionConfig ab = io::load_mission_configs({a, b}, {});
  EXPECT_DOUBLE_EQ(ab.engine.map.resolution_m, 0.5);
  EXPECT_DOUBLE_EQ(ab.engine.gains.tau, 2e4);  // a's, b does not set it
  EXPECT_DOUBLE_EQ(io::load_mission_configs({b, a}, {}).engine.map.resolution_m, 0.3);
  EXPECT_DOUBLE_EQ(
      io::load_mission_configs({a, b}, {"map.resolution_m=0.25"}).engine.map.resolution_m,
      0.25);  // --set comes last
  EXPECT_EQ(io::to_yaml(io::load_mission_configs({}, {})), io::to_yaml(MissionConfig{}));
  std::string e;
  try {
    (void)io::load_mission_configs({a, "/nonexistent/c.yaml"}, {});
  } catch (const io::ConfigFileError& x) {
    e = x.what();
  }
  EXPECT_NE(e.find("/nonexistent/c.yaml: cannot open"), std::string::npos) << e;
}

TEST(MissionConfigFile, SceneLabelPresetIsSimWithGroundTruthSaliency) {
  MissionConfig c = sim_with({"sim_scene_labels.yaml"});
  EXPECT_EQ(c.saliency_source, sim::SaliencySource::kSceneLabels);
  EXPECT_EQ(sim_with().saliency_source, sim::SaliencySource::kModel);
  c.saliency_source = sim::SaliencySource::kModel;  // the only difference
  EXPECT_EQ(io::to_yaml(c), io::to_yaml(sim_with()));
  const std::string y = io::to_yaml(sim_with({"sim_scene_labels.yaml"}));
  EXPECT_NE(y.find("source: scene_labels"), std::string::npos);
  EXPECT_EQ(io::to_yaml(io::load_mission_config(write("labels.yaml", y))), y);
}

TEST(MissionConfigFile, PaperLiteralTurnsOffWhatVsepAddsAndNothingElse) {
  // vsep's default algorithm (EngineConfig's defaults) goes beyond the paper in two rules;
  // paper_literal.yaml restores the paper's definitions, which are the modules' own defaults
  // (and sets the spill rule, off by default, off explicitly).
  const MissionConfig d;
  EXPECT_TRUE(d.engine.planner.gaze.enabled);
  EXPECT_EQ(d.engine.saliency.model.min_conspicuity, kDefaultMinConspicuity);
  EXPECT_EQ(d.engine.saliency.spill_radius_px, 0.0);
  for (const char* base : {"configs/table1.yaml", "configs/sim.yaml"}) {
    MissionConfig c = io::load_mission_configs(
        {test::data_path(base).string(), test::data_path("configs/paper_literal.yaml").string()},
        {});
    EXPECT_FALSE(c.engine.planner.gaze.enabled) << base;
    EXPECT_EQ(c.engine.saliency.model.min_conspicuity, SaliencyConfig{}.min_conspicuity) << base;
    EXPECT_EQ(c.engine.saliency.spill_radius_px, SaliencyMappingConfig{}.spill_radius_px) << base;
    c.engine.planner.gaze.enabled = true;
    c.engine.saliency.model.min_conspicuity = kDefaultMinConspicuity;
    EXPECT_EQ(io::to_yaml(c), io::to_yaml(io::load_mission_config(test::data_path(base)))) << base;
  }
  // released.yaml reads, and sets the released mapping's rules.
  const MissionConfig r = sim_with({"released.yaml"});
  EXPECT_TRUE(r.engine.saliency.sticky_labels);
  EXPECT_EQ(r.engine.saliency.min_pixel_value, 125.0f);
  EXPECT_EQ(r.engine.saliency.model.keep_top_fraction, 0.025);
  EXPECT_EQ(r.engine.planner.exploration.goal_yaw_candidates, 8);
  EXPECT_FALSE(r.engine.planner.gaze.enabled);
}

TEST(MissionConfigFile, PathGainPresetsDifferFromTheirBaseOnlyInTheGainSampling) {
  const MissionConfig sim = sim_with();
  const MissionConfig labels = sim_with({"sim_scene_labels.yaml"});
  EXPECT_EQ(sim.engine.planner.saliency.gain_sample_period_s, 0.0);  // the paper: at vertices
  const std::pair<const char*, const MissionConfig*> cases[] = {
      {"sim_path_gain.yaml", &sim}, {"sim_scene_labels_path_gain.yaml", &labels}};
  for (const auto& [file, base] : cases) {
    MissionConfig c = sim_with({file});
    EXPECT_DOUBLE_EQ(c.engine.planner.saliency.gain_sample_period_s, 2.0) << file;
    c.engine.planner.saliency.gain_sample_period_s = 0.0;
    EXPECT_EQ(io::to_yaml(c), io::to_yaml(*base)) << file;
  }
}

TEST(MissionConfigFile, BestYawPresetsDifferFromTheirBaseOnlyInTheYawCandidates) {
  const MissionConfig sim = sim_with();
  const MissionConfig labels = sim_with({"sim_scene_labels.yaml"});
  const std::vector<std::string> sets = {"planner.saliency.yaw_candidates=8",
                                         "planner.saliency_driven.yaw_candidates=8"};
  const std::pair<const char*, const MissionConfig*> cases[] = {
      {"sim_best_yaw.yaml", &sim}, {"sim_scene_labels_best_yaw.yaml", &labels}};
  for (const auto& [file, base] : cases) {
    const MissionConfig c = sim_with({file});
    EXPECT_EQ(c.engine.planner.saliency.yaw_candidates, 8) << file;
    EXPECT_EQ(c.engine.planner.saliency_driven.yaw_candidates, 8) << file;
    // The preset is its base with the two --set overrides the README's runs used.
    EXPECT_EQ(io::to_yaml(c), io::to_yaml(io::apply_overrides(*base, sets))) << file;
  }
}

TEST(MissionConfigFile, IorSecondsPresetDiffersFromSimOnlyInTheClockUnit) {
  const MissionConfig sim = sim_with();
  EXPECT_EQ(sim.engine.saliency.ior_clock, IorClockUnit::kSaliencyFrames);
  MissionConfig c = sim_with({"sim_ior_seconds.yaml"});
  EXPECT_EQ(c.engine.saliency.ior_clock, IorClockUnit::kSeconds);
  const std::string y = io::to_yaml(c);
  EXPECT_NE(y.find("ior_clock: seconds"), std::string::npos);
  EXPECT_EQ(io::to_yaml(io::load_mission_config(write("seconds.yaml", y))), y);
  c.engine.saliency.ior_clock = IorClockUnit::kSaliencyFrames;
  EXPECT_EQ(io::to_yaml(c), io::to_yaml(sim));
}

TEST(MissionConfigFile, ToYamlReadsBackToTheSameValues) {
  const MissionConfig c = sim_with();
  const std::string y = io::to_yaml(c);
  EXPECT_EQ(io::to_yaml(io::load_mission_config(write("round.yaml", y))), y);
}

TEST(MissionConfigFile, TheNewKeysReadAndRoundTripWithOtherValuesThanTheDefaults) {
  const MissionConfig c = io::apply_overrides(
      sim_with(), {"planner.gaze.enabled=false", "planner.gaze.period_s=0.75",
                   "planner.gaze.steps_per_period=3", "planner.gaze.min_exploration_ratio=0.6",
                   "planner.exploration.goal_yaw_candidates=8", "saliency.min_pixel_value=42.5",
                   "saliency.sticky_labels=true", "saliency.min_peak_over_median=3.25",
                   "saliency.min_conspicuity=0.015", "saliency.spill_radius_px=24",
                   "saliency.spill_depth_ratio=1.25"});
  EXPECT_FALSE(c.engine.planner.gaze.enabled);
  EXPECT_EQ(c.engine.planner.gaze.period_s, 0.75);
  EXPECT_EQ(c.engine.planner.gaze.steps_per_period, 3);
  EXPECT_EQ(c.engine.planner.gaze.min_exploration_ratio, 0.6);
  EXPECT_EQ(c.engine.planner.exploration.goal_yaw_candidates, 8);
  EXPECT_EQ(c.engine.saliency.min_pixel_value, 42.5f);
  EXPECT_TRUE(c.engine.saliency.sticky_labels);
  EXPECT_EQ(c.engine.saliency.model.min_peak_over_median, 3.25);
  EXPECT_EQ(c.engine.saliency.model.min_conspicuity, 0.015);
  EXPECT_EQ(c.engine.saliency.spill_radius_px, 24.0);
  EXPECT_EQ(c.engine.saliency.spill_depth_ratio, 1.25);
  const std::string y = io::to_yaml(c);
  const MissionConfig back = io::load_mission_config(write("new_keys.yaml", y));
  EXPECT_EQ(io::to_yaml(back), y);
  EXPECT_FALSE(back.engine.planner.gaze.enabled);
  EXPECT_EQ(back.engine.planner.gaze.period_s, 0.75);
  EXPECT_EQ(back.engine.planner.gaze.min_exploration_ratio, 0.6);
  EXPECT_EQ(back.engine.saliency.model.min_peak_over_median, 3.25);
  EXPECT_EQ(back.engine.saliency.model.min_conspicuity, 0.015);
  EXPECT_EQ(back.engine.saliency.spill_radius_px, 24.0);
  EXPECT_EQ(back.engine.saliency.spill_depth_ratio, 1.25);
  // The released mapping's rules and the median floor stay off by default.
  const MissionConfig d;
  EXPECT_EQ(d.engine.saliency.min_pixel_value, 0.0f);
  EXPECT_FALSE(d.engine.saliency.sticky_labels);
  EXPECT_EQ(d.engine.saliency.model.min_peak_over_median, 0.0);
}

TEST(MissionConfigFile, AnEmptyFileIsTheBase) {
  EXPECT_EQ(io::to_yaml(io::load_mission_config(write("empty.yaml", ""))),
            io::to_yaml(MissionConfig{}));
}

TEST(MissionConfigFile, BadFilesNameFileLineAndKey) {
  struct Case {
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {"mission:\n  endurance: 300\n", "mission: unknown key 'endurance'"},
      {"camera:\n  fx: fast\n", "camera.fx: expected a number"},
      {"map:\n  resolution_m: -0.2\n", "map.resolution_m: must be > 0"},
      {"planner:\n  saliency:\n    budget:\n      mode: greedy\n",
       "expected adaptive or fixed_ratio"},
      {"camera:\n  fov_deg: [55]\n", "camera.fov_deg: expected a list of 2 numbers"},
      {"saliency:\n  gamma: 1.5\n", "saliency.gamma: must be in [0, 1]"},
      {"saliency:\n  source: oracle\n", "saliency.source: expected model or scene_labels"},
      {"saliency:\n  ior_clock: hours\n",
       "saliency.ior_clock: expected saliency_frames or seconds"},
      {"planner:\n  saliency:\n    gain_sample_period_s: -1\n",
       "planner.saliency.gain_sample_period_s: must be >= 0"},
      {"planner:\n  saliency_driven:\n    yaw_candidates: 0\n",
       "planner.saliency_driven.yaw_candidates: must be in [1, 360] (got 0)"},
      {"planner:\n  saliency:\n    yaw_candidates: 2.5\n",
       "planner.saliency.yaw_candidates: expected an integer"},
      {"planner:\n  gaze:\n    period_s: 0.001\n", "planner.gaze.period_s: must be in [0.05, 60]"},
      {"planner:\n  gaze:\n    min_exploration_ratio: 1.5\n",
       "planner.gaze.min_exploration_ratio: must be in [0, 1] (got 1.5)"},
      {"saliency:\n  min_pixel_value: 300\n", "saliency.min_pixel_value: must be in [0, 255]"},
      {"saliency:\n  spill_depth_ratio: 0.5\n", "saliency.spill_depth_ratio: must be >= 1"},
      {"saliency:\n  min_conspicuity: -0.1\n", "saliency.min_conspicuity: must be"},
      {"gains:\n  exploration_kernel: octree\n",
       "gains.exploration_kernel: expected scan or rays (got 'octree')"},
      {"mission: [1, 2\n", "not valid YAML"},
      {"planner:\n  exploration:\n    n_min: 10\n    n_min: 12\n", "duplicate key 'n_min'"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const fs::path p = write("bad" + std::to_string(i++) + ".yaml", c.text);
    const std::string e = error_of(p);
    EXPECT_NE(e.find(p.string() + ":"), std::string::npos) << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << "got: " << e;
  }
  EXPECT_NE(error_of("/nonexistent/x.yaml").find("cannot open"), std::string::npos);
}

TEST(MissionConfigOverrides, SetValuesAsAFileWould) {
  const MissionConfig sim = sim_with();
  EXPECT_EQ(io::to_yaml(io::apply_overrides(sim, {})), io::to_yaml(sim));
  // The same as the preset that spells it out.
  EXPECT_EQ(io::to_yaml(io::apply_overrides(sim, {"saliency.ior_clock=seconds"})),
            io::to_yaml(sim_with({"sim_ior_seconds.yaml"})));
  const MissionConfig c = io::apply_overrides(
      sim, {"planner.saliency.n_max=300", "camera.fov_deg=[50, 80]", "map.resolution_m=0.2",
            "planner.saliency.budget.mode=fixed_ratio", "planner.saliency.yaw_candidates=8",
            "planner.saliency_driven.yaw_candidates=12", "gains.exploration_kernel=rays"});
  EXPECT_EQ(c.engine.planner.saliency.n_max, 300);
  EXPECT_EQ(c.engine.gains.exploration_kernel, ExplorationKernel::kRays);
  EXPECT_EQ(sim.engine.gains.exploration_kernel, ExplorationKernel::kShadowScan);  // default
  EXPECT_NE(io::to_yaml(c).find("exploration_kernel: rays"), std::string::npos);
  EXPECT_EQ(c.engine.planner.saliency.yaw_candidates, 8);
  EXPECT_EQ(c.engine.planner.saliency_driven.yaw_candidates, 12);
  EXPECT_EQ(sim.engine.planner.saliency.yaw_candidates, 1);  // the default: one random yaw
  EXPECT_NEAR(c.engine.camera.fov_vertical_rad, 50.0 * std::numbers::pi / 180.0, kFovTolerance_rad);
  EXPECT_NEAR(c.engine.camera.fov_horizontal_rad, 80.0 * std::numbers::pi / 180.0,
              kFovTolerance_rad);
  EXPECT_DOUBLE_EQ(c.engine.map.resolution_m, 0.2);
  EXPECT_EQ(c.engine.planner.saliency.budget.mode, TimeBudgetConfig::Mode::kFixedRatio);
  EXPECT_DOUBLE_EQ(c.engine.planner.endurance_s, 400.0);  // the rest stays
}

TEST(MissionConfigOverrides, BadOverridesNameTheSetAndTheKey) {
  struct Case {
    std::vector<std::string> sets;
    const char* expect;
  };
  const Case cases[] = {
      {{"planner.saliency.n_max"}, "--set 'planner.saliency.n_max': expected key.path=value"},
      {{"=3"}, "expected key.path=value"},
      {{"planner..n_max=3"}, "empty key in 'planner..n_max'"},
      {{"map.resolution_m="}, "no value after '='"},
      {{"map.resolution_m=[1, 2"}, "not a valid YAML value"},
      {{"map.resolution_m=0.2", "map.resolution_m=0.3"}, "the key is set twice"},
      {{"map=1", "map.resolution_m=0.3"}, "'map' is set to a value by another --set"},
      {{"map.resolution_m=-1"}, "--set: map.resolution_m: must be > 0 (got -1)"},
      {{"planner.exploration.nmax=3"}, "--set: planner.exploration: unknown key 'nmax'"},
      {{"saliency.ior_clock=hours"}, "--set: saliency.ior_clock: expected saliency_frames"},
  };
  for (const Case& c : cases) {
    std::string e;
    try {
      (void)io::apply_overrides(MissionConfig{}, c.sets);
    } catch (const io::ConfigFileError& x) {
      e = x.what();
    }
    EXPECT_NE(e.find(c.expect), std::string::npos) << "got: " << e;
  }
}

}  // namespace
}  // namespace vsep
