#include "vsep/io/map_file.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>

#include "vsep/io/atomic_file.hpp"

namespace vsep::io {
namespace {

static_assert(std::endian::native == std::endian::little, "map files are little-endian");

constexpr char kMagic[8] = {'V', 'S', 'E', 'P', 'M', 'A', 'P', '\0'};
constexpr std::size_t kHeaderChecksumOffset = 120;
constexpr std::size_t kHeaderSize = 128;
constexpr std::size_t kBlockPayload = 3 * 4 + 8 * 8 + kBlockVoxels * (4 + 4 + 1 + 4 + 2);  // 7756
constexpr std::size_t kBlockBytes = kBlockPayload + 8;  // + checksum
constexpr std::size_t kSaliencyStateOffset = 3 * 4 + 8 * 8 + kBlockVoxels * (4 + 4);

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
  /// Appends the checksum of everything written since byte `from`.
  void seal(std::size_t from) { put(map_checksum(std::span<const uint8_t>(out).subspan(from))); }
  std::vector<uint8_t> out;
};

/// Reads fixed-size fields; the caller has checked that the bytes are there.
class Reader {
 public:
  explicit Reader(std::span<const uint8_t> bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T, std::size_t N>
  void get_array(std::array<T, N>& a) {
    std::memcpy(a.data(), bytes_.data() + pos_, sizeof(T) * N);
    pos_ += sizeof(T) * N;
  }
  void seek(std::size_t pos) { pos_ = pos; }
  [[nodiscard]] std::size_t pos() const { return pos_; }

 private:
  std::span<const uint8_t> bytes_;
  std::size_t pos_ = 0;
};

[[noreturn]] void fail(const std::string& name, std::size_t offset, const std::string& what) {
  throw MapFileError(name + ": byte offset " + std::to_string(offset) + ": " + what);
}

uint64_t stored_checksum(std::span<const uint8_t> bytes, std::size_t at) {
  uint64_t v;
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}

std::string range(std::size_t a, std::size_t b) {
  std::string s = "[";  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on "[" + ...
  s += std::to_string(a);
  s += ", ";
  s += std::to_string(b);
  s += ")";
  return s;
}

/// Header fields after the first 16 bytes, in file order.
GridConfig read_config(Reader& r) {
  GridConfig c;
  c.resolution_m = r.get<double>();
  for (int a = 0; a < 3; ++a)
    c.bounds.min[a] = r.get<double>();
  for (int a = 0; a < 3; ++a)
    c.bounds.max[a] = r.get<double>();
  c.margin_m = r.get<double>();
  c.occupancy.prob_hit = r.get<float>();
  c.occupancy.prob_miss = r.get<float>();
  c.occupancy.clamp_min = r.get<float>();
  c.occupancy.clamp_max = r.get<float>();
  c.occupancy.occupied_threshold = r.get<float>();
  (void)r.get<uint32_t>();
  c.max_memory_bytes = static_cast<std::size_t>(r.get<uint64_t>());
  return c;
}

}  // namespace

uint64_t map_checksum(std::span<const uint8_t> bytes) {
  uint64_t h = 14695981039346656037ULL;
  constexpr uint64_t kPrime = 1099511628211ULL;
  std::size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    uint64_t w;
    std::memcpy(&w, bytes.data() + i, 8);
    h = (h ^ w) * kPrime;
  }
  for (; i < bytes.size(); ++i)
    h = (h ^ bytes[i]) * kPrime;
  return h;
}

std::vector<uint8_t> encode_map(const VoxelGrid& grid) {
  const GridConfig& c = grid.config();
  std::vector<uint32_t> order(grid.num_blocks());
  for (uint32_t i = 0; i < order.size(); ++i)
    order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return grid.block_key(a) < grid.block_key(b); });

  Writer w;
  w.out.reserve(kHeaderSize + order.size() * kBlockBytes);
  for (const char ch : kMagic)
    w.put(ch);
  w.put(kMapFormatVersion);
  w.put(static_cast<uint32_t>(kHeaderSize));
  w.put(c.resolution_m);
  for (int a = 0; a < 3; ++a)
    w.put(c.bounds.min[a]);
  for (int a = 0; a < 3; ++a)
    w.put(c.bounds.max[a]);
  w.put(c.margin_m);
  w.put(c.occupancy.prob_hit);
  w.put(c.occupancy.prob_miss);
  w.put(c.occupancy.clamp_min);
  w.put(c.occupancy.clamp_max);
  w.put(c.occupancy.occupied_threshold);
  w.put(uint32_t{0});
  w.put(static_cast<uint64_t>(c.max_memory_bytes));
  w.put(static_cast<uint64_t>(order.size()));
  w.seal(0);
  for (const uint32_t i : order) {
    const std::size_t start = w.out.size();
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
    w.seal(start);
  }
  return std::move(w.out);
}

