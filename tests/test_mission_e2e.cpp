// A short mission end to end through the `vsep run` command (e_x, the simulation study's
// config, 60 s; flown by the ctest fixtures of tests/CMakeLists.txt): its outputs parse, the flown
// path stays in free space, N_V recounts from the stored trajectory to the stored metrics, and the
// same seed gives the same results on one and on two threads.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <span>
#include <string>

#include "support/test_paths.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/io/mission_config.hpp"
#include "vsep/io/mission_report.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/sim/metrics.hpp"

namespace vsep {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kDurationS = 60.0;
constexpr uint64_t kSeed = 3;
// Mission time vs the endurance: sums of segment times round.
constexpr double kTimeSlack_s = 1e-6;
// A mission that ends early still flies at least this fraction of the endurance.
constexpr double kMinEnduranceUsed = 0.9;
// Explored fraction this seeded 60 s mission must exceed (a regression floor, not a target).
constexpr double kMinExploredFraction = 0.3;
// Explored fraction from the saved map vs the trajectory CSV's last row (text round trip).
constexpr double kFractionRoundTrip = 1e-12;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Written by the ctest fixtures mission.fly_e_x_{1,2}thread (tests/CMakeLists.txt):
/// `vsep run --scene e_x.yaml --config sim.yaml --planner vsep --seed 3 --duration 60`.
fs::path run_dir(int threads) {
  const fs::path dir = fs::path(VSEP_MISSION_E2E_DIR) / ("threads" + std::to_string(threads));
  EXPECT_TRUE(fs::exists(dir / "metrics.json"))
      << dir << " is missing: run through ctest, whose fixtures fly the mission first";
  return dir;
}

class MissionE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    one_ = new fs::path(run_dir(1));
    two_ = new fs::path(run_dir(2));
  }
  static void TearDownTestSuite() {
    delete one_;
    delete two_;
  }
  static fs::path* one_;
  static fs::path* two_;
};
fs::path* MissionE2E::one_ = nullptr;
fs::path* MissionE2E::two_ = nullptr;

TEST_F(MissionE2E, OutputsParseAndHoldTheDesignNames) {
  const json m = io::read_json(*two_ / "metrics.json");
  for (const char* key : {"nv_mean", "nv_per_frame_pct", "camera_frames", "mission_time_s",
                          "explored_fraction", "path_length_m", "sim_over_wall"})
    EXPECT_TRUE(m.contains(key) && m[key].is_number()) << key;
  for (const char* key : {"mean", "p95", "max"})
    EXPECT_TRUE(m["planning_ms"][key].is_number()) << key;
  EXPECT_EQ(m["scene"], "e_x");
  EXPECT_EQ(m["planner"], "vsep");
  EXPECT_EQ(m["seed"], kSeed);
  // The endurance bounds the mission; it may end a little earlier when no motion that fits
  // the time left is worth flying (the planner then says the endurance ended it), or when the
  // saliency-driven phase has nothing left to look at.
  const double t = m["mission_time_s"].get<double>();
  EXPECT_LE(t, kDurationS + kTimeSlack_s);
  const std::string end = m["end"].get<std::string>();
  EXPECT_TRUE(end == "endurance spent" || end == "saliency-driven phase complete") << end;
  if (end == "saliency-driven phase complete") {
    EXPECT_LT(t, kDurationS - kTimeSlack_s);
  }
  EXPECT_GT(t, kMinEnduranceUsed * kDurationS);
  EXPECT_GT(m["explored_fraction"].get<double>(), kMinExploredFraction);
  EXPECT_GE(m["iterations"].get<int>(), 1);

  const auto rows = io::read_trajectory_csv(*two_ / "trajectory.csv");
  EXPECT_EQ(rows.size(), m["camera_frames"].get<std::size_t>());
  EXPECT_EQ(rows.front().stamp_s, 0.0);
  for (std::size_t i = 1; i < rows.size(); ++i)
    EXPECT_GT(rows[i].stamp_s, rows[i - 1].stamp_s);

  // config.yaml reads back to the same configuration (its YAML is a fixed point).
  const MissionConfig c = io::load_mission_config(*two_ / "config.yaml");
  EXPECT_EQ(io::to_yaml(c), slurp(*two_ / "config.yaml"));
  EXPECT_DOUBLE_EQ(c.engine.map.resolution_m, 0.4);
  EXPECT_DOUBLE_EQ(c.engine.planner.endurance_s, kDurationS);

  const VoxelGrid map = io::load_map(*two_ / "map.vsepmap");
  EXPECT_NEAR(map.explored_fraction(), rows.back().explored_fraction, kFractionRoundTrip);
  const cv::Mat top = cv::imread((*two_ / "map_top.png").string());
  EXPECT_FALSE(top.empty());
}

