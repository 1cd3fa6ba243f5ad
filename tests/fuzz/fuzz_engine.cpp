// Fuzz target: Engine::integrate and Engine::plan on a sequence of camera frames and plan
// requests built from the input: images of random sizes and types (sizes that disagree with
// the intrinsics among them), NaN, inf, negative and huge depths, poses that are not finite
// or not rigid, extreme intrinsics, stamps out of order, a caller's saliency image of the
// wrong size, and states outside the bounds.
// Contract (engine.hpp): neither call throws; a bad frame is rejected with a status and
// changes nothing; kInternalError (a bug, by its definition) does not happen; a plan returns
// a path that starts at the requested state.

#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "fuzz_support.hpp"
#include "vsep/engine.hpp"

namespace {

using vsep::fuzz::any_double;

float any_depth(uint8_t b) {
  if (b < 200) return static_cast<float>(b) * 0.03f;  // 0 (no return) to 6 m
  switch (b % 8) {
    case 0:
      return std::numeric_limits<float>::quiet_NaN();
    case 1:
      return std::numeric_limits<float>::infinity();
    case 2:
      return -std::numeric_limits<float>::infinity();
    case 3:
      return -1.0f;
    case 4:
      return 1e30f;
    case 5:
      return std::numeric_limits<float>::denorm_min();
    case 6:
      return 1e-6f;
    default:
      return std::numeric_limits<float>::max();
  }
}

vsep::Pose any_pose(FuzzedDataProvider& in) {
  const vsep::State4 s{{any_double(in, 2.0), any_double(in, 2.0), any_double(in, 1.0)},
                       any_double(in, 3.0)};
  vsep::Pose T = vsep::body_pose(s) * vsep::camera_mount(in.ConsumeFloatingPointInRange(-1.0, 1.0));
  if (in.ConsumeIntegralInRange<int>(0, 7) == 0)  // not rigid, or not finite
    T.matrix()(in.ConsumeIntegralInRange<int>(0, 2), in.ConsumeIntegralInRange<int>(0, 3)) =
        any_double(in, 1.0);
  return T;
}

vsep::CameraFrame any_frame(FuzzedDataProvider& in, double& stamp) {
  vsep::CameraFrame f;
  const int w = in.ConsumeIntegralInRange<int>(0, 48), h = in.ConsumeIntegralInRange<int>(0, 36);
  if (in.ConsumeIntegralInRange<int>(0, 5) == 0) {
    f.K = {any_double(in, 30.0),
           any_double(in, 30.0),
           any_double(in, 20.0),
           any_double(in, 15.0),
           in.ConsumeIntegralInRange<int>(-2, 64),
           in.ConsumeIntegralInRange<int>(-2, 48)};
  } else {
    f.K = {in.ConsumeFloatingPointInRange(1e-3, 200.0),
           in.ConsumeFloatingPointInRange(1e-3, 200.0),
           (w - 1) / 2.0,
           (h - 1) / 2.0,
           w,
           h};
  }
  const int dw =
      in.ConsumeIntegralInRange<int>(0, 9) == 0 ? in.ConsumeIntegralInRange<int>(0, 50) : w;
  const int depth_type = in.ConsumeIntegralInRange<int>(0, 9) == 0 ? CV_16UC1 : CV_32FC1;
  f.depth_m = cv::Mat(h, dw, depth_type, cv::Scalar(0));
  if (depth_type == CV_32FC1)
    for (int v = 0; v < f.depth_m.rows; ++v)
      for (int u = 0; u < f.depth_m.cols; ++u)
        f.depth_m.at<float>(v, u) = any_depth(in.ConsumeIntegral<uint8_t>());
  const int colour_type = in.ConsumeIntegralInRange<int>(0, 9) == 0 ? CV_8UC1 : CV_8UC3;
  f.bgr = cv::Mat(h, w, colour_type, cv::Scalar::all(0));
  const std::vector<uint8_t> px = in.ConsumeBytes<uint8_t>(f.bgr.total() * f.bgr.elemSize());
  std::copy(px.begin(), px.end(), f.bgr.data);
  if (in.ConsumeIntegralInRange<int>(0, 3) == 0) {  // the caller's own saliency image
    const int sw = in.ConsumeBool() ? w : in.ConsumeIntegralInRange<int>(0, 50);
    f.saliency = cv::Mat(h, sw, in.ConsumeBool() ? CV_8UC1 : CV_32FC1,
                         cv::Scalar::all(in.ConsumeIntegral<uint8_t>()));
  }
  f.T_W_C = any_pose(in);
  stamp += in.ConsumeIntegralInRange<int>(0, 9) == 0 ? any_double(in, 1.0) : 0.25;
  f.stamp_s = stamp;
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vsep;
  FuzzedDataProvider in(data, size);
  EngineConfig config;
  config.map.resolution_m = 0.2;
  config.map.bounds = {{0.0, 0.0, 0.0}, {4.0, 3.0, 2.0}};
  config.map.max_memory_bytes = std::size_t{64} << 20;
  config.threads = 1;
  config.planner.exploration.n_min = in.ConsumeIntegralInRange<int>(1, 15);
  config.planner.exploration.n_max =
      in.ConsumeIntegralInRange<int>(config.planner.exploration.n_min, 40);
  config.planner.saliency.n_max = in.ConsumeIntegralInRange<int>(1, 60);
  config.planner.mode = in.ConsumeBool() ? PlannerMode::kVsep : PlannerMode::kNbvp;
  config.planner.seed = in.ConsumeIntegral<uint64_t>();
  Engine engine(config);
  double stamp = 0.0;
  for (int op = 0; op < 8 && in.remaining_bytes() > 0; ++op) {
    if (in.ConsumeIntegralInRange<int>(0, 2) != 0) {
      const FrameResult r = engine.integrate(any_frame(in, stamp));
      if (r.status == FrameStatus::kInternalError)
        vsep::fuzz::finding("integrate: kInternalError: " + r.message);
    } else {
      PlanRequest q;
      q.state = {{any_double(in, 2.0), any_double(in, 1.5), any_double(in, 1.0)},
                 any_double(in, 3.0)};
      q.stamp_s = in.ConsumeBool() ? any_double(in, 10.0) : stamp;
      const auto deadline =
          SteadyClock::now() + std::chrono::milliseconds(in.ConsumeIntegralInRange<int>(0, 30));
      const PlanResult r = engine.plan(q, deadline);
      if (r.status == PlanStatus::kInternalError)
        vsep::fuzz::finding("plan: kInternalError: " + r.message);
      if (r.has_path() && r.path.front().position != q.state.position)
        vsep::fuzz::finding("plan: the path does not start at the requested state");
    }
  }
  return 0;
}
