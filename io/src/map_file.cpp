#include "vsep/io/map_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <span>

namespace vsep::io {
namespace {

static_assert(std::endian::native == std::endian::little, "map files are little-endian");

constexpr char kMagic[8] = {'V', 'S', 'E', 'P', 'M', 'A', 'P', '\0'};
constexpr std::size_t kHeaderSize = 120;
constexpr std::size_t kBlockBytes = 3 * 4 + 8 * 8 + kBlockVoxels * (4 + 4 + 1 + 4 + 2);

uint64_t fnv1a(std::span<const uint8_t> bytes) {
  uint64_t h = 1469598103934665603ULL;
  for (const uint8_t b : bytes) {
    h ^= b;
    h *= 1099511628211ULL;
  }
  return h;
}

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    out.insert(out.end(), p, p + sizeof(T));
  }
  template <class T, std::size_t N>
  void put_array(const std::array<T, N>& a) {
    const auto* p = reinterpret_cast<const uint8_t*>(a.data());
    out.insert(out.end(), p, p + sizeof(T) * N);
  }
  std::vector<uint8_t> out;
};

class Reader {
 public:
  Reader(std::span<const uint8_t> bytes, const std::string& name) : bytes_(bytes), name_(name) {}
  template <class T>
  T get() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T, std::size_t N>
  void get_array(std::array<T, N>& a) {
    need(sizeof(T) * N);
    std::memcpy(a.data(), bytes_.data() + pos_, sizeof(T) * N);
    pos_ += sizeof(T) * N;
  }
  [[nodiscard]] std::size_t pos() const { return pos_; }
  [[noreturn]] void fail(const std::string& what, std::size_t offset) const {
    throw MapFileError(name_ + ": " + what + " at byte offset " + std::to_string(offset));
  }

 private:
  void need(std::size_t n) const {
    if (pos_ + n > bytes_.size()) fail("file is truncated (needs " + std::to_string(n) + " more bytes)", pos_);
  }
  std::span<const uint8_t> bytes_;
  std::string name_;
  std::size_t pos_ = 0;
};

}  // namespace

std::vector<uint8_t> encode_map(const VoxelGrid& grid) {
  const GridConfig& c = grid.config();
  std::vector<uint32_t> order(grid.num_blocks());
  for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return grid.block_key(a) < grid.block_key(b); });

  Writer w;
  w.out.reserve(kHeaderSize + order.size() * kBlockBytes + 8);
  for (const char ch : kMagic) w.put(ch);
  w.put(kMapFormatVersion);
  w.put(static_cast<uint32_t>(kHeaderSize));
  w.put(c.resolution_m);
  for (int a = 0; a < 3; ++a) w.put(c.bounds.min[a]);
  for (int a = 0; a < 3; ++a) w.put(c.bounds.max[a]);
  w.put(c.margin_m);
  w.put(c.occupancy.prob_hit);
  w.put(c.occupancy.prob_miss);
  w.put(c.occupancy.clamp_min);
  w.put(c.occupancy.clamp_max);
  w.put(c.occupancy.occupied_threshold);
  w.put(uint32_t{0});
  w.put(static_cast<uint64_t>(c.max_memory_bytes));
  w.put(static_cast<uint64_t>(order.size()));
  for (const uint32_t i : order) {
    const BlockKey& k = grid.block_key(i);
    const VoxelBlock& b = grid.block(i);
    w.put(k.x);
    w.put(k.y);
    w.put(k.z);
    w.put_array(b.known);
    w.put_array(b.log_odds);
    w.put_array(b.saliency);
    w.put_array(b.saliency_state);
    w.put_array(b.salient_since);
    w.put_array(b.observations);
  }
  w.put(fnv1a(w.out));
  return std::move(w.out);
}

