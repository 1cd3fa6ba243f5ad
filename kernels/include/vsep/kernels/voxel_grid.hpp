#pragma once
// The flat hashed voxel grid: the map M of the paper, in place of an octree.
//
// Blocks of 8^3 voxels are allocated on first write and found through an open-addressing
// hash map (tsl::robin_map) keyed by integer block coordinates. Inside a block the voxel
// fields are stored as structure-of-arrays. A voxel is unknown when its block does not
// exist or its `known` bit is clear (it has never been updated).
//
// Threading: any number of threads may read a grid concurrently; every mutation needs
// exclusive access (no reader at the same time). The grid has no global state.
// Lifetime: blocks are never freed except by clear() or destruction, and live in a
// std::deque, so block pointers stay valid while blocks are added.

#include <tsl/robin_map.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "vsep/kernels/geometry.hpp"
#include "vsep/kernels/voxel_key.hpp"

namespace vsep {

/// Occupancy model (log-odds, OctoMap semantics). Probabilities, converted once.
struct OccupancyParams {
  float prob_hit = 0.65f;
  float prob_miss = 0.4f;
  float clamp_min = 0.12f;
  float clamp_max = 0.97f;
  float occupied_threshold = 0.7f;  // occupied when p >= threshold (OctoMap's isNodeOccupied)
};

struct GridConfig {
  double resolution_m = 0.2;  // r
  Aabb bounds;                // V^E; the explored fraction is measured inside it
  /// Voxels are stored inside bounds expanded by this margin (the map extent), so that
  /// surfaces on the boundary of V^E are kept; rays are clipped to the extent.
  double margin_m = 0.6;
  std::size_t max_memory_bytes = std::size_t{2} << 30;  // cap on block storage
  OccupancyParams occupancy;
};

/// Throws std::invalid_argument with a message naming the bad field.
void validate(const GridConfig& config);

enum class VoxelState : uint8_t {
  kUnknown = 0,
  kFree,
  kOccupiedNormal,
  kOccupiedSalient,
  kOccupiedInhibited,
};

[[nodiscard]] constexpr bool is_occupied(VoxelState s) {
  return s >= VoxelState::kOccupiedNormal;
}
[[nodiscard]] const char* to_string(VoxelState s);

/// Saliency label of a voxel (paper §IV-A.2-3). kNone: never given a saliency value.
enum class SaliencyState : uint8_t { kNone = 0, kNormal, kSalient, kInhibited };

/// 8^3 voxels, structure-of-arrays.
///
/// Bytes per voxel (x86-64): known 1 bit + log_odds 4 + saliency 4 + saliency_state 1 +
/// salient_since 4 + observations 2 = 15.125 B, plus 8 B of per-block counters: 7752 B per
/// block. With its key and hash-table entry (see VoxelGrid::memory_bytes) an allocated block
/// costs about 7.8 kB, i.e. 15.2 bytes per allocated voxel; the static_assert below keeps this
/// comment honest. Measured through memory_bytes() on the demo map (`vsep integrate
/// data/scans/room`: 44 blocks, 336.2 KiB): 15.28 bytes per allocated voxel, 27.2 per known.
struct VoxelBlock {
  std::array<uint64_t, kBlockVoxels / 64> known{};  // bit i: voxel i has been updated
  std::array<float, kBlockVoxels> log_odds{};       // occupancy, log-odds
  std::array<float, kBlockVoxels> saliency{};       // S_m on the 0-255 scale
  std::array<SaliencyState, kBlockVoxels> saliency_state{};
  std::array<float, kBlockVoxels> salient_since{};    // clock value when first salient
  std::array<uint16_t, kBlockVoxels> observations{};  // camera frames that saw it (saturates)
  uint32_t occupied_count = 0;                        // voxels currently occupied
  uint32_t occupancy_version = 0;                     // bumped when any voxel flips occupied