TEST_F(MissionE2E, TheFlownPathStaysInFreeSpace) {
  const sim::World world(io::load_scene(test::data_path("scenes/e_x.yaml")));
  const auto rows = io::read_trajectory_csv(*two_ / "trajectory.csv");
  const VoxelGrid map = io::load_map(*two_ / "map.vsepmap");
  // Between frames (0.25 s) the robot moves at most 3 cm: check every centimetre.
  std::size_t samples = 0, occupied_in_map = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const Vec3d a = rows[i - 1].state.position, b = rows[i].state.position;
    const int n = 1 + static_cast<int>((b - a).norm() / 0.01);
    for (int s = 0; s <= n; ++s) {
      const Vec3d p = a + (b - a) * (static_cast<double>(s) / n);
      ++samples;
      EXPECT_TRUE(world.is_free(p)) << "frame " << i << " at " << p.transpose();
      if (is_occupied(map.state(p))) ++occupied_in_map;
    }
  }
  std::printf("%zu path samples, %zu in voxels the final map holds occupied\n", samples,
              occupied_in_map);
  EXPECT_EQ(occupied_in_map, 0u);
}

TEST_F(MissionE2E, NvRecountsFromTheStoredTrajectory) {
  const sim::World world(io::load_scene(test::data_path("scenes/e_x.yaml")));
  const MissionConfig c = io::load_mission_config(*two_ / "config.yaml");
  const json m = io::read_json(*two_ / "metrics.json");
  const auto rows = io::read_trajectory_csv(*two_ / "trajectory.csv");
  std::vector<State4> states;
  for (const auto& r : rows)
    states.push_back(r.state);
  const double r = c.engine.map.resolution_m;
  const std::vector<VoxelKey> gt = ground_truth_salient_voxels(world, r);
  ASSERT_FALSE(gt.empty());
  EXPECT_EQ(gt.size(), m["gt_salient_voxels"].get<std::size_t>());
  const std::vector<uint32_t> nv =
      count_views(world, gt, r, states, planner_camera(c.engine.camera));
  double sum = 0.0;
  for (uint32_t v : nv)
    sum += v;
  const double mean = sum / static_cast<double>(nv.size());
  std::printf("recounted nv_mean %.4f, stored %.4f, over %zu voxels and %zu frames\n", mean,
              m["nv_mean"].get<double>(), gt.size(), states.size());
  // The CSV keeps 17 significant digits, so the recount is exact.
  EXPECT_DOUBLE_EQ(mean, m["nv_mean"].get<double>());
  EXPECT_DOUBLE_EQ(100.0 * mean / static_cast<double>(states.size()),
                   m["nv_per_frame_pct"].get<double>());

  // Per phase: the frames up to the end of the exploration phase, and the rest.
  const double t_e = m["exploration_phase_s"].get<double>();
  std::size_t frames_e = 0;
  while (frames_e < rows.size() && rows[frames_e].stamp_s <= t_e)
    ++frames_e;
  EXPECT_EQ(frames_e, m["exploration_phase_frames"].get<std::size_t>());
  const std::vector<uint32_t> nv_e =
      count_views(world, gt, r, std::span<const State4>(states).first(frames_e),
                  planner_camera(c.engine.camera));
  double sum_e = 0.0;
  for (uint32_t v : nv_e)
    sum_e += v;
  const double n = static_cast<double>(gt.size());
  std::printf("phases: %zu and %zu frames, nv_per_frame_pct %.3f and %s\n", frames_e,
              rows.size() - frames_e, m["nv_per_frame_pct_exploration_phase"].get<double>(),
              m["nv_per_frame_pct_saliency_driven_phase"].dump().c_str());
  ASSERT_GT(frames_e, 0u);
  EXPECT_DOUBLE_EQ(100.0 * sum_e / n / static_cast<double>(frames_e),
                   m["nv_per_frame_pct_exploration_phase"].get<double>());
  if (frames_e < rows.size()) {
    EXPECT_DOUBLE_EQ(100.0 * (sum - sum_e) / n / static_cast<double>(rows.size() - frames_e),
                     m["nv_per_frame_pct_saliency_driven_phase"].get<double>());
  } else {
    EXPECT_TRUE(m["nv_per_frame_pct_saliency_driven_phase"].is_null());
  }
}

