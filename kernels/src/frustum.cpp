#include "vsep/kernels/frustum.hpp"

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#include "vsep/kernels/detail/avx2_switch.hpp"
#ifdef VSEP_HAVE_AVX2_PATHS
#include <immintrin.h>
#endif
#include <cmath>
#include <stdexcept>

namespace vsep {
namespace {

constexpr double kMaxFovRad = deg_to_rad(170.0);  // the ray set grows without bound at 180°
constexpr double kMaxPitchRad = deg_to_rad(90.0);

[[noreturn]] void fail(const std::string& prefix, const std::string& what) {
  throw std::invalid_argument(prefix + "." + what);
}

}  // namespace

void validate(const CameraModel& c, const std::string& prefix) {
  auto fov_ok = [](double a) { return std::isfinite(a) && a > 0.0 && a <= kMaxFovRad; };
  if (!fov_ok(c.fov_vertical_rad))
    fail(prefix,
         "fov_vertical_rad must lie in (0, 170°], got " + std::to_string(c.fov_vertical_rad));
  if (!fov_ok(c.fov_horizontal_rad))
    fail(prefix,
         "fov_horizontal_rad must lie in (0, 170°], got " + std::to_string(c.fov_horizontal_rad));
  if (!std::isfinite(c.pitch_down_rad) || std::abs(c.pitch_down_rad) > kMaxPitchRad)
    fail(prefix, "pitch_down_rad must lie in [-90°, 90°], got " + std::to_string(c.pitch_down_rad));
  if (!std::isfinite(c.max_range_m) || c.max_range_m <= 0.0)
    fail(prefix, "max_range_m must be finite and > 0, got " + std::to_string(c.max_range_m));
}

Eigen::Matrix3d camera_rotation(const CameraModel& camera, double yaw_rad) {
  return Eigen::AngleAxisd(yaw_rad, Vec3d::UnitZ()).toRotationMatrix() *
         camera_mount(camera.pitch_down_rad).linear();
}

Frustum::Frustum(const CameraModel& camera, const State4& state)
    : Frustum(camera, camera_mount(camera.pitch_down_rad).linear(), state) {}

Frustum::Frustum(const CameraModel& camera, const Eigen::Matrix3d& R_B_C, const State4& state)
    : origin_(state.position),
      R_W_C_(Eigen::AngleAxisd(state.yaw_rad, Vec3d::UnitZ()).toRotationMatrix() * R_B_C),
      tan_half_h_(std::tan(0.5 * camera.fov_horizontal_rad)),
      tan_half_v_(std::tan(0.5 * camera.fov_vertical_rad)),
      inv_norm_h_(1.0 / std::sqrt(1.0 + tan_half_h_ * tan_half_h_)),
      inv_norm_v_(1.0 / std::sqrt(1.0 + tan_half_v_ * tan_half_v_)),
      max_range_(camera.max_range_m),
      max_range_sq_(camera.max_range_m * camera.max_range_m) {}

namespace {

detail::Avx2Switch g_avx2;

#ifdef VSEP_HAVE_AVX2_PATHS

/// The camera's constants for the lanes of may_intersect_balls.
struct BallTest {
  double o[3], r[3][3], th, tv, nh, nv, range;  // r[i][j] = R_W_C(i, j)
};

// The SSE2 loop of may_intersect_balls with four balls per AVX instruction, on CPUs that have
// AVX2 (chosen at run time; the build targets baseline x86-64): the same operations in the
// same order, and no FMA (-ffp-contract=off, CMakeLists.txt). Returns the balls it has done, a
// multiple of 4; adds the kept ones' indices to out at kept.
__attribute__((target("avx2"))) std::size_t balls_avx2(const BallTest& t, const double* x,
                                                       const double* y, const double* z,
                                                       const double* radius, std::size_t n,
                                                       uint32_t* out, std::size_t& kept) {
  const __m256d ox = _mm256_set1_pd(t.o[0]), oy = _mm256_set1_pd(t.o[1]),
                oz = _mm256_set1_pd(t.o[2]);
  const __m256d range = _mm256_set1_pd(t.range), zero = _mm256_setzero_pd();
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(x + i), ox);
    const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(y + i), oy);
    const __m256d dz = _mm256_sub_pd(_mm256_loadu_pd(z + i), oz);
    const __m256d rad = _mm256_loadu_pd(radius + i);
    const __m256d neg_rad = _mm256_sub_pd(zero, rad);
    const __m256d reach = _mm256_add_pd(range, rad);
    const __m256d d_sq = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                       _mm256_mul_pd(dz, dz));
    __m256d c[3];  // camera coordinates (a lambda would not inherit the function's target)
    for (int j = 0; j < 3; ++j)
      c[j] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(t.r[0][j]), dx),
                                         _mm256_mul_pd(_mm256_set1_pd(t.r[1][j]), dy)),
                           _mm256_mul_pd(_mm256_set1_pd(t.r[2][j]), dz));
    const __m256d hz = _mm256_mul_pd(_mm256_set1_pd(t.th), c[2]);
    const __m256d vz = _mm256_mul_pd(_mm256_set1_pd(t.tv), c[2]);
    const __m256d nh = _mm256_set1_pd(t.nh), nv = _mm256_set1_pd(t.nv);
    __m256d keep = _mm256_cmp_pd(d_sq, _mm256_mul_pd(reach, reach), _CMP_NGT_UQ);
    keep = _mm256_and_pd(
        keep, _mm256_cmp_pd(_mm256_mul_pd(_mm256_sub_pd(hz, c[0]), nh), neg_rad, _CMP_GE_OQ));
    keep = _mm256_and_pd(
        keep, _mm256_cmp_pd(_mm256_mul_pd(_mm256_add_pd(hz, c[0]), nh), neg_rad, _CMP_GE_OQ));
    keep = _mm256_and_pd(
        keep, _mm256_cmp_pd(_mm256_mul_pd(_mm256_sub_pd(vz, c[1]), nv), neg_rad, _CMP_GE_OQ));
    keep = _mm256_and_pd(
        keep, _mm256_cmp_pd(_mm256_mul_pd(_mm256_add_pd(vz, c[1]), nv), neg_rad, _CMP_GE_OQ));
    const int bits = _mm256_movemask_pd(keep);
    for (int l = 0; l < 4; ++l) {  // written always, counted when kept
      out[kept] = static_cast<uint32_t>(i + static_cast<std::size_t>(l));
      kept += static_cast<std::size_t>(bits >> l & 1);
    }
  }
  return i;
}