VoxelGrid decode_map(std::span<const uint8_t> bytes, const std::string& name) {
  const std::size_t size = bytes.size();
  const std::size_t magic_bytes = std::min(size, sizeof(kMagic));
  if (magic_bytes > 0 && std::memcmp(bytes.data(), kMagic, magic_bytes) != 0)
    fail(name, 0, "bad magic: not a vsep map file (expected \"VSEPMAP\\0\")");
  if (size < 16)
    fail(name, size, "file is truncated inside the header (" + std::to_string(size) + " bytes)");
  Reader r(bytes);
  r.seek(8);
  const auto version = r.get<uint32_t>();
  if (version != kMapFormatVersion)
    fail(name, 8,
         "unsupported format version " + std::to_string(version) + " (this build reads version " +
             std::to_string(kMapFormatVersion) + ")");
  const auto header_size = r.get<uint32_t>();
  if (header_size != kHeaderSize)
    fail(name, 12,
         "bad header size " + std::to_string(header_size) + " (expected " +
             std::to_string(kHeaderSize) + ")");
  if (size < kHeaderSize)
    fail(name, size,
         "file is truncated inside the header (" + std::to_string(size) + " of " +
             std::to_string(kHeaderSize) + " bytes)");
  if (stored_checksum(bytes, kHeaderChecksumOffset) !=
      map_checksum(bytes.first(kHeaderChecksumOffset)))
    fail(name, kHeaderChecksumOffset,
         "header checksum mismatch: bytes " + range(0, kHeaderChecksumOffset) + " are corrupt");

  const GridConfig c = read_config(r);
  const auto n = r.get<uint64_t>();
  const uint64_t whole_blocks = (size - kHeaderSize) / kBlockBytes;
  if (n > whole_blocks)
    fail(name, kHeaderSize + whole_blocks * kBlockBytes,
         "file is truncated: the header announces " + std::to_string(n) + " blocks of " +
             std::to_string(kBlockBytes) + " bytes, block " + std::to_string(whole_blocks) +
             " is incomplete (file has " + std::to_string(size) + " bytes)");
  const std::size_t expected = kHeaderSize + static_cast<std::size_t>(n) * kBlockBytes;
  if (size != expected)
    fail(name, expected,
         std::to_string(size - expected) + " unexpected bytes after the last of " +
             std::to_string(n) + " blocks");

  VoxelGrid grid = [&] {
    try {
      return VoxelGrid(c);
    } catch (const std::invalid_argument& e) {
      fail(name, 16, std::string("invalid grid parameters: ") + e.what());
    }
  }();
  r.seek(kHeaderSize);
  VoxelBlock tmp;
  BlockKey prev{};
  for (uint64_t j = 0; j < n; ++j) {
    const std::size_t start = r.pos();
    const std::string which = "block " + std::to_string(j);
    if (stored_checksum(bytes, start + kBlockPayload) !=
        map_checksum(bytes.subspan(start, kBlockPayload)))
      fail(name, start,
           which + ": checksum mismatch, bytes " + range(start, start + kBlockPayload) +
               " are corrupt");
    const BlockKey k{r.get<int32_t>(), r.get<int32_t>(), r.get<int32_t>()};
    if (!grid.block_in_extent(k))
      fail(name, start, which + ": block key lies outside the map extent");
    if (j > 0 && !(prev < k))
      fail(name, start, which + ": blocks are not sorted by key or repeat a key");
    prev = k;
    r.get_array(tmp.known);
    r.get_array(tmp.log_odds);
    r.get_array(tmp.saliency);
    r.get_array(tmp.saliency_state);
    r.get_array(tmp.salient_since);
    r.get_array(tmp.observations);
    r.seek(start + kBlockBytes);
    for (int i = 0; i < kBlockVoxels; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const auto s = static_cast<uint8_t>(tmp.saliency_state[ui]);
      if (s > static_cast<uint8_t>(SaliencyState::kInhibited))
        fail(name, start + kSaliencyStateOffset + ui,
             which + ": invalid saliency state " + std::to_string(s));
      if (tmp.is_known(i) && !std::isfinite(tmp.log_odds[ui]))
        fail(name, start + 76 + 4 * ui, which + ": non-finite log-odds");
    }
    if (grid.would_exceed_memory(1))
      fail(name, start, which + ": the map exceeds its own max_memory_bytes");
    const uint32_t index = grid.get_or_allocate(k);
    for (int i = 0; i < kBlockVoxels; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (tmp.is_known(i)) grid.set_log_odds(index, i, tmp.log_odds[ui]);
      grid.set_saliency(index, i, tmp.saliency[ui], tmp.saliency_state[ui], tmp.salient_since[ui]);
    }
    grid.mutable_block(index).observations = tmp.observations;
  }
  return grid;
}

void save_map(const VoxelGrid& grid, const std::filesystem::path& path) {
  const std::vector<uint8_t> bytes = encode_map(grid);
  try {
    write_file_atomic(path, bytes);
  } catch (const AtomicWriteError& e) {
    throw MapFileError(e.what());
  }
}

VoxelGrid load_map(const std::filesystem::path& path) {
  const std::string text = read_whole_file_as<MapFileError>(path);
  const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(text.data()), text.size());
  return decode_map(bytes, path.string());
}

}  // namespace vsep::io
