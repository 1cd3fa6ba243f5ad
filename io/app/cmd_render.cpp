// vsep render SCENE [--pose x,y,z,yaw_deg] -o PREFIX: renders the simulated camera's view.

#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "images.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/kernels/saliency.hpp"
#include "vsep/sim/camera.hpp"
#include "vsep/sim/world.hpp"

namespace vsep::cli {
namespace {

struct RenderOptions {
  std::string scene;
  std::string pose;  // "x,y,z,yaw_deg"; empty: the scene's start
  std::string prefix;
  double scale = 0.25;
  double pitch_deg = 17.5;
  double max_depth_m = 20.0;
  int noise_seed = -1;
  bool ids = false;
};

State4 parse_pose(const std::string& text) {
  std::stringstream in(text);
  std::string item;
  std::vector<double> v;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::invalid_argument("--pose: '" + item +
                                  "' is not a number (expected x,y,z,yaw_deg)");
    }
  }
  if (v.size() != 4)
    throw std::invalid_argument("--pose: expected 4 numbers x,y,z,yaw_deg, got '" + text + "'");
  for (const double x : v)
    if (!std::isfinite(x)) throw std::invalid_argument("--pose: numbers must be finite");
  return {Vec3d(v[0], v[1], v[2]), wrap_angle(v[3] * std::numbers::pi / 180.0)};
}

void write_png(const std::string& path, const cv::Mat& img) {
  write_image(path, img);
  std::cout << "wrote " << path << "\n";
}

int run_render(const RenderOptions& o) {
  const sim::World world(io::load_scene(o.scene));
  const State4 xi = o.pose.empty() ? world.start() : parse_pose(o.pose);

  sim::CameraConfig config;
  config.render_scale = o.scale;
  config.pitch_down_rad = o.pitch_deg * std::numbers::pi / 180.0;
  config.render.max_depth_m = o.max_depth_m;
  if (o.noise_seed >= 0)
    config.render.noise = sim::stereo_noise(static_cast<uint64_t>(o.noise_seed));
  const sim::SimCamera camera(world, config);

  if (!world.is_free(xi.position))
    std::cerr << "vsep render: warning: the robot's collision box at this pose is outside the "
                 "bounds or touches an "
                 "object\n";
  const Pose T_W_C = camera.T_W_C(xi);
  const RenderedView view = camera.render(T_W_C, /*with_object_ids=*/true);
  const PinholeIntrinsics& K = camera.intrinsics();

  std::cout << "scene " << world.spec().name << ": pose x " << xi.position.x() << " y "
            << xi.position.y() << " z " << xi.position.z() << " yaw "
            << xi.yaw_rad * 180.0 / std::numbers::pi << " deg, " << K.width << " x " << K.height
            << " px (fx " << K.fx << ", fy " << K.fy << "), pitch " << o.pitch_deg << " deg down\n";

  // Depth: 16-bit millimetres, 0 = no return.
  cv::Mat depth_mm(view.depth_m.size(), CV_16UC1);
  std::size_t valid = 0;
  double z_min = INFINITY, z_max = 0.0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const float z = view.depth_m.at<float>(v, u);
      depth_mm.at<uint16_t>(v, u) =
          static_cast<uint16_t>(std::clamp(std::lround(z * 1000.0), 0L, 65535L));
      if (z > 0.0f) {
        ++valid;
        z_min = std::min(z_min, static_cast<double>(z));
        z_max = std::max(z_max, static_cast<double>(z));
      }
    }
  std::cout << "depth: " << 100.0 * static_cast<double>(valid) / (K.width * K.height) << " % valid";
  if (valid > 0) std::cout << ", " << z_min << " to " << z_max << " m";
  std::cout << "\n";

  std::map<int32_t, std::size_t> pixels;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u)
      ++pixels[view.object_ids.at<int32_t>(v, u)];
  std::cout << "visible objects (pixels):";
  for (const auto& [id, n] : pixels)
    if (id >= 0)
      std::cout << " " << world.object(static_cast<std::size_t>(id)).name
                << (world.is_salient(static_cast<uint32_t>(id)) ? "*" : "") << " " << n;
  std::cout << "   (* salient)\n";

  write_png(o.prefix + "_rgb.png", view.bgr);
  write_png(o.prefix + "_depth.png", depth_mm);
  if (o.ids) {
    cv::Mat ids(view.object_ids.size(), CV_16UC1);
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u)
        ids.at<uint16_t>(v, u) =
            static_cast<uint16_t>(std::min(view.object_ids.at<int32_t>(v, u) + 1, 65535));
    write_png(o.prefix + "_ids.png", ids);
  }
  // S_l of the rendered frame, as the robot's perception pipeline computes it: the released
  // node processed a quarter of the full camera resolution, so a frame rendered at a quarter
  // scale is processed as it is.
  SaliencyConfig saliency_config;
  saliency_config.processing_scale = std::min(1.0, saliency_config.processing_scale / o.scale);
  SaliencyModel model(saliency_config);
  cv::Mat saliency;
  if (const SaliencyStatus s = model.compute(view.bgr, saliency); s != SaliencyStatus::kOk)
    throw std::runtime_error(std::string("saliency model: ") + to_string(s));
  write_png(o.prefix + "_saliency.png", saliency);
  return 0;
}

}  // namespace

void add_render(CLI::App& app, Runner& run) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd =
      app.add_subcommand("render", "Render the simulated RGB-D camera's view of a scene");
  cmd->add_option("scene", o->scene, "Scene file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--pose", o->pose, "Robot state x,y,z,yaw_deg (default: the scene's start)");
  cmd->add_option("-o,--output", o->prefix,
                  "Output prefix: writes PREFIX_rgb.png, PREFIX_depth.png (16-bit mm)")
      ->required();
  cmd->add_option("--scale", o->scale, "Render scale of the 1280 x 720 Table I camera")
      ->capture_default_str();
  cmd->add_option("--pitch-deg", o->pitch_deg, "Camera pitch down (eta^m), degrees")
      ->capture_default_str();
  cmd->add_option("--max-depth", o->max_depth_m, "The camera's own maximum depth, m")
      ->capture_default_str();
  cmd->add_option("--noise-seed", o->noise_seed, "Add stereo-like depth noise with this seed");
  cmd->add_flag("--ids", o->ids, "Also write PREFIX_ids.png (16-bit object id + 1, 0 = nothing)");
  cmd->callback([o, &run] { run = [o] { return run_render(*o); }; });
}

}  // namespace vsep::cli
