#pragma once
// Random sampling for the planner's trees: a seeded generator with platform-independent
// conversions, uniform samples in boxes and balls, and the prolate spheroid V^S.
// Units: metres, world frame. Threading: an Rng is not synchronised (one per planning
// iteration, drawn from the planner's thread only); ProlateSpheroid is immutable.

#include <cstdint>
#include <random>

#include "vsep/kernels/geometry.hpp"

namespace vsep {

/// mt19937_64 with our own conversion to doubles, so sequences do not depend on the
/// standard library's distribution implementations.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform in the unit ball (rejection from the cube; 52 % acceptance).
  Vec3d in_unit_ball();
  uint64_t next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

[[nodiscard]] Vec3d sample_in_box(const Aabb& box, Rng& rng);

/// The prolate spheroid with foci f0, f1 and major axis length d: the points p with
/// |p - f0| + |p - f1| <= d — exactly the points a path of length d from f0 to f1 can
/// visit (DESIGN.md, local volume V^S). Degenerates to the segment when d = |f1 - f0|.
class ProlateSpheroid {
 public:
  ProlateSpheroid(const Vec3d& f0, const Vec3d& f1, double major_axis_m);

  [[nodiscard]] bool contains(const Vec3d& p, double tolerance = 1e-9) const {
    return (p - f0_).norm() + (p - f1_).norm() <= major_ + tolerance;
  }
  /// Uniform sample in the spheroid.
  [[nodiscard]] Vec3d sample(Rng& rng) const;
  [[nodiscard]] double semi_major() const { return a_; }
  [[nodiscard]] double semi_minor() const { return b_; }
  [[nodiscard]] const Vec3d& center() const { return c_; }

 private:
  Vec3d f0_, f1_, c_;
  double major_, a_, b_;
  Eigen::Matrix3d R_;  // columns: major axis direction and two orthonormal complements
};

}  // namespace vsep