TEST_F(MissionE2E, PerPhaseViewsSplitAtTheEndOfExploration) {
  // A made-up mission from two states of the stored one, B that sees the most ground-truth
  // salient voxels and O that sees none: B O in the exploration phase, B B O after it.
  const sim::World world(io::load_scene(test::data_path("scenes/e_x.yaml")));
  const MissionConfig c = io::load_mission_config(*two_ / "config.yaml");
  const double r = c.engine.map.resolution_m;
  const std::vector<VoxelKey> gt = ground_truth_salient_voxels(world, r);
  const auto rows = io::read_trajectory_csv(*two_ / "trajectory.csv");
  std::size_t best = 0, none = rows.size();
  uint32_t best_views = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::vector<uint32_t> nv = count_views(
        world, gt, r, std::span<const State4>(&rows[i].state, 1), planner_camera(c.engine.camera));
    uint32_t v = 0;
    for (const uint32_t x : nv)
      v += x;
    if (v > best_views) best_views = v, best = i;
    if (v == 0 && none == rows.size()) none = i;
  }
  ASSERT_GT(best_views, 0u);
  ASSERT_LT(none, rows.size());
  MissionResult mission;
  mission.map = std::make_shared<const VoxelGrid>(io::load_map(*two_ / "map.vsepmap"));
  const std::size_t order[] = {best, none, best, best, none};
  for (int i = 0; i < 5; ++i) {
    FrameRecord f;
    f.stamp_s = 0.25 * i;
    f.state = rows[order[i]].state;
    mission.frames.push_back(f);
  }
  mission.exploration_phase_s = 0.25;  // the second frame's stamp
  mission.mission_time_s = 1.0;
  mission.saliency_driven_phase_s = 0.75;
  MissionMetrics m = compute_metrics(world, mission, planner_camera(c.engine.camera), {});
  const double n = static_cast<double>(gt.size());
  EXPECT_EQ(m.camera_frames, 5u);
  EXPECT_EQ(m.exploration_phase_frames, 2u);
  EXPECT_DOUBLE_EQ(m.nv_per_frame_pct_exploration_phase, 100.0 * best_views / n / 2.0);
  ASSERT_TRUE(m.nv_per_frame_pct_saliency_driven_phase.has_value());
  EXPECT_DOUBLE_EQ(*m.nv_per_frame_pct_saliency_driven_phase, 100.0 * 2.0 * best_views / n / 3.0);
  EXPECT_DOUBLE_EQ(m.nv_per_frame_pct, 100.0 * 3.0 * best_views / n / 5.0);

  mission.exploration_phase_s = mission.mission_time_s;  // never left exploration
  m = compute_metrics(world, mission, planner_camera(c.engine.camera), {});
  EXPECT_EQ(m.exploration_phase_frames, 5u);
  EXPECT_DOUBLE_EQ(m.nv_per_frame_pct_exploration_phase, m.nv_per_frame_pct);
  EXPECT_FALSE(m.nv_per_frame_pct_saliency_driven_phase.has_value());
}

