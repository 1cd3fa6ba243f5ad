#include "vsep/kernels/inhibition.hpp"

#include <cassert>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace vsep {

IorClock::IorClock(IorClockUnit unit, const IorClockState& state)
    : unit_(unit),
      frames_(state.frames),
      first_stamp_s_(state.first_stamp_s),
      last_stamp_s_(state.last_stamp_s) {
  if (state.frames == 0) {
    first_stamp_s_ = last_stamp_s_ = 0.0;
    return;
  }
  if (!std::isfinite(state.first_stamp_s) || !std::isfinite(state.last_stamp_s))
    throw std::invalid_argument("IorClockState: stamps must be finite");
  if (state.last_stamp_s < state.first_stamp_s)
    throw std::invalid_argument("IorClockState: last_stamp_s must be >= first_stamp_s");
}

std::optional<float> IorClock::tick(double stamp_s) {
  if (!std::isfinite(stamp_s)) return std::nullopt;
  if (frames_ > 0 && stamp_s < last_stamp_s_) return std::nullopt;
  if (frames_ == 0) first_stamp_s_ = stamp_s;
  last_stamp_s_ = stamp_s;
  ++frames_;
  return now();
}

std::optional<float> IorClock::now() const {
  if (frames_ == 0) return std::nullopt;
  if (unit_ == IorClockUnit::kSaliencyFrames) return static_cast<float>(frames_ - 1);
  return static_cast<float>(last_stamp_s_ - first_stamp_s_);
}

double ior_decayed(float s_m, double k, double beta) {
  return s_m * std::exp(-beta * k);
}

InhibitionResult apply_inhibition(VoxelGrid& grid, const SaliencyMappingConfig& config,
                                  float clock_now) {
  InhibitionResult result;
  // A copy: relabelling removes voxels from the index (swap with the last).
  const std::vector<VoxelKey> salient = grid.salient_voxels();
  const float lo_occ = grid.log_odds_occupied();
  for (const VoxelKey& k : salient) {
    ++result.visited;
    const auto index = grid.block_index(block_of(k));
    assert(index.has_value());
    const int i = local_index(k);
    const auto ui = static_cast<std::size_t>(i);
    const VoxelBlock& b = grid.block(*index);
    const float s_m = b.saliency[ui], since = b.salient_since[ui];
    if (!b.is_known(i) || b.log_odds[ui] < lo_occ) {
      grid.set_saliency(*index, i, s_m, SaliencyState::kNormal, since);
      ++result.freed;
      continue;
    }
    const double age = std::max(0.0, static_cast<double>(clock_now) - since);
    if (ior_decayed(s_m, age, config.beta) < config.s_ior) {  // eq. (8), DESIGN.md
      grid.set_saliency(*index, i, s_m, SaliencyState::kInhibited, since);
      ++result.inhibited;
    }
  }
  return result;
}

}  // namespace vsep
