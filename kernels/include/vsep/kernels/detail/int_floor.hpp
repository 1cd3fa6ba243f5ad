#pragma once
// floor and ceil of a double to int32_t, for finite |v| < 2^31. On the x86-64 baseline
// (no SSE4.1 roundsd) std::floor is a library call; these are a truncation and a compare,
// and give the same integer as static_cast<int32_t>(std::floor(v)) on that domain.

#include <cstdint>

namespace vsep::detail {

[[nodiscard]] inline int32_t floor_to_int(double v) {
  const auto i = static_cast<int32_t>(v);
  return i - static_cast<int32_t>(static_cast<double>(i) > v);
}

[[nodiscard]] inline int32_t ceil_to_int(double v) {
  const auto i = static_cast<int32_t>(v);
  return i + static_cast<int32_t>(static_cast<double>(i) < v);
}

}  // namespace vsep::detail