VoxelGrid decode_map(std::span<const uint8_t> bytes, const std::string& name) {
  Reader r(bytes, name);
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    r.fail("not a vsep map file (bad magic)", 0);
  for (std::size_t i = 0; i < sizeof(kMagic); ++i) (void)r.get<char>();
  const auto version = r.get<uint32_t>();
  if (version != kMapFormatVersion)
    r.fail("unsupported format version " + std::to_string(version) + " (this build reads version " +
               std::to_string(kMapFormatVersion) + ")",
           8);
  const auto header_size = r.get<uint32_t>();
  if (header_size != kHeaderSize) r.fail("bad header size " + std::to_string(header_size), 12);
  if (bytes.size() < kHeaderSize + 8) r.fail("file is truncated inside the header", bytes.size());

  GridConfig c;
  c.resolution_m = r.get<double>();
  for (int a = 0; a < 3; ++a) c.bounds.min[a] = r.get<double>();
  for (int a = 0; a < 3; ++a) c.bounds.max[a] = r.get<double>();
  c.margin_m = r.get<double>();
  c.occupancy.prob_hit = r.get<float>();
  c.occupancy.prob_miss = r.get<float>();
  c.occupancy.clamp_min = r.get<float>();
  c.occupancy.clamp_max = r.get<float>();
  c.occupancy.occupied_threshold = r.get<float>();
  (void)r.get<uint32_t>();
  c.max_memory_bytes = static_cast<std::size_t>(r.get<uint64_t>());
  const std::size_t count_offset = r.pos();
  const auto n = r.get<uint64_t>();

  const uint64_t max_blocks = (bytes.size() - kHeaderSize - 8) / kBlockBytes;
  if (n > max_blocks)
    r.fail("file is truncated: header says " + std::to_string(n) + " blocks but only " + std::to_string(max_blocks) +
               " fit in " + std::to_string(bytes.size()) + " bytes",
           count_offset);
  const std::size_t expected = kHeaderSize + n * kBlockBytes + 8;
  if (bytes.size() != expected)
    r.fail("file size " + std::to_string(bytes.size()) + " does not match " + std::to_string(n) + " blocks (" +
               std::to_string(expected) + " bytes)",
           std::min(bytes.size(), expected));
  uint64_t stored;
  std::memcpy(&stored, bytes.data() + expected - 8, 8);
  const uint64_t computed = fnv1a(bytes.first(expected - 8));
  if (stored != computed) r.fail("checksum mismatch: the file is corrupt", expected - 8);

  VoxelGrid grid = [&] {
    try {
      return VoxelGrid(c);
    } catch (const std::invalid_argument& e) {
      r.fail(std::string("invalid grid parameters: ") + e.what(), 16);
    }
  }();
  VoxelBlock tmp;
  BlockKey prev{};
  for (uint64_t j = 0; j < n; ++j) {
    const std::size_t block_offset = r.pos();
    const BlockKey k{r.get<int32_t>(), r.get<int32_t>(), r.get<int32_t>()};
    if (!grid.block_in_extent(k)) r.fail("block lies outside the map extent", block_offset);
    if (j > 0 && !(prev < k)) r.fail("blocks are not sorted or repeat a key", block_offset);
    prev = k;
    r.get_array(tmp.known);
    r.get_array(tmp.log_odds);
    r.get_array(tmp.saliency);
    const std::size_t state_offset = r.pos();
    r.get_array(tmp.saliency_state);
    r.get_array(tmp.salient_since);
    r.get_array(tmp.observations);
    if (grid.would_exceed_memory(1)) r.fail("map exceeds its own max_memory_bytes", block_offset);
    const uint32_t index = grid.get_or_allocate(k);
    for (int i = 0; i < kBlockVoxels; ++i) {
      const auto s = static_cast<uint8_t>(tmp.saliency_state[static_cast<std::size_t>(i)]);
      if (s > static_cast<uint8_t>(SaliencyState::kInhibited))
        r.fail("invalid saliency state " + std::to_string(s), state_offset + static_cast<std::size_t>(i));
      if (tmp.is_known(i)) {
        const float l = tmp.log_odds[static_cast<std::size_t>(i)];
        if (!std::isfinite(l)) r.fail("non-finite log-odds", block_offset);
        grid.set_log_odds(index, i, l);
      }
      grid.set_saliency(index, i, tmp.saliency[static_cast<std::size_t>(i)], tmp.saliency_state[static_cast<std::size_t>(i)],
                        tmp.salient_since[static_cast<std::size_t>(i)]);
    }
    grid.mutable_block(index).observations = tmp.observations;
  }
  return grid;
}

void save_map(const VoxelGrid& grid, const std::filesystem::path& path) {
  const std::vector<uint8_t> bytes = encode_map(grid);
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw MapFileError(path.string() + ": cannot create " + tmp.string() + ": " + std::strerror(errno));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      std::filesystem::remove(tmp);
      throw MapFileError(path.string() + ": write failed after " + std::to_string(done) + " bytes: " + std::strerror(err));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    std::filesystem::remove(tmp);
    throw MapFileError(path.string() + ": cannot flush: " + std::strerror(err));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw MapFileError(path.string() + ": cannot rename the temporary file into place: " + ec.message());
  }
}

VoxelGrid load_map(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MapFileError(path.string() + ": cannot open for reading");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw MapFileError(path.string() + ": read error");
  return decode_map(bytes, path.string());
}

}  // namespace vsep::io
