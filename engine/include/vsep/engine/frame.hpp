#pragma once
// A camera frame as the simulator produces it and the perception pipeline consumes it.

#include <opencv2/core/mat.hpp>

#include "vsep/kernels/geometry.hpp"

namespace vsep {

/// Colour is CV_8UC3 in OpenCV's BGR order; depth is CV_32FC1 metric z-depth along the
/// optical axis, 0 (or NaN) where there is no return. Both images have the size of K.
/// T_W_C is the pose of the optical camera frame (x right, y down, z forward) in the world.
///
/// `saliency` is optional: a saliency image S_l (CV_8UC1 of the size of K, 0-255 as the
/// model's output) computed by the caller, for a system with its own attention model or for
/// the simulator's ground-truth ablation (sim::SaliencySource::kSceneLabels). When it is
/// non-empty the pipeline uses it instead of running the bottom-up model on `bgr`.
struct CameraFrame {
  cv::Mat bgr;
  cv::Mat depth_m;
  PinholeIntrinsics K;
  Pose T_W_C = Pose::Identity();
  double stamp_s = 0.0;  // simulated (or sensor) time, seconds
  cv::Mat saliency;      // optional S_l, see above
};

}  // namespace vsep
