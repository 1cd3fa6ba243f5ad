#include "vsep/engine/perception.hpp"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>

#include "stopwatch.hpp"

namespace vsep {
namespace {

using Clock = std::chrono::steady_clock;

using detail::ms_since;

FrameResult rejected(FrameStatus s, std::string message) {
  FrameResult r;
  r.status = s;
  r.message = std::move(message);
  return r;
}

/// Integration validates its input before touching the grid, so each of its rejections is
/// a rejected frame (map unchanged); a config error cannot happen after validate().
FrameStatus frame_status(IntegrationStatus s) {
  switch (s) {
    case IntegrationStatus::kOk:
      return FrameStatus::kOk;
    case IntegrationStatus::kInvalidPose:
      return FrameStatus::kInvalidPose;
    case IntegrationStatus::kInvalidIntrinsics:
      return FrameStatus::kInvalidIntrinsics;
    case IntegrationStatus::kInvalidImage:
      return FrameStatus::kInvalidImage;
    case IntegrationStatus::kMemoryCapExceeded:
      return FrameStatus::kMemoryCapExceeded;
    case IntegrationStatus::kInvalidConfig:
      break;
  }
  return FrameStatus::kInternalError;
}

/// The message of a caught exception.
std::string what(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return x.what();
  } catch (...) {
    return "unknown exception";
  }
}

const PerceptionConfig& validated(const PerceptionConfig& c) {
  validate(c);
  return c;
}

}  // namespace

SaliencyConfig model_config(const PerceptionConfig& c) {
  SaliencyConfig s = c.saliency;
  s.processing_scale = std::min(1.0, c.saliency.processing_scale / c.render_scale);
  return s;
}

void validate(const PerceptionConfig& c) {
  validate(c.map);
  validate(c.saliency_mapping);
  validate(c.saliency);
  if (!std::isfinite(c.render_scale) || c.render_scale <= 0.0)
    throw std::invalid_argument("PerceptionConfig: render_scale must be finite and > 0");
  const IntegrationConfig& i = c.integration;
  if (!std::isfinite(i.max_range_m) || i.max_range_m <= 0.0)
    throw std::invalid_argument("PerceptionConfig: integration.max_range_m must be > 0");
  if (!std::isfinite(i.min_range_m) || i.min_range_m < 0.0 || i.min_range_m >= i.max_range_m)
    throw std::invalid_argument(
        "PerceptionConfig: integration.min_range_m must be finite, >= 0 and < max_range_m");
  if (i.pixel_stride < 1)
    throw std::invalid_argument("PerceptionConfig: integration.pixel_stride must be >= 1");
}

const char* to_string(FrameStatus s) {
  switch (s) {
    case FrameStatus::kOk:
      return "ok";
    case FrameStatus::kInvalidPose:
      return "invalid pose";
    case FrameStatus::kInvalidStamp:
      return "invalid stamp";
    case FrameStatus::kInvalidIntrinsics:
      return "invalid intrinsics";
    case FrameStatus::kInvalidImage:
      return "invalid image";
    case FrameStatus::kMemoryCapExceeded:
      return "memory cap exceeded";
    case FrameStatus::kInternalError:
      return "internal error";
  }
  return "?";
}

Perception::Perception(const PerceptionConfig& config)
    : config_(validated(config)),
      grid_(config.map),
      scene_(std::make_unique<MapScene>(config.scene)),
      model_(model_config(config)),
      clock_(config.saliency_mapping.clock_unit) {
  scene_->build(grid_);
}

Perception::~Perception() = default;
Perception::Perception(Perception&&) noexcept = default;
Perception& Perception::operator=(Perception&&) noexcept = default;

