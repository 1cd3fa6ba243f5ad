#include "vsep/sim/camera.hpp"

#include <cmath>
#include <stdexcept>

namespace vsep::sim {

const char* to_string(SaliencySource s) {
  switch (s) {
    case SaliencySource::kModel:
      return "model";
    case SaliencySource::kSceneLabels:
      return "scene_labels";
  }
  return "unknown";
}

DepthNoiseConfig stereo_noise(uint64_t seed) {
  DepthNoiseConfig n;
  n.sigma_0_m = 0.005;
  n.sigma_per_m2 = 0.002;
  n.dropout_probability = 0.01;
  n.seed = seed;
  return n;
}

void CameraConfig::validate() const {
  if (!intrinsics.valid())
    throw std::invalid_argument(
        "CameraConfig.intrinsics must have finite values, fx, fy > 0 and a size > 0");
  if (!std::isfinite(render_scale) || render_scale <= 0.0 || render_scale > 4.0)
    throw std::invalid_argument("CameraConfig.render_scale must be in (0, 4]");
  if (!intrinsics.scaled(render_scale).valid())
    throw std::invalid_argument("CameraConfig.render_scale gives an empty image");
  if (!std::isfinite(pitch_down_rad) || std::abs(pitch_down_rad) >= std::numbers::pi / 2)
    throw std::invalid_argument(
        "CameraConfig.pitch_down_rad must be finite and within (-pi/2, pi/2)");
  try {
    render.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("CameraConfig.render: ") + e.what());
  }
}

SimCamera::SimCamera(const World& world, const CameraConfig& config)
    : world_(world), config_(config) {
  config_.validate();
  K_ = config_.intrinsics.scaled(config_.render_scale);
  T_B_C_ = camera_mount(config_.pitch_down_rad);
}

RenderedView SimCamera::render(const Pose& T_W_C, bool with_object_ids,
                               uint64_t frame_index) const {
  if (!is_finite(T_W_C)) throw std::invalid_argument("SimCamera::render: T_W_C is not finite");
  return render_rgbd(world_.scene(), K_, T_W_C, config_.render, frame_index, with_object_ids);
}

CameraFrame SimCamera::capture(const State4& xi, double stamp_s, uint64_t frame_index) const {
  CameraFrame f;
  f.K = K_;
  f.T_W_C = T_W_C(xi);
  f.stamp_s = stamp_s;
  const bool labels = config_.saliency_source == SaliencySource::kSceneLabels;
  RenderedView view = render(f.T_W_C, labels, frame_index);
  f.bgr = std::move(view.bgr);
  f.depth_m = std::move(view.depth_m);
  if (labels) {
    f.saliency.create(view.object_ids.size(), CV_8UC1);
    for (int y = 0; y < view.object_ids.rows; ++y) {
      const int32_t* id = view.object_ids.ptr<int32_t>(y);
      uint8_t* s = f.saliency.ptr<uint8_t>(y);
      for (int x = 0; x < view.object_ids.cols; ++x)
        s[x] = id[x] >= 0 && world_.is_salient(static_cast<uint32_t>(id[x])) ? 255 : 0;
    }
  }
  return f;
}

}  // namespace vsep::sim
