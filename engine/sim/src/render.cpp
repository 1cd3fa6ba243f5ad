#include "vsep/sim/render.hpp"

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vsep {
namespace {

constexpr int kTilePx = 16;

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// Uniform in (0, 1) from the top 53 bits.
double to_unit(uint64_t x) {
  return (static_cast<double>(x >> 11) + 0.5) * 0x1.0p-53;
}

/// Applies the noise model to one valid depth z (> 0); returns the measured depth or 0.
float noisy_depth(float z, const DepthNoiseConfig& noise, uint64_t pixel_key) {
  const uint64_t a = splitmix64(pixel_key);
  const uint64_t b = splitmix64(a);
  const uint64_t c = splitmix64(b);
  if (noise.dropout_probability > 0.0 && to_unit(c) < noise.dropout_probability) return 0.0f;
  const double sigma = noise.sigma_0_m + noise.sigma_per_m2 * static_cast<double>(z) * z;
  if (sigma <= 0.0) return z;
  // Box-Muller.
  const double g =
      std::sqrt(-2.0 * std::log(to_unit(a))) * std::cos(2.0 * std::numbers::pi * to_unit(b));
  const double measured = z + sigma * g;
  return measured > 0.0 ? static_cast<float>(measured) : 0.0f;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("RenderConfig." + what);
}

}  // namespace

void RenderConfig::validate() const {
  require(std::isfinite(max_depth_m) && max_depth_m > 0.0, "max_depth_m must be finite and > 0");
  require(light_dir_W.allFinite() && std::abs(light_dir_W.norm() - 1.0f) < 1e-3f,
          "light_dir_W must be a unit vector");
  require(std::isfinite(ambient) && ambient >= 0.0f, "ambient must be finite and >= 0");
  require(std::isfinite(diffuse) && diffuse >= 0.0f, "diffuse must be finite and >= 0");
  require(background_rgb.allFinite(), "background_rgb must be finite");
  require(std::isfinite(noise.sigma_0_m) && noise.sigma_0_m >= 0.0,
          "noise.sigma_0_m must be finite and >= 0");
  require(std::isfinite(noise.sigma_per_m2) && noise.sigma_per_m2 >= 0.0,
          "noise.sigma_per_m2 must be finite and >= 0");
  require(noise.dropout_probability >= 0.0 && noise.dropout_probability <= 1.0,
          "noise.dropout_probability must be in [0, 1]");
}

Vec3f shade(const WorldScene& scene, const WorldHit& hit, const RenderConfig& config) {
  if (!hit.hit()) return config.background_rgb;
  const float lambert = std::max(0.0f, hit.normal_W.dot(config.light_dir_W));
  return scene.albedo_of(hit) * (config.ambient + config.diffuse * lambert);
}

RenderedView render_rgbd(const WorldScene& scene, const PinholeIntrinsics& K, const Pose& T_W_C,
                         const RenderConfig& config, uint64_t noise_stream, bool with_object_ids) {
  assert(K.valid() && is_finite(T_W_C));
  RenderedView out;
  out.bgr.create(K.height, K.width, CV_8UC3);
  out.depth_m.create(K.height, K.width, CV_32FC1);
  if (with_object_ids) out.object_ids.create(K.height, K.width, CV_32SC1);

  const Eigen::Matrix3f R = T_W_C.linear().cast<float>();
  const Vec3f origin = T_W_C.translation().cast<float>();
  const float max_depth = static_cast<float>(config.max_depth_m);
  const bool noisy = config.noise.enabled();
  const uint64_t stream_key = splitmix64(config.noise.seed ^ splitmix64(noise_stream));

  const int tiles_x = (K.width + kTilePx - 1) / kTilePx;
  const int tiles_y = (K.height + kTilePx - 1) / kTilePx;
  tbb::parallel_for(
      tbb::blocked_range2d<int>(0, tiles_y, 1, 0, tiles_x, 1), [&](const auto& range) {
        std::array<WorldRay, kTilePx * kTilePx> rays;
        std::array<WorldHit, kTilePx * kTilePx> hits;
        for (int ty = range.rows().begin(); ty < range.rows().end(); ++ty) {
          for (int tx = range.cols().begin(); tx < range.cols().end(); ++tx) {
            const int u0 = tx * kTilePx, v0 = ty * kTilePx;
            const int u1 = std::min(u0 + kTilePx, K.width), v1 = std::min(v0 + kTilePx, K.height);
            std::size_t n = 0;
            for (int v = v0; v < v1; ++v) {
              for (int u = u0; u < u1; ++u) {
                WorldRay& r = rays[n++];
                r.origin = origin;
                r.dir = R * K.unproject(u, v).cast<float>();  // unit optical-axis component
              }
            }
            scene.intersect(std::span<const WorldRay>(rays.data(), n),
                            std::span<WorldHit>(hits.data(), n), RayCoherence::kCoherent);
            n = 0;
            for (int v = v0; v < v1; ++v) {
              auto* bgr = out.bgr.ptr<cv::Vec3b>(v);
              auto* depth = out.depth_m.ptr<float>(v);
              int32_t* ids = with_object_ids ? out.object_ids.ptr<int32_t>(v) : nullptr;
              for (int u = u0; u < u1; ++u) {
                const WorldHit& h = hits[n++];
                const Vec3f rgb = shade(scene, h, config);
                for (int c = 0; c < 3; ++c)
                  bgr[u][2 - c] =
                      static_cast<uint8_t>(std::clamp(rgb[c], 0.0f, 1.0f) * 255.0f + 0.5f);
                float z = h.hit() && h.t <= max_depth ? h.t : 0.0f;
                if (noisy && z > 0.0f) {
                  const auto pixel = static_cast<uint64_t>(v) * static_cast<uint64_t>(K.width) +
                                     static_cast<uint64_t>(u);
                  z = noisy_depth(z, config.noise, stream_key ^ splitmix64(pixel));
                }
                depth[u] = z;
                if (ids != nullptr) ids[u] = h.hit() ? static_cast<int32_t>(h.object) : -1;
              }
            }
          }
        }
      });
  return out;
}

}  // namespace vsep