void Perception::reset_map(VoxelGrid grid, const IorClockState& clock) {
  const GridConfig& g = grid.config();
  if (g.resolution_m != config_.map.resolution_m)
    throw std::invalid_argument(
        "Perception::reset_map: the map's resolution " + std::to_string(g.resolution_m) +
        " m differs from map.resolution_m " + std::to_string(config_.map.resolution_m) + " m");
  if (g.bounds.min != config_.map.bounds.min || g.bounds.max != config_.map.bounds.max)
    throw std::invalid_argument("Perception::reset_map: the map's bounds differ from map.bounds");
  IorClock resumed(config_.saliency_mapping.clock_unit, clock);  // validates the state
  // A build that throws leaves the map, the clock and the saliency image as they were, but
  // not the scene (MapScene::build starts by clearing it): the next accepted frame rebuilds
  // it from the kept map.
  try {
    before_step("scene");
    scene_->build(grid);
  } catch (...) {
    scene_stale_ = true;
    throw;
  }
  scene_stale_ = false;
  config_.map = g;
  grid_ = std::move(grid);
  clock_ = resumed;
  saliency_ = cv::Mat();
}

namespace {
constexpr double kMaxCameraDistanceM = 1e6;
constexpr double kMaxRaySlope = 1e4;
}  // namespace