  [[nodiscard]] bool is_known(int i) const { return (known[i >> 6] >> (i & 63)) & 1u; }
};
static_assert(sizeof(VoxelBlock) == 7752, "update the bytes-per-voxel note above");

/// Identifies the storage of one grid object. It changes whenever the blocks are replaced
/// (clear(), copy or move assignment, being moved from) and never repeats for one object,
/// so a GridAccessor can tell that its cached block pointer went stale.
class StorageGeneration {
 public:
  StorageGeneration() = default;
  StorageGeneration(const StorageGeneration& o) = default;  // a new object has no accessors
  StorageGeneration(StorageGeneration&& o) noexcept : value_(o.value_) { ++o.value_; }
  StorageGeneration& operator=(const StorageGeneration& o) {
    value_ = std::max(value_, o.value_) + 1;
    return *this;
  }
  StorageGeneration& operator=(StorageGeneration&& o) noexcept {
    value_ = std::max(value_, o.value_) + 1;
    ++o.value_;
    return *this;
  }
  ~StorageGeneration() = default;
  void bump() { ++value_; }
  [[nodiscard]] uint64_t value() const { return value_; }

 private:
  uint64_t value_ = 0;
};

struct VoxelCounts {
  uint64_t free = 0;
  uint64_t occupied = 0;  // all occupied voxels (normal + salient + inhibited)
  uint64_t salient = 0;   // occupied or not, labelled salient
  uint64_t inhibited = 0;
};

class VoxelGrid {
 public:
  explicit VoxelGrid(const GridConfig& config);  // validates; throws std::invalid_argument

  [[nodiscard]] const GridConfig& config() const { return config_; }
  [[nodiscard]] double resolution() const { return config_.resolution_m; }
  [[nodiscard]] double inv_resolution() const { return inv_resolution_; }
  [[nodiscard]] const Aabb& bounds() const { return config_.bounds; }
  [[nodiscard]] const Aabb& extent() const { return extent_; }

  [[nodiscard]] VoxelKey key_of(const Vec3d& p) const { return vsep::key_of(p, inv_resolution_); }
  [[nodiscard]] Vec3d center_of(const VoxelKey& k) const {
    return vsep::center_of(k, resolution());
  }
  /// Voxel whose centre lies inside V^E (these are the voxels of ε).
  [[nodiscard]] bool in_bounds(const VoxelKey& k) const;
  [[nodiscard]] bool in_extent(const VoxelKey& k) const;
  [[nodiscard]] bool block_in_extent(const BlockKey& b) const;
  [[nodiscard]] VoxelKey extent_min_key() const { return extent_min_; }
  [[nodiscard]] VoxelKey extent_max_key() const { return extent_max_; }  // inclusive
  [[nodiscard]] VoxelKey bounds_min_key() const { return bounds_min_; }
  [[nodiscard]] VoxelKey bounds_max_key() const { return bounds_max_; }  // inclusive

  // --- queries ----------------------------------------------------------------------
  [[nodiscard]] VoxelState state(const VoxelKey& k) const;
  [[nodiscard]] VoxelState state(const Vec3d& p) const { return state(key_of(p)); }
  /// Occupancy probability, or nullopt for unknown voxels.
  [[nodiscard]] std::optional<float> probability(const VoxelKey& k) const;
  [[nodiscard]] VoxelState state_in(const VoxelBlock& b, int i) const;

  [[nodiscard]] const VoxelBlock* find_block(const BlockKey& b) const;
  [[nodiscard]] std::size_t num_blocks() const { return blocks_.size(); }
  [[nodiscard]] const VoxelBlock& block(uint32_t index) const { return blocks_[index]; }
  [[nodiscard]] const BlockKey& block_key(uint32_t index) const { return block_keys_[index]; }
  [[nodiscard]] std::optional<uint32_t> block_index(const BlockKey& b) const;

  /// Calls f(BlockKey, const VoxelBlock&) for every allocated block, in allocation order.
  template <class F>
  void for_each_block(F&& f) const {
    for (std::size_t i = 0; i < blocks_.size(); ++i)
      f(block_keys_[i], blocks_[i]);
  }
  /// Calls f(VoxelKey, VoxelState) for every known voxel.
  template <class F>
  void for_each_known_voxel(F&& f) const {
    for (std::size_t i = 0; i < blocks_.size(); ++i) {
      const VoxelBlock& b = blocks_[i];
      for (int v = 0; v < kBlockVoxels; ++v)
        if (b.is_known(v)) f(voxel_of(block_keys_[i], v), state_in(b, v));
    }
  }

