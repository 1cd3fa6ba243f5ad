#include "vsep/kernels/voxel_grid.hpp"

#include <cassert>
#include <sstream>
#include <stdexcept>

namespace vsep {
namespace {

constexpr double kMinResolution = 1e-3;         // 1 mm
constexpr int64_t kMaxVoxelsPerAxis = 1 << 20;  // keeps keys far inside int32

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("GridConfig: " + what);
}

int64_t voxels_along(double lo, double hi, double r) {
  return static_cast<int64_t>(std::ceil((hi - lo) / r));
}

}  // namespace

void validate(const GridConfig& c) {
  if (!std::isfinite(c.resolution_m) || c.resolution_m < kMinResolution)
    fail("resolution_m must be finite and >= 0.001 m, got " + std::to_string(c.resolution_m));
  if (!c.bounds.valid()) fail("bounds must be finite with max > min on every axis");
  if (!std::isfinite(c.margin_m) || c.margin_m < 0.0) fail("margin_m must be finite and >= 0");
  const Vec3d size = c.bounds.size();
  if (c.resolution_m > size.minCoeff())
    fail("resolution_m " + std::to_string(c.resolution_m) +
         " m is larger than the smallest side of the bounds (" + std::to_string(size.minCoeff()) +
         " m)");
  const Aabb e = c.bounds.expanded(c.margin_m);
  for (int a = 0; a < 3; ++a)
    if (voxels_along(e.min[a], e.max[a], c.resolution_m) > kMaxVoxelsPerAxis)
      fail("bounds / resolution give more than 2^20 voxels along an axis");
  const double lim = static_cast<double>(INT32_MAX / 2) * c.resolution_m;
  if (e.min.cwiseAbs().maxCoeff() > lim || e.max.cwiseAbs().maxCoeff() > lim)
    fail("bounds are too far from the origin for 32-bit voxel keys");
  const OccupancyParams& o = c.occupancy;
  auto prob_ok = [](float p) { return std::isfinite(p) && p > 0.0f && p < 1.0f; };
  if (!prob_ok(o.prob_hit) || !prob_ok(o.prob_miss) || !prob_ok(o.clamp_min) ||
      !prob_ok(o.clamp_max) || !prob_ok(o.occupied_threshold))
    fail("occupancy probabilities must lie in (0, 1)");
  if (!(o.prob_hit > 0.5f && o.prob_miss < 0.5f))
    fail("occupancy: prob_hit must be > 0.5 and prob_miss < 0.5");
  if (!(o.clamp_min < o.occupied_threshold && o.occupied_threshold < o.clamp_max))
    fail("occupancy: need clamp_min < occupied_threshold < clamp_max");
  if (c.max_memory_bytes < VoxelGrid::bytes_per_block())
    fail("max_memory_bytes is smaller than one block");
}

const char* to_string(VoxelState s) {
  switch (s) {
    case VoxelState::kUnknown:
      return "unknown";
    case VoxelState::kFree:
      return "free";
    case VoxelState::kOccupiedNormal:
      return "occupied-normal";
    case VoxelState::kOccupiedSalient:
      return "occupied-salient";
    case VoxelState::kOccupiedInhibited:
      return "occupied-inhibited";
  }
  return "?";
}

VoxelGrid::VoxelGrid(const GridConfig& config) : config_(config) {
  validate(config_);
  inv_resolution_ = 1.0 / config_.resolution_m;
  extent_ = config_.bounds.expanded(config_.margin_m);
  const double r = config_.resolution_m;
  for (int a = 0; a < 3; ++a) {
    // Voxels whose centre lies in the bounds: k r + r/2 in [min, max].
    const auto lo = static_cast<int32_t>(std::ceil(config_.bounds.min[a] / r - 0.5));
    const auto hi = static_cast<int32_t>(std::floor(config_.bounds.max[a] / r - 0.5));
    (&bounds_min_.x)[a] = lo;
    (&bounds_max_.x)[a] = hi;
    (&extent_min_.x)[a] = static_cast<int32_t>(std::floor(extent_.min[a] / r));
    (&extent_max_.x)[a] = static_cast<int32_t>(std::floor(extent_.max[a] / r));
  }
  voxels_in_bounds_ = 1;
  for (int a = 0; a < 3; ++a)
    voxels_in_bounds_ *=
        static_cast<uint64_t>(std::max(0, (&bounds_max_.x)[a] - (&bounds_min_.x)[a] + 1));
  const OccupancyParams& o = config_.occupancy;
  lo_hit_ = logit(o.prob_hit);
  lo_miss_ = logit(o.prob_miss);
  lo_occ_ = logit(o.occupied_threshold);
  lo_min_ = logit(o.clamp_min);
  lo_max_ = logit(o.clamp_max);
}