FrameResult Perception::integrate(const CameraFrame& f) {
  const auto t0 = Clock::now();
  // Validate everything first: a rejected frame changes nothing.
  if (!is_finite(f.T_W_C))
    return rejected(FrameStatus::kInvalidPose, "T_W_C has non-finite entries");
  if (!std::isfinite(f.stamp_s)) return rejected(FrameStatus::kInvalidStamp, "stamp is not finite");
  if (const IorClockState c = clock_.state(); c.frames > 0 && f.stamp_s <= c.last_stamp_s)
    return rejected(FrameStatus::kInvalidStamp, "stamp " + std::to_string(f.stamp_s) +
                                                    " s is not later than the previous frame's " +
                                                    std::to_string(c.last_stamp_s) + " s");
  // The ray caster works in floats: a camera beyond ±1e6 m, or a pixel whose ray leaves the
  // optical axis by more than 1e4 (a field of view within 0.01 deg of 180), has no ray it
  // can cast (Embree asserts on them). Poses in a global frame (UTM northings reach 1e7 m,
  // where a float resolves 1 m) must be given in a local frame near the map.
  if (f.T_W_C.translation().cwiseAbs().maxCoeff() > kMaxCameraDistanceM)
    return rejected(FrameStatus::kInvalidPose, "the camera is more than 1e6 m from the origin");
  if (!f.K.valid())
    return rejected(FrameStatus::kInvalidIntrinsics, "intrinsics are not finite or not positive");
  {
    const double sx = std::max(std::abs(f.K.cx), std::abs(f.K.width - 1 - f.K.cx)) / f.K.fx;
    const double sy = std::max(std::abs(f.K.cy), std::abs(f.K.height - 1 - f.K.cy)) / f.K.fy;
    if (!(sx <= kMaxRaySlope && sy <= kMaxRaySlope))
      return rejected(FrameStatus::kInvalidIntrinsics,
                      "a pixel's ray is more than 1e4 times as far off the optical axis as along "
                      "it (focal lengths too small for the image)");
  }
  const cv::Size size(f.K.width, f.K.height);
  if (f.bgr.empty() || f.bgr.type() != CV_8UC3 || f.bgr.size() != size)
    return rejected(FrameStatus::kInvalidImage,
                    "colour image must be CV_8UC3 of the intrinsics' size");
  if (f.depth_m.empty() || f.depth_m.type() != CV_32FC1 || f.depth_m.size() != size)
    return rejected(FrameStatus::kInvalidImage,
                    "depth image must be CV_32FC1 of the intrinsics' size");

  if (!f.saliency.empty() && (f.saliency.type() != CV_8UC1 || f.saliency.size() != size))
    return rejected(FrameStatus::kInvalidImage,
                    "a supplied saliency image must be CV_8UC1 of the intrinsics' size");

  FrameResult r;
  // 1-3. The saliency image touches no map state, so it is computed while the depth is
  // integrated and the scene updated (both steps are thread-count independent, so running
  // them side by side changes no result). The model cannot reject the frame validated above
  // (a non-empty CV_8UC3 image); should it still fail, the frame's occupancy stands and the
  // failure is reported as the projection's is, below. An exception from the model is held
  // until integration has finished: thrown inside parallel_invoke it would cancel the
  // integration task part-way through.
  cv::Mat saliency;
  SaliencyStatus model_status = SaliencyStatus::kOk;
  std::exception_ptr model_error, scene_error;
  tbb::parallel_invoke(
      [&] {
        const auto t = Clock::now();
        try {
          before_step("model");
          // A supplied image is the caller's; last_saliency() keeps a copy.
          if (!f.saliency.empty())
            saliency = f.saliency.clone();
          else
            model_status = model_.compute(f.bgr, saliency);
        } catch (...) {
          model_error = std::current_exception();
        }
        r.timings.saliency_ms = ms_since(t);
      },
      [&] {
        // Integration validates the rest (rigid pose, memory cap) before touching the grid,
        // and applies atomically: an exception from it leaves the grid as it was.
        auto t = Clock::now();
        before_step("integration");
        r.integration = integrate_depth(grid_, f.depth_m, f.K, f.T_W_C, config_.integration);
        r.timings.integration_ms = ms_since(t);
        if (!r.integration.ok()) return;
        // The Embree scene, changed blocks only (all of it after a failed update). The grid
        // has changed now, so an exception is held: the frame must still be accounted for.
        t = Clock::now();
        try {
          before_step("scene");
          if (scene_stale_)
            scene_->build(grid_);
          else
            scene_->update(grid_, r.integration.blocks_changed);
          scene_stale_ = false;
        } catch (...) {
          scene_stale_ = true;
          scene_error = std::current_exception();
        }
        r.timings.scene_ms = ms_since(t);
      });
  if (!r.integration.ok()) {
    if (model_error) std::rethrow_exception(model_error);  // nothing changed: as before
    FrameResult out = rejected(frame_status(r.integration.status),
                               std::string("depth integration: ") + r.integration.message);
    out.integration = std::move(r.integration);
    return out;
  }
  // From here on the frame has been accepted: the map has changed. A step failing below is
  // reported in the frame's status, not thrown.
  r.map_changed = true;
  const std::optional<float> now = clock_.tick(f.stamp_s);  // accepts: the stamp was checked
  r.ior_clock = now.value_or(0.0f);
  const bool model_ok = !model_error && model_status == SaliencyStatus::kOk;
  auto fail = [&r](const std::string& step, const std::string& why,
                   const char* what_stands = "occupancy was updated, saliency was not") {
    if (!r.ok()) return;  // the first failure is the one reported
    r.status = FrameStatus::kInternalError;
    r.message = step + ": " + why + " (" + what_stands + ")";
  };

  // 4. saliency projection, eq. (6)–(7). Its input was validated above (the model returns
  // a CV_8UC1 map of the frame's size), so a rejection here is a bug, reported as such.
  // It needs the scene to match the grid.
  auto t = Clock::now();
  if (scene_error) {
    fail("map scene update", what(scene_error) + "; the scene is rebuilt with the next frame");
  } else if (!model_ok) {
    fail("saliency model", model_error ? what(model_error) : to_string(model_status));
  } else {
    try {
      before_step("projection");
      r.projection = project_saliency(
          grid_, *scene_, SaliencyObservation{saliency, f.K, f.T_W_C, config_.render_scale},
          config_.saliency_mapping, r.ior_clock);
      if (!r.projection.ok()) fail("saliency projection", r.projection.message);
    } catch (...) {
      fail("saliency projection", what(std::current_exception()));
    }
  }
  r.timings.projection_ms = ms_since(t);

  // 5. inhibition of return, eq. (8) as decided in DESIGN.md.
  t = Clock::now();
  try {
    before_step("inhibition");
    r.inhibition = apply_inhibition(grid_, config_.saliency_mapping, r.ior_clock);
  } catch (...) {
    r.inhibition = InhibitionResult{};
    fail("inhibition of return", what(std::current_exception()),
         "occupancy and saliency were updated, inhibition was not");
  }
  r.timings.ior_ms = ms_since(t);

  // S_l of this frame; none when the model failed (the previous one is not this frame's).
  saliency_ = model_ok ? std::move(saliency) : cv::Mat();
  r.explored_fraction = grid_.explored_fraction();
  r.salient_voxels = grid_.salient_voxels().size();
  r.timings.total_ms = ms_since(t0);
  return r;
}

}  // namespace vsep
