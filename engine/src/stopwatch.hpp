#pragma once
// Wall-clock timing of the engine's stages (internal; not installed).

#include <chrono>

namespace vsep::detail {

/// Milliseconds of std::chrono::steady_clock since t0.
[[nodiscard]] inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace vsep::detail
