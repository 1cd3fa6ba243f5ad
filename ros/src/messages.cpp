#include "vsep/ros1/messages.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "vsep/io/map_export.hpp"

namespace vsep::ros1 {
namespace {

namespace enc {  // sensor_msgs/image_encodings.h's names
const std::string RGB8 = "rgb8", BGR8 = "bgr8", MONO8 = "mono8", MONO16 = "mono16";
const std::string RGBA8 = "rgba8", BGRA8 = "bgra8";
const std::string TYPE_8UC1 = "8UC1", TYPE_16UC1 = "16UC1", TYPE_32FC1 = "32FC1";
}  // namespace enc

/// A view of msg's pixels as a Mat of `type` (rows of msg.step bytes), after checking the
/// sizes; the data stay in the message.
cv::Mat view(const ImageMsg& msg, int type) {
  const std::size_t pixel = CV_ELEM_SIZE(type);
  if (msg.width == 0 || msg.height == 0)
    throw MessageError("the image is empty (" + std::to_string(msg.width) + "x" +
                       std::to_string(msg.height) + ")");
  if (msg.step % CV_ELEM_SIZE1(type) != 0)
    throw MessageError("step " + std::to_string(msg.step) + " is not a multiple of the " +
                       std::to_string(CV_ELEM_SIZE1(type)) + "-byte channel");
  if (msg.step < msg.width * pixel)
    throw MessageError("step " + std::to_string(msg.step) + " is less than width x " +
                       std::to_string(pixel) + " bytes");
  if (msg.data.size() < static_cast<std::size_t>(msg.step) * msg.height)
    throw MessageError("the data hold " + std::to_string(msg.data.size()) + " bytes, step x " +
                       "height needs " + std::to_string(std::size_t{msg.step} * msg.height));
  return cv::Mat(static_cast<int>(msg.height), static_cast<int>(msg.width), type,
                 const_cast<uint8_t*>(msg.data.data()), msg.step);
}

bool host_is_big_endian() {
  const uint16_t one = 1;
  uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

/// A copy of `m` with the bytes of each element reversed (the other byte order).
cv::Mat swapped(const cv::Mat& m) {
  cv::Mat out = m.clone();
  const int n = static_cast<int>(out.elemSize());
  for (int r = 0; r < out.rows; ++r) {
    uint8_t* p = out.ptr<uint8_t>(r);
    for (int c = 0; c < out.cols; ++c, p += n)
      std::reverse(p, p + n);
  }
  return out;
}

}  // namespace

double to_seconds(int64_t ns) {
  return static_cast<double>(ns) / 1e9;
}

int64_t to_ns(double s) {
  if (!(s > 0.0) || !std::isfinite(s) || s > 4.0e9)
    throw MessageError("time " + std::to_string(s) + " s is not a ROS 1 time (0 < t < 4e9 s)");
  return std::llround(s * 1e9);
}

cv::Mat depth_metres(const ImageMsg& msg) {
  const bool swap = (msg.is_bigendian != 0) != host_is_big_endian();
  if (msg.encoding == enc::TYPE_16UC1 || msg.encoding == enc::MONO16) {
    const cv::Mat mm = view(msg, CV_16UC1);
    cv::Mat m;  // one pass over the pixels unless the byte order must be swapped first
    (swap ? swapped(mm) : mm).convertTo(m, CV_32FC1, 0.001);
    return m;
  }
  if (msg.encoding == enc::TYPE_32FC1) {
    const cv::Mat m = view(msg, CV_32FC1);
    return swap ? swapped(m) : m.clone();
  }
  throw MessageError("depth encoding '" + msg.encoding +
                     "' is not one vsep reads (16UC1 in millimetres, 32FC1 in metres)");
}

cv::Mat colour_bgr(const ImageMsg& msg) {
  if (msg.encoding == enc::BGR8) return view(msg, CV_8UC3).clone();
  cv::Mat out;
  if (msg.encoding == enc::RGB8) {
    cv::cvtColor(view(msg, CV_8UC3), out, cv::COLOR_RGB2BGR);
    return out;
  }
  if (msg.encoding == enc::MONO8) {
    cv::cvtColor(view(msg, CV_8UC1), out, cv::COLOR_GRAY2BGR);
    return out;
  }
  if (msg.encoding == enc::RGBA8 || msg.encoding == enc::BGRA8) {  // the alpha is dropped
    cv::cvtColor(view(msg, CV_8UC4), out,
                 msg.encoding == enc::RGBA8 ? cv::COLOR_RGBA2BGR : cv::COLOR_BGRA2BGR);
    return out;
  }
  throw MessageError("colour encoding '" + msg.encoding +
                     "' is not one vsep reads (rgb8, bgr8, mono8, rgba8, bgra8)");
}

cv::Mat mono8(const ImageMsg& msg) {
  if (msg.encoding != enc::MONO8 && msg.encoding != enc::TYPE_8UC1)
    throw MessageError("encoding '" + msg.encoding + "' is not mono8");
  return view(msg, CV_8UC1).clone();
}

PinholeIntrinsics intrinsics(const CameraInfoMsg& msg, bool allow_distortion) {
  PinholeIntrinsics K;
  K.fx = msg.K[0];
  K.fy = msg.K[4];
  K.cx = msg.K[2];
  K.cy = msg.K[5];
  K.width = static_cast<int>(msg.width);
  K.height = static_cast<int>(msg.height);
  if (!K.valid() || msg.width > 100000 || msg.height > 100000)
    throw MessageError("K = [" + std::to_string(msg.K[0]) + " . " + std::to_string(msg.K[2]) +
                       "; . " + std::to_string(msg.K[4]) + " " + std::to_string(msg.K[5]) +
                       "] for " + std::to_string(msg.width) + "x" + std::to_string(msg.height) +
                       " is not a pinhole camera (fx, fy > 0, a size > 0)");
  const bool distorted = std::any_of(msg.D.begin(), msg.D.end(), [](double d) { return d != 0.0; });
  if (distorted && !allow_distortion)
    throw MessageError("the camera has a non-zero distortion (" + msg.distortion_model +
                       "); vsep needs rectified images (their camera_info has D = 0), or "
                       "--assume-rectified if these are");
  return K;
}

Pose pose(const TransformMsg& t) {
  const Eigen::Quaterniond& q = t.rotation;
  if (!t.translation.allFinite() || !q.coeffs().allFinite())
    throw MessageError("the transform is not finite");
  const double n = q.squaredNorm();
  if (!(n > 0.5 && n < 2.0))
    throw MessageError("the rotation is not a unit quaternion (|q|^2 = " + std::to_string(n) + ")");
  return pose_from(t.translation, q);
}

ImageMsg image(const cv::Mat& m, const Header& header) {
  ImageMsg msg;
  msg.header = header;
  msg.height = static_cast<uint32_t>(m.rows);
  msg.width = static_cast<uint32_t>(m.cols);
  switch (m.type()) {
    case CV_32FC1:
      msg.encoding = enc::TYPE_32FC1;
      break;
    case CV_8UC3:
      msg.encoding = enc::BGR8;
      break;
    case CV_8UC1:
      msg.encoding = enc::MONO8;
      break;
    default:
      throw MessageError("image of OpenCV type " + std::to_string(m.type()) +
                         " has no ROS encoding here (CV_32FC1, CV_8UC3, CV_8UC1)");
  }
  msg.is_bigendian = host_is_big_endian() ? 1 : 0;
  msg.step = static_cast<uint32_t>(m.cols * m.elemSize());
  msg.data.resize(std::size_t{msg.step} * msg.height);
  for (int r = 0; r < m.rows; ++r)
    std::memcpy(msg.data.data() + std::size_t{msg.step} * static_cast<std::size_t>(r), m.ptr(r),
                msg.step);
  return msg;
}

CameraInfoMsg camera_info(const PinholeIntrinsics& K, const Header& header) {
  CameraInfoMsg msg;
  msg.header = header;
  msg.width = static_cast<uint32_t>(K.width);
  msg.height = static_cast<uint32_t>(K.height);
  msg.distortion_model = "plumb_bob";
  msg.D = {0.0, 0.0, 0.0, 0.0, 0.0};
  msg.K = {K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0};
  return msg;
}

std::vector<CubeListMsg> map_markers(const VoxelGrid& grid, const Header& header) {
  const VoxelState states[] = {VoxelState::kOccupiedNormal, VoxelState::kOccupiedSalient,
                               VoxelState::kOccupiedInhibited};
  std::vector<CubeListMsg> out;
  for (int i = 0; i < 3; ++i) {
    CubeListMsg m;
    m.header = header;
    m.ns = "vsep_map";
    m.id = i;
    m.scale = grid.resolution();
    const io::Rgb8 c = *io::voxel_colour(states[i]);
    m.rgba = {static_cast<float>(c.r) / 255.0f, static_cast<float>(c.g) / 255.0f,
              static_cast<float>(c.b) / 255.0f, 1.0f};
    out.push_back(m);
  }
  grid.for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
    if (!is_occupied(s) || !grid.in_bounds(k)) return;
    const std::size_t i = s == VoxelState::kOccupiedSalient     ? 1
                          : s == VoxelState::kOccupiedInhibited ? 2
                                                                : 0;
    out[i].points.push_back(grid.center_of(k));
  });
  return out;
}

}  // namespace vsep::ros1