#endif

}  // namespace

bool Frustum::use_avx2(bool on) {
  return g_avx2.set(on);
}

std::size_t Frustum::may_intersect_balls(const double* x, const double* y, const double* z,
                                         const double* radius, std::size_t n, uint32_t* out) const {
  std::size_t kept = 0, i = 0;
#ifdef VSEP_HAVE_AVX2_PATHS
  if (g_avx2.on()) {
    const BallTest t{{origin_.x(), origin_.y(), origin_.z()},
                     {{R_W_C_(0, 0), R_W_C_(0, 1), R_W_C_(0, 2)},
                      {R_W_C_(1, 0), R_W_C_(1, 1), R_W_C_(1, 2)},
                      {R_W_C_(2, 0), R_W_C_(2, 1), R_W_C_(2, 2)}},
                     tan_half_h_,
                     tan_half_v_,
                     inv_norm_h_,
                     inv_norm_v_,
                     max_range_};
    i = balls_avx2(t, x, y, z, radius, n, out, kept);
  }
#endif
#ifdef __SSE2__
  // may_intersect_ball's expressions on two lanes, all five tests evaluated and their masks
  // combined.
  const Eigen::Matrix3d& R = R_W_C_;
  const __m128d ox = _mm_set1_pd(origin_.x()), oy = _mm_set1_pd(origin_.y()),
                oz = _mm_set1_pd(origin_.z());
  const __m128d range = _mm_set1_pd(max_range_), zero = _mm_setzero_pd();
  for (; i + 2 <= n; i += 2) {
    const __m128d dx = _mm_sub_pd(_mm_loadu_pd(x + i), ox);
    const __m128d dy = _mm_sub_pd(_mm_loadu_pd(y + i), oy);
    const __m128d dz = _mm_sub_pd(_mm_loadu_pd(z + i), oz);
    const __m128d rad = _mm_loadu_pd(radius + i);
    const __m128d neg_rad = _mm_sub_pd(zero, rad);  // -radius, exact
    const __m128d reach = _mm_add_pd(range, rad);
    const __m128d d_sq =
        _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
    __m128d c[3];  // camera coordinates
    for (int j = 0; j < 3; ++j)
      c[j] = _mm_add_pd(
          _mm_add_pd(_mm_mul_pd(_mm_set1_pd(R(0, j)), dx), _mm_mul_pd(_mm_set1_pd(R(1, j)), dy)),
          _mm_mul_pd(_mm_set1_pd(R(2, j)), dz));
    const __m128d hz = _mm_mul_pd(_mm_set1_pd(tan_half_h_), c[2]);
    const __m128d vz = _mm_mul_pd(_mm_set1_pd(tan_half_v_), c[2]);
    const __m128d nh = _mm_set1_pd(inv_norm_h_), nv = _mm_set1_pd(inv_norm_v_);
    // !(d_sq > reach²): a NaN passes this one, as in may_intersect_ball, and fails the next.
    __m128d keep = _mm_cmpngt_pd(d_sq, _mm_mul_pd(reach, reach));
    keep = _mm_and_pd(keep, _mm_cmpge_pd(_mm_mul_pd(_mm_sub_pd(hz, c[0]), nh), neg_rad));
    keep = _mm_and_pd(keep, _mm_cmpge_pd(_mm_mul_pd(_mm_add_pd(hz, c[0]), nh), neg_rad));
    keep = _mm_and_pd(keep, _mm_cmpge_pd(_mm_mul_pd(_mm_sub_pd(vz, c[1]), nv), neg_rad));
    keep = _mm_and_pd(keep, _mm_cmpge_pd(_mm_mul_pd(_mm_add_pd(vz, c[1]), nv), neg_rad));
    const int bits = _mm_movemask_pd(keep);
    out[kept] = static_cast<uint32_t>(i);  // written always, counted when kept
    kept += static_cast<std::size_t>(bits & 1);
    out[kept] = static_cast<uint32_t>(i + 1);
    kept += static_cast<std::size_t>(bits >> 1);
  }
#endif
  for (; i < n; ++i)
    if (may_intersect_ball(Vec3d(x[i], y[i], z[i]), radius[i]))
      out[kept++] = static_cast<uint32_t>(i);
  return kept;
}

Aabb Frustum::bounding_box() const {
  Aabb box{origin_, origin_};
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const Vec3d corner_C(sx * tan_half_h_ * max_range_, sy * tan_half_v_ * max_range_,
                           max_range_);
      const Vec3d corner_W = origin_ + R_W_C_ * corner_C;
      box.min = box.min.cwiseMin(corner_W);
      box.max = box.max.cwiseMax(corner_W);
    }
  }
  const Vec3d ball(max_range_, max_range_, max_range_);
  box.min = box.min.cwiseMax(origin_ - ball);
  box.max = box.max.cwiseMin(origin_ + ball);
  return box;
}

}  // namespace vsep
