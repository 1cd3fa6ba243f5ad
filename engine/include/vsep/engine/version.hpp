#pragma once

namespace vsep {

/// Library version, "major.minor.patch".
[[nodiscard]] const char* version();
/// Build type and sanitizer flags the library was compiled with, e.g. "Release".
[[nodiscard]] const char* build_info();

}  // namespace vsep
