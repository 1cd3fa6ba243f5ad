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
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <utility>
#include <vector>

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

/// The record structure of a bag file (format 2.0), checked before rosbag opens it. rosbag
/// trusts the lengths it reads: a record that claims 4 GB makes it allocate 4 GB, and an index
/// position inside a record makes it read lengths out of message data. So every record must
/// lie inside the file (rosbag then allocates at most the file's size for one), the bag
/// header's index position and each chunk-info's chunk position must start a record (of the
/// right kind), and a chunk's uncompressed size must be within kMaxChunkBytes (and equal its
/// stored size when it is not compressed). Facts of the format (ROS wiki, Bags/Format/2.0):
/// "#ROSBAG V2.0\n", then records of a header (uint32 length, then fields each of a uint32
/// length and "name=value") and data (uint32 length, bytes); the field "op" gives the kind.
/// The records inside an uncompressed chunk are checked the same way; inside a bz2 or lz4
/// chunk they are not (that would mean decompressing every chunk twice), so a crafted
/// compressed chunk still reaches rosbag's own parser, which does not check its field lengths.
/// Throws BagError naming the byte offset.
constexpr uint64_t kMaxChunkBytes = uint64_t{512} << 20;  // rosbag writes 768 KiB chunks

void check_bag_structure(const std::string& path) {
  // Record headers are read and data skipped, except connection records and uncompressed
  // chunks (whose records are checked too): a bag as `rosbag record` writes it by default
  // (uncompressed) is read once here before rosbag reads it.
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  const uint64_t file_size = std::filesystem::file_size(path, ec);
  if (!in || ec) throw BagError(path + ": cannot open the bag");
  auto read_at = [&](uint64_t at, std::size_t n) {
    std::string b(n, '\0');
    in.seekg(static_cast<std::streamoff>(at));
    in.read(b.data(), static_cast<std::streamsize>(n));
    if (!in) throw BagError(path + ": cannot read the bag at byte " + std::to_string(at));
    return b;
  };
  const std::string magic = "#ROSBAG V2.0\n";
  if (file_size < magic.size() || read_at(0, magic.size()) != magic)
    throw BagError(path +
                   ": not a ROS 1 bag of format 2.0 (it does not start with '#ROSBAG V2.0')");
  auto u32 = [](const std::string& b, std::size_t at) {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i)
      v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(i)]);
    return v;
  };
  auto corrupt = [&](uint64_t at, const std::string& why) {
    return BagError(path + ": corrupt bag at byte " + std::to_string(at) + ": " + why +
                    " (a bag cut short, e.g. by a crash while recording, has no index; "
                    "`rosbag reindex` rebuilds it)");
  };
  struct Fields {
    std::map<std::string, std::string> f;
    uint64_t integer(const std::string& k) const {  // little-endian, 1 to 8 bytes
      const auto it = f.find(k);
      if (it == f.end() || it->second.empty() || it->second.size() > 8) return ~uint64_t{0};
      uint64_t v = 0;
      for (std::size_t i = it->second.size(); i-- > 0;)
        v = (v << 8) | static_cast<unsigned char>(it->second[i]);
      return v;
    }
  };
  // A list of fields (a record header, or a connection record's data): each a uint32 length
  // and "name=value", all inside b[begin, end); `at0` is b's offset in the file.
  auto fields = [&](const std::string& b, std::size_t begin, std::size_t end, uint64_t at0) {
    Fields h;
    for (std::size_t at = begin; at < end;) {
      if (end - at < 4) throw corrupt(at0 + at, "a header field cut short");
      const uint64_t len = u32(b, at);
      if (len > end - at - 4) throw corrupt(at0 + at, "a header field longer than its header");
      const std::string field = b.substr(at + 4, static_cast<std::size_t>(len));
      const std::size_t eq = field.find('=');
      if (eq == std::string::npos) throw corrupt(at0 + at, "a header field without '='");
      h.f[field.substr(0, eq)] = field.substr(eq + 1);
      at += 4 + static_cast<std::size_t>(len);
    }
    return h;
  };
  // The records of an uncompressed chunk's data (messages and connections, which rosbag
  // parses from its buffer as it parses the file's): each inside the chunk.
  auto check_chunk_records = [&](const std::string& b, uint64_t at0) {
    for (std::size_t at = 0; at < b.size();) {
      const std::size_t left = b.size() - at;
      if (left < 8) throw corrupt(at0 + at, "a record cut short inside its chunk");
      const uint64_t hl = u32(b, at);
      if (hl > left - 8) throw corrupt(at0 + at, "a record header longer than its chunk");
      const Fields h = fields(b, at + 4, at + 4 + static_cast<std::size_t>(hl), at0);
      const std::size_t d = at + 4 + static_cast<std::size_t>(hl);
      const uint64_t dl = u32(b, d);
      if (dl > b.size() - d - 4) throw corrupt(at0 + d, "record data longer than its chunk");
      if (h.integer("op") == 0x07)
        (void)fields(b, d + 4, d + 4 + static_cast<std::size_t>(dl), at0);
      at = d + 4 + static_cast<std::size_t>(dl);
    }
  };
  std::map<uint64_t, int> records;  // offset -> op
  uint64_t index_pos = 0;
  bool encrypted = false;
  std::vector<std::pair<uint64_t, uint64_t>> chunk_refs;  // (where named, chunk_pos)
  uint64_t pos = magic.size();
  while (pos < file_size) {
    const uint64_t left = file_size - pos;
    if (left < 4) throw corrupt(pos, "a record cut short");
    const uint64_t header_len = u32(read_at(pos, 4), 0);
    if (header_len > left - 4)
      throw corrupt(pos, "a record header of " + std::to_string(header_len) + " bytes, " +
                             std::to_string(left - 4) + " left in the file");
    if (left - 4 - header_len < 4) throw corrupt(pos, "a record without its data length");
    // The header and the data length after it.
    const std::string hb = read_at(pos + 4, static_cast<std::size_t>(header_len) + 4);
    const Fields h = fields(hb, 0, static_cast<std::size_t>(header_len), pos + 4);
    const uint64_t data_at = pos + 4 + header_len;
    const uint64_t data_len = u32(hb, static_cast<std::size_t>(header_len));
    if (data_len > file_size - data_at - 4)
      throw corrupt(data_at, "record data of " + std::to_string(data_len) + " bytes, " +
                                 std::to_string(file_size - data_at - 4) + " left in the file");
    const uint64_t op = h.integer("op");
    if (op > 0xff) throw corrupt(pos, "a record without its 'op' field");
    records[pos] = static_cast<int>(op);
    if (op == 0x03) {  // the bag header
      index_pos = h.integer("index_pos");
      // Not indexed (a recording cut short): rosbag reads nothing further and says so
      // itself. Encrypted (rosbag's encryptor plugins): the chunks and connection records
      // hold ciphertext, so only the outer records are checked.
      if (index_pos == 0) return;
      encrypted = h.f.count("encryptor") > 0;
    } else if (op == 0x05 && !encrypted) {  // a chunk
      const uint64_t size = h.integer("size");
      const auto c = h.f.find("compression");
      if (c == h.f.end()) throw corrupt(pos, "a chunk without its compression");
      if (size > kMaxChunkBytes)
        throw corrupt(pos, "a chunk of " + std::to_string(size) +
                               " bytes uncompressed (vsep "
                               "reads chunks of up to " +
                               std::to_string(kMaxChunkBytes) + ")");
      if (c->second == "none" && size != data_len)
        throw corrupt(pos, "an uncompressed chunk whose size (" + std::to_string(size) +
                               ") is not its length (" + std::to_string(data_len) + ")");
      // Inside a compressed chunk rosbag's own parsing is trusted (see check_bag_structure).
      if (c->second == "none")
        check_chunk_records(read_at(data_at + 4, static_cast<std::size_t>(data_len)), data_at + 4);
    } else if (op == 0x07 && !encrypted) {  // a connection: its data are a field list too
      (void)fields(read_at(data_at + 4, static_cast<std::size_t>(data_len)), 0,
                   static_cast<std::size_t>(data_len), data_at + 4);
    } else if (op == 0x06) {  // a chunk info
      chunk_refs.emplace_back(pos, h.integer("chunk_pos"));
    }
    pos = data_at + 4 + data_len;
  }
  if (records.empty() || records.begin()->second != 0x03)
    throw corrupt(magic.size(), "the bag header record is missing");
  // (index_pos 0 returned above; at the end of the file: an empty bag, no index records.)
  if (index_pos != file_size && records.find(index_pos) == records.end())
    throw corrupt(index_pos, "the index does not start a record");
  for (const auto& [at, chunk_pos] : chunk_refs) {
    const auto it = records.find(chunk_pos);
    if (it == records.end() || it->second != 0x05)
      throw corrupt(
          at, "a chunk index names byte " + std::to_string(chunk_pos) + ", which is not a chunk");
  }
}

}  // namespace

struct BagReader::Impl {
  rosbag::Bag bag;
  std::string path;
};

BagReader::BagReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  check_bag_structure(path);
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
