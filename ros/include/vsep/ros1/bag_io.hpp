#pragma once
// ROS 1 bags through plain structs. ROS 1's message headers do not compile as C++20 (their
// allocators use std::allocator<void>::rebind, which C++20 removed), so the translation units
// that include them (bag_io.cpp, the node's ros_io.cpp) are C++17 and see vsep only through
// this header, which is C++17-clean; everything else in ros/ is C++20 and sees ROS only
// through these structs. Field meanings are the ROS messages' (sensor_msgs/Image,
// sensor_msgs/CameraInfo, geometry_msgs/TransformStamped, nav_msgs/Path,
// visualization_msgs/Marker CUBE_LIST, std_msgs/String). Stamps are nanoseconds.
//
// Errors: BagError, whose message says what failed (rosbag's own text included).
// Threading: a reader or writer is used by one thread at a time.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "vsep/kernels/geometry.hpp"

namespace vsep::ros1 {

class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Header {
  uint32_t seq = 0;
  int64_t stamp_ns = 0;
  std::string frame_id;
};

struct ImageMsg {
  Header header;
  uint32_t width = 0, height = 0, step = 0;
  std::string encoding;
  uint8_t is_bigendian = 0;
  std::vector<uint8_t> data;
};

struct CameraInfoMsg {
  Header header;
  uint32_t width = 0, height = 0;
  std::string distortion_model;
  std::vector<double> D;
  std::array<double, 9> K{};
};

struct TransformMsg {
  Header header;  // the parent frame
  std::string child_frame_id;
  Vec3d translation = Vec3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

struct CubeListMsg {  // a visualization_msgs/Marker of type CUBE_LIST
  Header header;
  std::string ns;
  int32_t id = 0;
  double scale = 0.0;
  std::array<float, 4> rgba{};
  std::vector<Vec3d> points;
};

struct LineListMsg {  // a visualization_msgs/Marker of type LINE_LIST
  Header header;
  std::string ns;
  int32_t id = 0;
  double width = 0.02;
  std::array<float, 4> rgba{};
  std::vector<std::pair<Vec3d, Vec3d>> segments;
};

/// "sensor_msgs/Image" and the others, as bags name them.
inline constexpr const char* kImageType = "sensor_msgs/Image";
inline constexpr const char* kCameraInfoType = "sensor_msgs/CameraInfo";
inline constexpr const char* kTfType = "tf2_msgs/TFMessage";
inline constexpr const char* kStringType = "std_msgs/String";

/// One message of a bag while BagReader::read's callback runs.
class BagMessage {
 public:
  virtual ~BagMessage() = default;
  [[nodiscard]] virtual const std::string& topic() const = 0;
  [[nodiscard]] virtual const std::string& datatype() const = 0;
  [[nodiscard]] virtual int64_t time_ns() const = 0;  // the recording time
  /// The header of a message that starts with one (Image, CameraInfo), without decoding the
  /// rest. Each accessor throws BagError when the message is not of its type.
  [[nodiscard]] virtual Header header() const = 0;
  [[nodiscard]] virtual ImageMsg image() const = 0;
  [[nodiscard]] virtual CameraInfoMsg camera_info() const = 0;
  [[nodiscard]] virtual std::vector<TransformMsg> transforms() const = 0;
  [[nodiscard]] virtual std::string text() const = 0;
};

struct TopicInfo {
  std::string topic, datatype;
  std::size_t messages = 0;
};

class BagReader {
 public:
  explicit BagReader(const std::string& path);  // throws BagError
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;
  /// Every topic, with its type (the first connection's) and message count.
  [[nodiscard]] std::vector<TopicInfo> topics() const;
  /// The messages on `topics` in recording-time order. A read failure (a damaged chunk)
  /// throws BagError naming the topic and time of the last message read.
  void read(const std::vector<std::string>& topics,
            const std::function<void(const BagMessage&)>& callback) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class BagWriter {
 public:
  explicit BagWriter(const std::string& path);  // throws BagError
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;
  // Each is written at its header's stamp (the first transform's, the first marker's).
  void image(const std::string& topic, const ImageMsg& m);
  void camera_info(const std::string& topic, const CameraInfoMsg& m);
  void transforms(const std::string& topic, const std::vector<TransformMsg>& m);
  void path(const std::string& topic, const Header& h, const std::vector<State4>& states);
  void markers(const std::string& topic, const std::vector<CubeListMsg>& m);
  void text(const std::string& topic, int64_t stamp_ns, const std::string& s);
  void close();
  [[nodiscard]] std::size_t messages() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vsep::ros1
