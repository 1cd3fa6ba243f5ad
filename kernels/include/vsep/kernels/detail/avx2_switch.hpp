#pragma once
// A kernel's switch to its AVX2 path, chosen at run time: the build targets baseline x86-64,
// and the AVX2 code sits in functions with __attribute__((target("avx2"))). On where the CPU
// has AVX2; set() is the tests' hook to run the other path on such a CPU. Used by
// Tree::nearest and Frustum::may_intersect_balls.

#include <atomic>

#if defined(__x86_64__) && defined(__GNUC__)
#define VSEP_HAVE_AVX2_PATHS 1  // the AVX2 paths are compiled in
#endif

namespace vsep::detail {

class Avx2Switch {
 public:
  Avx2Switch() : on_(cpu_has_avx2()) {}

  [[nodiscard]] bool on() const { return on_.load(std::memory_order_relaxed); }
  /// Turns the AVX2 path on (where the CPU has it) or off; returns the previous setting.
  /// Safe while kernels run: the paths give the same answers.
  bool set(bool on) { return on_.exchange(on && cpu_has_avx2(), std::memory_order_relaxed); }

  [[nodiscard]] static bool cpu_has_avx2() {
#ifdef VSEP_HAVE_AVX2_PATHS
    __builtin_cpu_init();  // a static initializer may run before libgcc's own
    return __builtin_cpu_supports("avx2") != 0;
#else
    return false;
#endif
  }

 private:
  std::atomic<bool> on_;
};

}  // namespace vsep::detail