bool VoxelGrid::in_bounds(const VoxelKey& k) const {
  return k.x >= bounds_min_.x && k.y >= bounds_min_.y && k.z >= bounds_min_.z &&
         k.x <= bounds_max_.x && k.y <= bounds_max_.y && k.z <= bounds_max_.z;
}

bool VoxelGrid::in_extent(const VoxelKey& k) const {
  return k.x >= extent_min_.x && k.y >= extent_min_.y && k.z >= extent_min_.z &&
         k.x <= extent_max_.x && k.y <= extent_max_.y && k.z <= extent_max_.z;
}

bool VoxelGrid::block_in_extent(const BlockKey& b) const {
  const VoxelKey lo = voxel_of(b, 0), hi = voxel_of(b, kBlockVoxels - 1);
  return lo.x <= extent_max_.x && lo.y <= extent_max_.y && lo.z <= extent_max_.z &&
         hi.x >= extent_min_.x && hi.y >= extent_min_.y && hi.z >= extent_min_.z;
}

std::array<uint64_t, 5> VoxelGrid::state_counts_in_bounds() const {
  std::array<uint64_t, 5> n{};
  uint64_t known = 0;
  for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
    if (!in_bounds(k)) return;
    ++n[static_cast<std::size_t>(s)];
    ++known;
  });
  n[static_cast<std::size_t>(VoxelState::kUnknown)] = voxels_in_bounds_ - known;
  return n;
}

VoxelState VoxelGrid::state_in(const VoxelBlock& b, int i) const {
  if (!b.is_known(i)) return VoxelState::kUnknown;
  if (b.log_odds[i] < lo_occ_) return VoxelState::kFree;
  switch (b.saliency_state[i]) {
    case SaliencyState::kSalient:
      return VoxelState::kOccupiedSalient;
    case SaliencyState::kInhibited:
      return VoxelState::kOccupiedInhibited;
    default:
      return VoxelState::kOccupiedNormal;
  }
}

VoxelState VoxelGrid::state(const VoxelKey& k) const {
  const VoxelBlock* b = find_block(block_of(k));
  return b == nullptr ? VoxelState::kUnknown : state_in(*b, local_index(k));
}

std::optional<float> VoxelGrid::probability(const VoxelKey& k) const {
  const VoxelBlock* b = find_block(block_of(k));
  const int i = local_index(k);
  if (b == nullptr || !b->is_known(i)) return std::nullopt;
  return inv_logit(b->log_odds[i]);
}

const VoxelBlock* VoxelGrid::find_block(const BlockKey& b) const {
  const auto it = index_.find(b);
  return it == index_.end() ? nullptr : &blocks_[it->second];
}

