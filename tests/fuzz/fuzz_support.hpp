#pragma once
// Shared by the libFuzzer targets of tests/fuzz (README.md there): each target is one entry
// point of vsep that takes outside data, and its contract is the entry point's documented
// one: the documented exception type or status for bad input, nothing else. Any other
// exception escapes LLVMFuzzerTestOneInput, std::terminate aborts, and libFuzzer records the
// input as a crash, as it does for a sanitizer report, a timeout or a memory blow-up.
//
// Threading: libFuzzer calls the target from one thread; the helpers here are not
// thread-safe.

#include <fuzzer/FuzzedDataProvider.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <span>
#include <string>

namespace vsep::fuzz {

/// A directory of this process's own, removed at exit, for the entry points that read a
/// path (the input is written to a file there first).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/vsep-fuzz-XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr) {
      std::perror("vsep fuzz: mkdtemp");
      std::abort();
    }
    static const std::filesystem::path keep = tmpl;
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(keep, ignored);
    });
    return keep;
  }();
  return dir;
}

/// Writes `bytes` to scratch_dir()/name and returns the path.
inline std::filesystem::path write_scratch(const std::string& name,
                                           std::span<const uint8_t> bytes) {
  const std::filesystem::path p = scratch_dir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "vsep fuzz: cannot write %s\n", p.c_str());
    std::abort();
  }
  return p;
}

/// A contract the target checks itself failed (a round trip that does not round-trip, a
/// result of the wrong size): prints it and aborts, so libFuzzer keeps the input.
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "vsep fuzz: contract violated: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// A double that is often ordinary and sometimes one of the values that break arithmetic:
/// NaN, ±inf, ±0, denormals, the extremes, and values near `typical` (e.g. a focal length).
inline double any_double(FuzzedDataProvider& in, double typical) {
  switch (in.ConsumeIntegralInRange<int>(0, 15)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return -std::numeric_limits<double>::infinity();
    case 3:
      return 0.0;
    case 4:
      return -0.0;
    case 5:
      return std::numeric_limits<double>::denorm_min();
    case 6:
      return std::numeric_limits<double>::max();
    case 7:
      return -std::numeric_limits<double>::max();
    case 8:
      return in.ConsumeFloatingPoint<double>();  // anything, huge included
    default:
      return typical * in.ConsumeFloatingPointInRange<double>(-2.0, 2.0);
  }
}

}  // namespace vsep::fuzz
