// C++17: includes ROS 1's message headers (see bag_io.hpp).
#include "vsep/ros1/bag_io.hpp"

#include <nav_msgs/Path.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <cstdio>
#include <map>

#include "vsep/ros1/ros_msgs.hpp"

namespace vsep::ros1 {
namespace {

std::string time_text(const ros::Time& t) {
  char b[48];
  std::snprintf(b, sizeof b, "%u.%09u", t.sec, t.nsec);
  return b;
}

class Message final : public BagMessage {
 public:
  explicit Message(const rosbag::MessageInstance& m)
      : m_(m), topic_(m.getTopic()), type_(m.getDataType()) {}
  const std::string& topic() const override { return topic_; }
  const std::string& datatype() const override { return type_; }
  int64_t time_ns() const override { return static_cast<int64_t>(m_.getTime().toNSec()); }
  Header header() const override {
    if (type_ != kImageType && type_ != kCameraInfoType)
      throw BagError(topic_ + ": " + type_ + " has no header here");
    std::vector<uint8_t> buf(m_.size());
    ros::serialization::OStream out(buf.data(), static_cast<uint32_t>(buf.size()));
    m_.write(out);
    ros::serialization::IStream in(buf.data(), static_cast<uint32_t>(buf.size()));
    std_msgs::Header h;
    ros::serialization::deserialize(in, h);
    return plain(h);
  }
  ImageMsg image() const override {  // the instance is ours: its pixels move, not copy
    return plain(std::move(*get<sensor_msgs::Image>(kImageType)));
  }
  CameraInfoMsg camera_info() const override {
    return plain(*get<sensor_msgs::CameraInfo>(kCameraInfoType));
  }
  std::vector<TransformMsg> transforms() const override {
    std::vector<TransformMsg> out;
    // The message must outlive the loop (a range-for does not extend the pointer's life).
    const boost::shared_ptr<tf2_msgs::TFMessage> m = get<tf2_msgs::TFMessage>(kTfType);
    for (const geometry_msgs::TransformStamped& t : m->transforms)
      out.push_back(plain(t));
    return out;
  }
  std::string text() const override { return get<std_msgs::String>(kStringType)->data; }

 private:
  template <class M>
  boost::shared_ptr<M> get(const char* type) const {
    if (type_ != type) throw BagError(topic_ + " holds " + type_ + ", not " + type);
    boost::shared_ptr<M> p = m_.instantiate<M>();
    if (!p) throw BagError(topic_ + ": " + type_ + " of another definition (MD5 sum)");
    return p;
  }
  const rosbag::MessageInstance& m_;
  std::string topic_, type_;
};

}  // namespace

struct BagReader::Impl {
  rosbag::Bag bag;
  std::string path;
};

BagReader::BagReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw BagError(path + ": cannot read the bag: " + e.what() +
                   " (a bag cut short, e.g. by a crash while recording, has no index; "
                   "`rosbag reindex` rebuilds it)");
  }
}

BagReader::~BagReader() = default;

std::vector<TopicInfo> BagReader::topics() const {
  std::map<std::string, TopicInfo> by;
  try {
    rosbag::View all(impl_->bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      TopicInfo& t = by[c->topic];
      t.topic = c->topic;
      if (t.datatype.empty()) t.datatype = c->datatype;
    }
    for (auto& [name, t] : by)
      t.messages = rosbag::View(impl_->bag, rosbag::TopicQuery(name)).size();
  } catch (const rosbag::BagException& e) {
    throw BagError(impl_->path + ": cannot read its index: " + e.what());
  }
  std::vector<TopicInfo> out;
  for (auto& [name, t] : by)
    out.push_back(t);
  return out;
}

void BagReader::read(const std::vector<std::string>& topics,
                     const std::function<void(const BagMessage&)>& callback) const {
  std::string last = "the first message";
  try {
    rosbag::View v(impl_->bag, rosbag::TopicQuery(topics));
    for (const rosbag::MessageInstance& m : v) {
      last = m.getTopic() + " at " + time_text(m.getTime()) + " s";
      callback(Message(m));
    }
  } catch (const rosbag::BagException& e) {
    throw BagError(impl_->path + ": cannot read " + last + ": " + e.what());
  } catch (const ros::serialization::StreamOverrunException& e) {
    throw BagError(impl_->path + ": " + last + " is cut short: " + e.what());
  }
}

struct BagWriter::Impl {
  rosbag::Bag bag;
  std::string path;
  std::size_t messages = 0;
  template <class M>
  void write(const std::string& topic, int64_t ns, const M& m) {
    try {
      bag.write(topic, ros_time(ns), m);
    } catch (const rosbag::BagException& e) {
      throw BagError(path + ": cannot write " + topic + ": " + e.what());
    }
    ++messages;
  }
};

BagWriter::BagWriter(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
  } catch (const rosbag::BagException& e) {
    throw BagError(path + ": cannot write a bag: " + e.what());
  }
}

BagWriter::~BagWriter() {
  try {
    impl_->bag.close();
  } catch (...) {
  }
}

void BagWriter::image(const std::string& topic, const ImageMsg& m) {
  impl_->write(topic, m.header.stamp_ns, to_ros(m));
}

void BagWriter::camera_info(const std::string& topic, const CameraInfoMsg& m) {
  impl_->write(topic, m.header.stamp_ns, to_ros(m));
}

void BagWriter::transforms(const std::string& topic, const std::vector<TransformMsg>& m) {
  if (m.empty()) return;
  tf2_msgs::TFMessage p;
  for (const TransformMsg& t : m)
    p.transforms.push_back(to_ros(t));
  impl_->write(topic, m.front().header.stamp_ns, p);
}

void BagWriter::path(const std::string& topic, const Header& h, const std::vector<State4>& states) {
  impl_->write(topic, h.stamp_ns, path_msg(h, states));
}

void BagWriter::markers(const std::string& topic, const std::vector<CubeListMsg>& m) {
  if (m.empty()) return;
  visualization_msgs::MarkerArray a;
  for (const CubeListMsg& c : m)
    a.markers.push_back(to_ros(c));
  impl_->write(topic, m.front().header.stamp_ns, a);
}

void BagWriter::text(const std::string& topic, int64_t stamp_ns, const std::string& s) {
  std_msgs::String p;
  p.data = s;
  impl_->write(topic, stamp_ns, p);
}

void BagWriter::close() {
  try {
    impl_->bag.close();
  } catch (const rosbag::BagException& e) {
    throw BagError(impl_->path + ": cannot finish the bag: " + e.what());
  }
}

std::size_t BagWriter::messages() const {
  return impl_->messages;
}

}  // namespace vsep::ros1
