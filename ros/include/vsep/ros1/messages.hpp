#pragma once
// ROS 1 messages (as bag_io.hpp's plain structs) to and from vsep's types (vsep_ros1: not part of
// the library; only the `vsep replay` / `vsep run --record-bag` commands and the vsep_ros node link
// it).
//
// Conventions (REP 103 / REP 105, and what depth cameras' aligned topics publish):
//   depth   sensor_msgs/Image "16UC1" (millimetres) or "32FC1" (metres), either byte order;
//           0 (or NaN) is no return. Becomes CV_32FC1 metres, 16UC1 through
//           cv::Mat::convertTo(.., 0.001) as vsep integrate reads 16-bit PNGs in millimetres.
//   colour  "rgb8", "bgr8" or "mono8" (rgba8, bgra8 too), registered to the depth image (same size
//   and
//           intrinsics). Becomes CV_8UC3 BGR.
//   info    sensor_msgs/CameraInfo: K = [fx 0 cx; 0 fy cy; 0 0 1] of the rectified image;
//           a non-zero distortion is refused (the images must be rectified).
//   poses   geometry_msgs/Transform as pose_from(translation, rotation) (kernels/geometry.hpp),
//           the one function the simulator also builds its poses with, so that a recorded
//           transform gives back the pose bit for bit.
// Every function that reads a message throws MessageError with a message that says what is
// wrong; callers add the topic and stamp.

#include <opencv2/core/mat.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "vsep/kernels/geometry.hpp"
#include "vsep/kernels/voxel_grid.hpp"
#include "vsep/ros1/bag_io.hpp"

namespace vsep::ros1 {

class MessageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Seconds of a stamp in nanoseconds, correctly rounded (so exact for the simulator's k / 4 Hz
/// stamps).
[[nodiscard]] double to_seconds(int64_t ns);
/// The nanoseconds nearest to `s` seconds (0 < s < 4e9: ROS 1 times are unsigned and > 0).
[[nodiscard]] int64_t to_ns(double s);

/// Depth in metres (CV_32FC1) from a 16UC1 (mm) or 32FC1 (m) image of either byte order.
[[nodiscard]] cv::Mat depth_metres(const ImageMsg& msg);
/// Colour as CV_8UC3 BGR from rgb8, bgr8 or mono8 (or rgba8, bgra8: the alpha is dropped).
[[nodiscard]] cv::Mat colour_bgr(const ImageMsg& msg);
/// A mono8 image (a saliency image) as CV_8UC1.
[[nodiscard]] cv::Mat mono8(const ImageMsg& msg);
/// The rectified pinhole intrinsics; refuses a non-zero distortion unless allowed.
[[nodiscard]] PinholeIntrinsics intrinsics(const CameraInfoMsg& msg, bool allow_distortion = false);

/// pose_from(translation, rotation) after checking that both are finite and the rotation
/// near unit (0.5 < |q|^2 < 2).
[[nodiscard]] Pose pose(const TransformMsg& t);

/// Images for writing: depth CV_32FC1 as 32FC1, colour CV_8UC3 as bgr8, CV_8UC1 as mono8
/// (little-endian, rows packed).
[[nodiscard]] ImageMsg image(const cv::Mat& m, const Header& header);
/// Zero distortion (plumb_bob), K from the intrinsics.
[[nodiscard]] CameraInfoMsg camera_info(const PinholeIntrinsics& K, const Header& header);
/// The occupied voxels of `grid` inside V^E as one CUBE_LIST marker per state, in the paper's
/// Fig. 6 colours (normal blue, salient orange, inhibited green: ids 0, 1, 2), namespace
/// "vsep_map".
[[nodiscard]] std::vector<CubeListMsg> map_markers(const VoxelGrid& grid, const Header& header);

}  // namespace vsep::ros1
