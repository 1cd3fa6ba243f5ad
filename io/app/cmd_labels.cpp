// vsep labels RUN_DIR [--scene FILE] [--every N] [--json OUT]
//
// Where the attention model's kept pixels land in a flown mission: replays the camera poses
// of RUN_DIR/trajectory.csv through the simulated camera and the saliency model of
// RUN_DIR/config.yaml, and compares what the model keeps with the scene's ground truth
// (the objects marked salient). A diagnostic for the label rules of docs/kernels/saliency.md;
// the planner never reads the ground truth.
//
// Printed (and written as JSON with --json):
//  - per object: its share of the kept pixels and of the pixels in view, and which share of
//    its own pixels in view the model keeps;
//  - the raw saliency (the mean of the conspicuity maps, eq. (5), on the [0,1] input scale)
//    on ground-truth pixels and on the others: percentiles over all replayed frames, and the
//    per-frame peaks (a frame's peak decides what the top fraction keeps).

#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "vsep/engine/perception.hpp"
#include "vsep/io/mission_config.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/kernels/saliency.hpp"
#include "vsep/sim/camera.hpp"
#include "vsep/sim/mission.hpp"

namespace vsep::cli {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct LabelsOptions {
  std::string run_dir;
  std::string scene;  // default: metrics.json's scene_file
  int every = 1;
  std::string json_out;
};

struct ObjectCounts {
  uint64_t kept = 0, in_view = 0;
};

/// Percentile p in [0,1] of v (sorted in place; 0 for an empty v).
float percentile(std::vector<float>& v, double p) {
  if (v.empty()) return 0.0f;
  const auto k = static_cast<std::ptrdiff_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

/// The camera states of trajectory.csv (x_m, y_m, z_m, yaw_rad by column name).
std::vector<State4> read_states(const fs::path& csv) {
  std::ifstream in(csv);
  if (!in) throw std::runtime_error("labels: cannot read '" + csv.string() + "'");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    for (std::string t; std::getline(ss, t, ',');)
      names.push_back(t);
  }
  const auto column = [&](const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end())
      throw std::runtime_error("labels: '" + csv.string() + "' has no column '" + n + "'");
    return static_cast<std::size_t>(it - names.begin());
  };
  const std::size_t cx = column("x_m"), cy = column("y_m"), cz = column("z_m"),
                    cyaw = column("yaw_rad");
  std::vector<State4> states;
  for (int row = 2; std::getline(in, line); ++row) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string t; std::getline(ss, t, ',');) {
      try {
        v.push_back(std::stod(t));
      } catch (const std::exception&) {
        v.push_back(0.0);  // non-numeric columns (status) are not used
      }
    }
    if (v.size() < names.size())
      throw std::runtime_error("labels: '" + csv.string() + "' line " + std::to_string(row) +
                               " has " + std::to_string(v.size()) + " fields, expected " +
                               std::to_string(names.size()));
    State4 s;
    s.position = Vec3d(v[cx], v[cy], v[cz]);
    s.yaw_rad = v[cyaw];
    states.push_back(s);
  }
  return states;
}