  /// Counts over voxels inside V^E, maintained incrementally by every update.
  [[nodiscard]] const VoxelCounts& counts_in_bounds() const { return counts_; }
  [[nodiscard]] uint64_t voxels_in_bounds() const { return voxels_in_bounds_; }
  /// Voxels inside V^E per VoxelState (indexed by it; unknown = V^E minus the known ones),
  /// counted over the stored voxels: exact, O(stored voxels). (counts_in_bounds()'s salient
  /// and inhibited count labels, occupied or not; these are states.)
  [[nodiscard]] std::array<uint64_t, 5> state_counts_in_bounds() const;
  /// ε = (V_free + V_occ) / V^E, in [0, 1].
  [[nodiscard]] double explored_fraction() const;

  /// Bytes held by the grid: blocks, keys and the hash table.
  [[nodiscard]] std::size_t memory_bytes() const;
  [[nodiscard]] static constexpr std::size_t bytes_per_block() {
    return sizeof(VoxelBlock) + sizeof(BlockKey);
  }
  [[nodiscard]] bool would_exceed_memory(std::size_t new_blocks) const;

  // --- mutation (exclusive access) --------------------------------------------------
  /// Block at b, allocated if missing. b must lie in the extent (asserted).
  uint32_t get_or_allocate(const BlockKey& b);
  [[nodiscard]] VoxelBlock& mutable_block(uint32_t index) { return blocks_[index]; }

  /// Applies one log-odds update (hit or miss) to voxel i of block `index`, keeping the
  /// counters in step. Returns true when the voxel's occupied-ness flipped.
  bool update_occupancy(uint32_t index, int i, bool hit);
  /// Sets the log-odds of a voxel directly (map loading, tests); keeps counters in step.
  void set_log_odds(uint32_t index, int i, float log_odds);

  /// Sets S_m and the saliency label of a voxel, keeping the salient index in step.
  void set_saliency(uint32_t index, int i, float value, SaliencyState state, float salient_since);

  /// Keys of all voxels labelled salient (not inhibited), for the IOR pass and the
  /// saliency gain; order is deterministic for a deterministic sequence of updates.
  [[nodiscard]] const std::vector<VoxelKey>& salient_voxels() const { return salient_; }

  void clear();
  /// Changes on clear(), assignment and move; accessors compare it to detect replaced storage.
  [[nodiscard]] uint64_t generation() const { return generation_.value(); }

  [[nodiscard]] float log_odds_hit() const { return lo_hit_; }
  [[nodiscard]] float log_odds_miss() const { return lo_miss_; }
  [[nodiscard]] float log_odds_occupied() const { return lo_occ_; }
  [[nodiscard]] float log_odds_min() const { return lo_min_; }
  [[nodiscard]] float log_odds_max() const { return lo_max_; }

 private:
  void count(const VoxelKey& k, VoxelState before, VoxelState after);
  void index_salient(const VoxelKey& k, bool salient);

  GridConfig config_;
  double inv_resolution_ = 0.0;
  Aabb extent_;
  VoxelKey bounds_min_, bounds_max_, extent_min_, extent_max_;
  uint64_t voxels_in_bounds_ = 0;
  float lo_hit_ = 0, lo_miss_ = 0, lo_occ_ = 0, lo_min_ = 0, lo_max_ = 0;

  tsl::robin_map<BlockKey, uint32_t, KeyHash> index_;
  std::deque<VoxelBlock> blocks_;
  std::vector<BlockKey> block_keys_;
  VoxelCounts counts_;
  std::vector<VoxelKey> salient_;
  tsl::robin_map<VoxelKey, uint32_t, KeyHash> salient_pos_;
  StorageGeneration generation_;
};

/// Log-odds of a probability, computed in double and rounded once (as OctoMap's logodds()),
/// so both maps use bit-identical update constants.
[[nodiscard]] inline float logit(float p) {
  const double q = p;
  return static_cast<float>(std::log(q / (1.0 - q)));
}
[[nodiscard]] inline float inv_logit(float l) {
  return 1.0f / (1.0f + std::exp(-l));
}

}  // namespace vsep