std::optional<uint32_t> VoxelGrid::block_index(const BlockKey& b) const {
  const auto it = index_.find(b);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

double VoxelGrid::explored_fraction() const {
  return voxels_in_bounds_ == 0 ? 0.0
                                : static_cast<double>(counts_.free + counts_.occupied) /
                                      static_cast<double>(voxels_in_bounds_);
}

std::size_t VoxelGrid::memory_bytes() const {
  return blocks_.size() * bytes_per_block() +
         index_.bucket_count() * sizeof(std::pair<BlockKey, uint32_t>) +
         salient_.capacity() * sizeof(VoxelKey) +
         salient_pos_.bucket_count() * sizeof(std::pair<VoxelKey, uint32_t>) + sizeof(*this);
}

bool VoxelGrid::would_exceed_memory(std::size_t new_blocks) const {
  return (blocks_.size() + new_blocks) * bytes_per_block() > config_.max_memory_bytes;
}

uint32_t VoxelGrid::get_or_allocate(const BlockKey& b) {
  const auto [it, inserted] = index_.try_emplace(b, static_cast<uint32_t>(blocks_.size()));
  if (inserted) {
    assert(block_in_extent(b));
    blocks_.emplace_back();
    block_keys_.push_back(b);
  }
  return it->second;
}

void VoxelGrid::count(const VoxelKey& k, VoxelState before, VoxelState after) {
  if (!in_bounds(k)) return;
  const bool occ_before = is_occupied(before), occ_after = is_occupied(after);
  if (before == VoxelState::kFree) --counts_.free;
  if (occ_before) --counts_.occupied;
  if (after == VoxelState::kFree) ++counts_.free;
  if (occ_after) ++counts_.occupied;
}

bool VoxelGrid::update_occupancy(uint32_t index, int i, bool hit) {
  VoxelBlock& b = blocks_[index];
  const bool known = b.is_known(i);
  const bool occ_before = known && b.log_odds[i] >= lo_occ_;
  const float l = (known ? b.log_odds[i] : 0.0f) + (hit ? lo_hit_ : lo_miss_);
  b.log_odds[i] = std::clamp(l, lo_min_, lo_max_);
  b.known[i >> 6] |= uint64_t{1} << (i & 63);
  const bool occ_after = b.log_odds[i] >= lo_occ_;
  if (!known || occ_before != occ_after) {
    const VoxelKey k = voxel_of(block_keys_[index], i);
    if (in_bounds(k)) {
      if (known) {
        if (occ_before)
          --counts_.occupied;
        else
          --counts_.free;
      }
      if (occ_after)
        ++counts_.occupied;
      else
        ++counts_.free;
    }
  }
  if (occ_before != occ_after) {
    b.occupied_count = occ_after ? b.occupied_count + 1 : b.occupied_count - 1;
    ++b.occupancy_version;
    return true;
  }
  return false;
}

void VoxelGrid::set_log_odds(uint32_t index, int i, float log_odds) {
  VoxelBlock& b = blocks_[index];
  const VoxelKey k = voxel_of(block_keys_[index], i);
  const VoxelState before = state_in(b, i);
  b.log_odds[i] = std::clamp(log_odds, lo_min_, lo_max_);
  b.known[i >> 6] |= uint64_t{1} << (i & 63);
  const VoxelState after = state_in(b, i);
  count(k, before, after);
  if (is_occupied(before) != is_occupied(after)) {
    b.occupied_count = is_occupied(after) ? b.occupied_count + 1 : b.occupied_count - 1;
    ++b.occupancy_version;
  }
}

void VoxelGrid::set_saliency(uint32_t index, int i, float value, SaliencyState state,
                             float salient_since) {
  VoxelBlock& b = blocks_[index];
  const SaliencyState before = b.saliency_state[i];
  b.saliency[i] = value;
  b.saliency_state[i] = state;
  b.salient_since[i] = salient_since;
  if (before == state) return;
  const VoxelKey k = voxel_of(block_keys_[index], i);
  if (in_bounds(k)) {
    if (before == SaliencyState::kSalient) --counts_.salient;
    if (before == SaliencyState::kInhibited) --counts_.inhibited;
    if (state == SaliencyState::kSalient) ++counts_.salient;
    if (state == SaliencyState::kInhibited) ++counts_.inhibited;
  }
  if ((before == SaliencyState::kSalient) != (state == SaliencyState::kSalient))
    index_salient(k, state == SaliencyState::kSalient);
}

void VoxelGrid::index_salient(const VoxelKey& k, bool salient) {
  if (salient) {
    salient_pos_.emplace(k, static_cast<uint32_t>(salient_.size()));
    salient_.push_back(k);
    return;
  }
  const auto it = salient_pos_.find(k);
  assert(it != salient_pos_.end());
  const uint32_t pos = it->second;
  salient_pos_.erase(it);
  if (pos + 1 != salient_.size()) {
    salient_[pos] = salient_.back();
    salient_pos_[salient_[pos]] = pos;
  }
  salient_.pop_back();
}

void VoxelGrid::clear() {
  index_.clear();
  blocks_.clear();
  block_keys_.clear();
  counts_ = {};
  salient_.clear();
  salient_pos_.clear();
  generation_.bump();
}

}  // namespace vsep