/// Written by the ctest fixture mission.compare_e_x (tests/CMakeLists.txt): `vsep compare`
/// of vsep and nbvp on e_x, one seed, sim.yaml with --set mission.endurance_s=60.
TEST(MissionCompare, SummaryHoldsEveryRunAndLeavesOutPhasesARunDidNotHave) {
  const fs::path dir = fs::path(VSEP_MISSION_E2E_DIR) / "compare";
  ASSERT_TRUE(fs::exists(dir / "summary.json"))
      << "run through ctest (fixture mission.compare_e_x)";
  const json s = io::read_json(dir / "summary.json");
  EXPECT_EQ(s["set"], json::array({"mission.endurance_s=60"}));
  EXPECT_EQ(s["protocol"], "paired");
  ASSERT_EQ(s["runs"].size(), 2u);
  ASSERT_EQ(s["entries"].size(), 2u);
  // Runs in the order scene, planner (as given: vsep, nbvp), seed; dirs relative to the summary.
  EXPECT_EQ(s["runs"][0]["dir"], "e_x/vsep_seed1");
  EXPECT_EQ(s["runs"][1]["dir"], "e_x/nbvp_seed1");
  // The pairing rule: VSEP's endurance is vsep_time_ratio (4/3) x NBVP's mission time of the
  // same scene and seed, and its mission is no longer than that.
  const json nbvp = io::read_json(dir / "e_x" / "nbvp_seed1" / "metrics.json");
  const MissionConfig vsep = io::load_mission_config(dir / "e_x" / "vsep_seed1" / "config.yaml");
  EXPECT_DOUBLE_EQ(s["vsep_time_ratio"].get<double>(), 4.0 / 3.0);
  EXPECT_NEAR(vsep.engine.planner.endurance_s, 4.0 / 3.0 * nbvp["mission_time_s"].get<double>(),
              1e-9);
  EXPECT_LE(s["runs"][0]["mission_time_s"].get<double>(),
            vsep.engine.planner.endurance_s + kTimeSlack_s);
  // summary.md: the per-run table and the ratio table, with this scene's rows; the figures.
  const std::string md = slurp(dir / "summary.md");
  EXPECT_NE(md.find("| scene | planner | nv_mean |"), std::string::npos) << md;
  EXPECT_NE(md.find("| e_x | vsep | "), std::string::npos) << md;
  EXPECT_NE(md.find("| e_x | nbvp | "), std::string::npos) << md;
  EXPECT_NE(md.find("| scene | nv_mean VSEP / NBVP |"), std::string::npos) << md;
  EXPECT_EQ(md.find("failed mission"), std::string::npos) << md;
  ASSERT_EQ(s["vsep_over_nbvp"].size(), 1u);
  const json& ratio = s["vsep_over_nbvp"][0];
  EXPECT_DOUBLE_EQ(
      ratio["mission_time_ratio"].get<double>(),
      s["runs"][0]["mission_time_s"].get<double>() / nbvp["mission_time_s"].get<double>());
  EXPECT_DOUBLE_EQ(ratio["nv_mean_ratio"].get<double>(),
                   s["runs"][0]["nv_mean"].get<double>() / nbvp["nv_mean"].get<double>());
  for (const char* name : {"fig4.png", "explored_over_time.png"}) {
    const cv::Mat img = cv::imread((dir / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_GE(img.cols, 400) << name;
    EXPECT_GE(img.rows, 200) << name;
    cv::Scalar mean, stdev;
    cv::meanStdDev(img, mean, stdev);
    EXPECT_GT(stdev[0] + stdev[1] + stdev[2], 10.0) << name << " is blank";
  }
  // compare.json and missions.txt: the vsep run line of each mission, VSEP's paired with NBVP's.
  const json plan = io::read_json(dir / "compare.json");
  ASSERT_EQ(plan["missions"].size(), 2u);
  EXPECT_EQ(plan["missions"][0]["planner"], "nbvp");  // phase 1 first
  EXPECT_EQ(plan["missions"][1]["phase"], 2);
  const std::string lines = slurp(dir / "missions.txt");
  EXPECT_NE(lines.find("--planner vsep --seed 1 --out " + (dir / "e_x" / "vsep_seed1").string()),
            std::string::npos)
      << lines;
  EXPECT_NE(lines.find("--endurance-of " + (dir / "e_x" / "nbvp_seed1").string() +
                       " --endurance-ratio 1.3333333333333333"),
            std::string::npos)
      << lines;
  for (const json& e : s["entries"]) {
    EXPECT_EQ(e["scene"], "e_x");
    EXPECT_EQ(e["runs"], 1);
    const fs::path run = dir / "e_x" / (e["planner"].get<std::string>() + "_seed1");
    const json m = io::read_json(run / "metrics.json");
    // One run: the mean is that run's value, the deviation 0.
    EXPECT_DOUBLE_EQ(e["nv_mean"]["mean"].get<double>(), m["nv_mean"].get<double>());
    EXPECT_EQ(e["nv_mean"]["std"].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(e["planning_ms.p95"]["mean"].get<double>(),
                     m["planning_ms"]["p95"].get<double>());
    const MissionConfig c = io::load_mission_config(run / "config.yaml");
    EXPECT_DOUBLE_EQ(c.engine.map.resolution_m, 0.4);  // sim.yaml
    const json& sd = e["nv_per_frame_pct_saliency_driven_phase"];
    if (m["nv_per_frame_pct_saliency_driven_phase"].is_null()) {
      EXPECT_TRUE(sd["mean"].is_null()) << sd;
      EXPECT_EQ(sd["runs"], 0) << sd;
    } else {
      EXPECT_DOUBLE_EQ(sd["mean"].get<double>(),
                       m["nv_per_frame_pct_saliency_driven_phase"].get<double>());
    }
    if (e["planner"] == "nbvp") {
      EXPECT_TRUE(m["nv_per_frame_pct_saliency_driven_phase"].is_null());  // never has one
      EXPECT_DOUBLE_EQ(c.engine.planner.endurance_s, 60.0);                // the --set
      EXPECT_LE(m["mission_time_s"].get<double>(), 60.0 + kTimeSlack_s);
    }
  }
}

TEST_F(MissionE2E, SameSeedSameResultsOnOneAndTwoThreads) {
  json a = io::read_json(*one_ / "metrics.json"), b = io::read_json(*two_ / "metrics.json");
  for (json* j : {&a, &b})  // wall-clock quantities
    for (const char* k : {"wall_time_s", "sim_over_wall", "planning_ms", "perception_ms"})
      j->erase(k);
  EXPECT_EQ(a, b);
  EXPECT_EQ(slurp(*one_ / "trajectory.csv"), slurp(*two_ / "trajectory.csv"));
  EXPECT_EQ(slurp(*one_ / "map.vsepmap"), slurp(*two_ / "map.vsepmap"));
}

}  // namespace
}  // namespace vsep
