#include "vsep/engine/planner/sampling.hpp"

#include <algorithm>
#include <cmath>

namespace vsep {

Vec3d Rng::in_unit_ball() {
  for (;;) {
    const Vec3d p(uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0));
    if (p.squaredNorm() <= 1.0) return p;
  }
}

Vec3d sample_in_box(const Aabb& box, Rng& rng) {
  return {rng.uniform(box.min.x(), box.max.x()), rng.uniform(box.min.y(), box.max.y()),
          rng.uniform(box.min.z(), box.max.z())};
}

ProlateSpheroid::ProlateSpheroid(const Vec3d& f0, const Vec3d& f1, double major_axis_m)
    : f0_(f0), f1_(f1), c_(0.5 * (f0 + f1)) {
  const double focal = (f1 - f0).norm();
  major_ = std::max(major_axis_m, focal);
  a_ = 0.5 * major_;
  b_ = std::sqrt(std::max(0.0, a_ * a_ - 0.25 * focal * focal));
  const Vec3d u = focal > 1e-12 ? Vec3d((f1 - f0) / focal) : Vec3d::UnitX();
  // Any orthonormal completion of u.
  const Vec3d helper = std::abs(u.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  const Vec3d v = u.cross(helper).normalized();
  R_.col(0) = u;
  R_.col(1) = v;
  R_.col(2) = u.cross(v);
}

Vec3d ProlateSpheroid::sample(Rng& rng) const {
  // A uniform point of the unit ball under the linear map diag(a, b, b) is uniform in the
  // spheroid (linear maps scale all volumes alike).
  const Vec3d p = rng.in_unit_ball();
  return c_ + R_ * Vec3d(a_ * p.x(), b_ * p.y(), b_ * p.z());
}

}  // namespace vsep