int run_labels(const LabelsOptions& o) {
  const fs::path dir(o.run_dir);
  const MissionConfig config = io::load_mission_config(dir / "config.yaml");
  std::string scene_file = o.scene;
  if (scene_file.empty()) {
    std::ifstream m(dir / "metrics.json");
    if (!m)
      throw std::runtime_error("labels: no metrics.json in '" + o.run_dir +
                               "' to name the scene; pass --scene");
    scene_file = json::parse(m).at("scene_file").get<std::string>();
  }
  const sim::World world(io::load_scene(scene_file));
  const sim::SimCamera camera(world, camera_config(config));
  EngineConfig engine = config.engine;
  engine.map.bounds = world.bounds();
  SaliencyModel model(model_config(derive(engine).perception));
  const std::vector<State4> states = read_states(dir / "trajectory.csv");

  std::map<uint32_t, ObjectCounts> objects;
  uint64_t kept_total = 0, frames = 0;
  std::vector<float> raw_gt, raw_other, peak_gt_frames, peak_other;
  cv::Mat saliency, raw;
  for (std::size_t f = 0; f < states.size(); f += static_cast<std::size_t>(o.every)) {
    const RenderedView view = camera.render(camera.T_W_C(states[f]), true, f);
    if (model.compute(view.bgr, saliency) != SaliencyStatus::kOk) continue;
    ++frames;
    cv::Mat mean = (model.conspicuity(SaliencyChannel::kIntensity) +
                    model.conspicuity(SaliencyChannel::kRedGreen) +
                    model.conspicuity(SaliencyChannel::kBlueYellow)) /
                   3.0;
    cv::resize(mean, raw, saliency.size(), 0.0, 0.0, cv::INTER_LINEAR);
    float peak_gt = -1.0f, peak_bg = 0.0f;
    for (int y = 0; y < saliency.rows; ++y)
      for (int x = 0; x < saliency.cols; ++x) {
        const int32_t id = view.object_ids.at<int32_t>(y, x);
        const bool gt = id >= 0 && world.is_salient(static_cast<uint32_t>(id));
        const float r = raw.at<float>(y, x);
        // Every 4th pixel in each axis is enough for the distributions.
        if ((x % 4) == 0 && (y % 4) == 0) (gt ? raw_gt : raw_other).push_back(r);
        if (gt)
          peak_gt = std::max(peak_gt, r);
        else
          peak_bg = std::max(peak_bg, r);
        if (id < 0) continue;
        ObjectCounts& c = objects[static_cast<uint32_t>(id)];
        ++c.in_view;
        if (saliency.at<uint8_t>(y, x) > 0) {
          ++c.kept;
          ++kept_total;
        }
      }
    if (peak_gt >= 0.0f) peak_gt_frames.push_back(peak_gt);
    peak_other.push_back(peak_bg);
    if (frames % 100 == 0)
      std::fprintf(stderr, "\r  frame %zu / %zu", f, states.size()), std::fflush(stderr);
  }
  std::fprintf(stderr, "\r%40s\r", "");
  if (frames == 0) throw std::runtime_error("labels: no frame to replay");

  const double pixels =
      static_cast<double>(frames) * camera.intrinsics().width * camera.intrinsics().height;
  const auto d = [](uint64_t n) { return static_cast<double>(n); };
  std::printf("vsep labels %s: scene %s, %llu frames replayed (every %d), %.2f %% of pixels kept\n",
              o.run_dir.c_str(), world.spec().name.c_str(), static_cast<unsigned long long>(frames),
              o.every, 100.0 * d(kept_total) / pixels);
  std::printf("  %-24s %8s %14s %12s %16s\n", "object", "salient", "share of kept", "share in view",
              "own pixels kept");
  json jo = json::array();
  uint64_t kept_gt = 0;
  for (const auto& [id, c] : objects) {
    const bool gt = world.is_salient(id);
    kept_gt += gt ? c.kept : 0;
    const double share = kept_total ? d(c.kept) / d(kept_total) : 0.0;
    const double view = d(c.in_view) / pixels;
    const double own = c.in_view ? d(c.kept) / d(c.in_view) : 0.0;
    std::printf("  %-24s %8s %13.1f%% %11.1f%% %15.1f%%\n", world.object(id).name.c_str(),
                gt ? "yes" : "", 100.0 * share, 100.0 * view, 100.0 * own);
    jo.push_back({{"name", world.object(id).name},
                  {"salient", gt},
                  {"kept_share", share},
                  {"view_share", view},
                  {"own_kept", own}});
  }
  const double precision = kept_total ? d(kept_gt) / d(kept_total) : 0.0;
  std::printf("  kept pixels on ground-truth salient objects: %.1f %%\n", 100.0 * precision);
  json jr;
  const auto dist = [&](const char* name, std::vector<float>& v) {
    const float p50 = percentile(v, 0.5), p90 = percentile(v, 0.9), p99 = percentile(v, 0.99),
                p999 = percentile(v, 0.999);
    std::printf("  raw saliency, %-30s p50 %.4f  p90 %.4f  p99 %.4f  p99.9 %.4f  (%zu)\n", name,
                p50, p90, p99, p999, v.size());
    jr[name] = {{"p50", p50}, {"p90", p90}, {"p99", p99}, {"p99.9", p999}, {"n", v.size()}};
  };
  dist("ground-truth pixels", raw_gt);
  dist("other pixels", raw_other);
  dist("frame peak on ground truth", peak_gt_frames);
  dist("frame peak elsewhere", peak_other);
  if (!o.json_out.empty()) {
    std::ofstream out(o.json_out);
    out << json{{"run", o.run_dir},
                {"scene", world.spec().name},
                {"frames", frames},
                {"kept_fraction", d(kept_total) / pixels},
                {"kept_on_ground_truth", precision},
                {"objects", jo},
                {"raw_saliency", jr}}
               .dump(2)
        << "\n";
    if (!out) throw std::runtime_error("labels: cannot write '" + o.json_out + "'");
    std::printf("wrote %s\n", o.json_out.c_str());
  }
  return 0;
}

}  // namespace

void add_labels(CLI::App& app, Runner& run) {
  auto o = std::make_shared<LabelsOptions>();
  CLI::App* c = app.add_subcommand(
      "labels", "Replay a mission's frames: where the attention model's kept pixels land");
  c->add_option("run", o->run_dir, "a `vsep run` output directory (config.yaml, trajectory.csv)")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->add_option("--scene", o->scene, "scene file (default: the one metrics.json names)")
      ->check(CLI::ExistingFile);
  c->add_option("--every", o->every, "replay every n-th frame")->check(CLI::PositiveNumber);
  c->add_option("--json", o->json_out, "also write the numbers as JSON");
  c->callback([o, &run] { run = [o] { return run_labels(*o); }; });
}

}  // namespace vsep::cli
