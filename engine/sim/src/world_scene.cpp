#include "vsep/sim/world_scene.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "vsep/kernels/detail/embree_device.hpp"

namespace vsep {
namespace {

void validate_mesh(const WorldMesh& m, std::size_t index) {
  const std::string name = "WorldScene: mesh " + std::to_string(index);
  for (const Vec3f& v : m.vertices_W)
    if (!v.allFinite()) throw std::invalid_argument(name + ": vertices_W has a non-finite vertex");
  if (!m.uv.empty() && m.uv.size() != m.vertices_W.size())
    throw std::invalid_argument(name + ": uv has " + std::to_string(m.uv.size()) +
                                " entries, expected 0 or " + std::to_string(m.vertices_W.size()));
  for (const Vec2f& t : m.uv)
    if (!t.allFinite()) throw std::invalid_argument(name + ": uv has a non-finite entry");
  for (const auto& tri : m.triangles)
    for (const uint32_t i : tri)
      if (i >= m.vertices_W.size())
        throw std::invalid_argument(name + ": triangles has index " + std::to_string(i) +
                                    " >= vertex count " + std::to_string(m.vertices_W.size()));
  if (!m.material.texture.empty() && m.material.texture.type() != CV_8UC3)
    throw std::invalid_argument(name + ": material.texture must be CV_8UC3 (BGR)");
  if (!m.material.rgb.allFinite())
    throw std::invalid_argument(name + ": material.rgb is not finite");
}

void fill_ray(const WorldRay& r, RTCRay& out) {
  out.org_x = r.origin.x();
  out.org_y = r.origin.y();
  out.org_z = r.origin.z();
  out.dir_x = r.dir.x();
  out.dir_y = r.dir.y();
  out.dir_z = r.dir.z();
  out.tnear = r.t_min;
  out.tfar = r.t_max;
  out.time = 0.0f;
  out.mask = 0xFFFFFFFFu;
  out.id = 0;
  out.flags = 0;
}

void fill_rayhit(const WorldRay& r, RTCRayHit& out) {
  fill_ray(r, out.ray);
  out.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  out.hit.primID = RTC_INVALID_GEOMETRY_ID;
  out.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

WorldHit to_hit(const RTCRayHit& rh, const std::vector<WorldMesh>& meshes) {
  WorldHit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.t = rh.ray.tfar;
  h.mesh = rh.hit.geomID;
  h.object = meshes[h.mesh].object_id;
  h.triangle = rh.hit.primID;
  h.u = rh.hit.u;
  h.v = rh.hit.v;
  Vec3f n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  n.normalize();
  const Vec3f d(rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z);
  h.normal_W = n.dot(d) > 0.0f ? Vec3f(-n) : n;
  return h;
}

Vec3f sample_texels(const uint8_t* data, int W, int H, std::size_t step, const Vec2f& uv,
                    bool repeat);

float wrap01(float x) {
  return x - std::floor(x);
}

}  // namespace

struct WorldScene::Embree {
  std::shared_ptr<EmbreeDevice> device;
  RTCScene scene = nullptr;
  ~Embree() {
    if (scene != nullptr) rtcReleaseScene(scene);
  }
};

WorldScene::WorldScene(std::vector<WorldMesh> meshes) : meshes_(std::move(meshes)) {
  for (std::size_t i = 0; i < meshes_.size(); ++i)
    validate_mesh(meshes_[i], i);
  for (const WorldMesh& m : meshes_) {
    Surface sf;
    sf.rgb = m.material.rgb;
    if (!m.material.texture.empty() && !m.uv.empty()) {
      sf.texels = m.material.texture.data;
      sf.width = m.material.texture.cols;
      sf.height = m.material.texture.rows;
      sf.step = m.material.texture.step[0];
      sf.repeat = m.material.repeat;
    }
    surfaces_.push_back(sf);
  }

  embree_ = std::make_unique<Embree>();
  embree_->device = EmbreeDevice::shared();
  const EmbreeDevice& dev = *embree_->device;
  const RTCDevice device = dev.handle();
  embree_->scene = rtcNewScene(device);
  dev.throw_if_error("WorldScene: rtcNewScene");
  rtcSetSceneFlags(embree_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(embree_->scene, RTC_BUILD_QUALITY_HIGH);

  bool any_vertex = false;
  for (std::size_t i = 0; i < meshes_.size(); ++i) {
    const WorldMesh& m = meshes_[i];
    for (const Vec3f& v : m.vertices_W) {
      const Vec3d p = v.cast<double>();
      if (!any_vertex) {
        bounds_ = {p, p};
        any_vertex = true;
      }
      bounds_.min = bounds_.min.cwiseMin(p);
      bounds_.max = bounds_.max.cwiseMax(p);
    }
    num_triangles_ += m.triangles.size();
    if (m.triangles.empty()) continue;

    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.vertices_W.size()));
    auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), m.triangles.size()));
    if (vb == nullptr || ib == nullptr) {
      rtcReleaseGeometry(g);
      dev.throw_if_error("WorldScene: rtcSetNewGeometryBuffer");
      throw std::runtime_error("WorldScene: rtcSetNewGeometryBuffer failed");
    }
    for (std::size_t k = 0; k < m.vertices_W.size(); ++k)
      for (int a = 0; a < 3; ++a)
        vb[3 * k + static_cast<std::size_t>(a)] = m.vertices_W[k][a];
    for (std::size_t k = 0; k < m.triangles.size(); ++k)
      for (std::size_t a = 0; a < 3; ++a)
        ib[3 * k + a] = m.triangles[k][a];
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(embree_->scene, g, static_cast<unsigned>(i));  // geomID == index
    rtcReleaseGeometry(g);
    dev.throw_if_error("WorldScene: attaching a mesh");
  }
  rtcCommitScene(embree_->scene);
  dev.throw_if_error("WorldScene: rtcCommitScene");
}

WorldScene::~WorldScene() = default;
WorldScene::WorldScene(WorldScene&&) noexcept = default;
WorldScene& WorldScene::operator=(WorldScene&&) noexcept = default;

WorldHit WorldScene::intersect(const WorldRay& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  fill_rayhit(ray, rh);
  rtcIntersect1(embree_->scene, &ctx, &rh);
  return to_hit(rh, meshes_);
}

void WorldScene::intersect(std::span<const WorldRay> rays, std::span<WorldHit> hits,
                           RayCoherence coherence) const {
  constexpr std::size_t kChunk = 256;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = coherence == RayCoherence::kCoherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT
                                                   : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  std::array<RTCRayHit, kChunk> buffer;
  const std::size_t n = std::min(rays.size(), hits.size());
  for (std::size_t begin = 0; begin < n; begin += kChunk) {
    const std::size_t count = std::min(kChunk, n - begin);
    for (std::size_t i = 0; i < count; ++i)
      fill_rayhit(rays[begin + i], buffer[i]);
    rtcIntersect1M(embree_->scene, &ctx, buffer.data(), static_cast<unsigned>(count),
                   sizeof(RTCRayHit));
    for (std::size_t i = 0; i < count; ++i)
      hits[begin + i] = to_hit(buffer[i], meshes_);
  }
}

bool WorldScene::occluded(const WorldRay& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  fill_ray(ray, r);
  rtcOccluded1(embree_->scene, &ctx, &r);
  return r.tfar == -std::numeric_limits<float>::infinity();
}

bool WorldScene::visible(const Vec3d& from_W, const Vec3d& to_W, double end_tolerance_m) const {
  const Vec3d d = to_W - from_W;
  const double length = d.norm();
  if (length <= end_tolerance_m) return true;
  WorldRay ray;
  ray.origin = from_W.cast<float>();
  ray.dir = (d / length).cast<float>();
  ray.t_min = 0.0f;
  ray.t_max = static_cast<float>(length - end_tolerance_m);
  return !occluded(ray);
}

Vec2f WorldScene::uv_of(const WorldHit& hit) const {
  if (!hit.hit()) return Vec2f::Zero();
  const WorldMesh& m = meshes_[hit.mesh];
  if (m.uv.empty()) return Vec2f::Zero();
  const auto& tri = m.triangles[hit.triangle];
  return (1.0f - hit.u - hit.v) * m.uv[tri[0]] + hit.u * m.uv[tri[1]] + hit.v * m.uv[tri[2]];
}

Vec3f WorldScene::albedo_of(const WorldHit& hit) const {
  if (!hit.hit()) return Vec3f::Zero();
  const Surface& sf = surfaces_[hit.mesh];
  if (sf.texels == nullptr) return sf.rgb;
  return sf.rgb.cwiseProduct(
      sample_texels(sf.texels, sf.width, sf.height, sf.step, uv_of(hit), sf.repeat));
}

namespace {

/// Hot in the renderer (one call per textured pixel): no libm calls, no integer division.
Vec3f sample_texels(const uint8_t* data, int W, int H, std::size_t step, const Vec2f& uv,
                    bool repeat) {
  float u = uv.x(), v = uv.y();
  if (repeat) {
    u = wrap01(u);
    v = wrap01(v);
  } else {
    u = std::clamp(u, 0.0f, 1.0f);
    v = std::clamp(v, 0.0f, 1.0f);
  }
  // Texel centres at ((i + 0.5) / W, 1 - (j + 0.5) / H): row 0 is the top of the image.
  // x, y are in [-0.5, W - 0.5], so truncating x + 1 is floor(x) + 1.
  const float x = u * static_cast<float>(W) - 0.5f;
  const float y = (1.0f - v) * static_cast<float>(H) - 0.5f;
  int x0 = static_cast<int>(x + 1.0f) - 1, y0 = static_cast<int>(y + 1.0f) - 1;
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  int x1 = x0 + 1, y1 = y0 + 1;
  if (repeat) {
    if (x0 < 0) x0 = W - 1;
    if (x1 >= W) x1 = 0;
    if (y0 < 0) y0 = H - 1;
    if (y1 >= H) y1 = 0;
  } else {
    x0 = std::max(x0, 0);
    x1 = std::min(x1, W - 1);
    y0 = std::max(y0, 0);
    y1 = std::min(y1, H - 1);
  }
  const uint8_t* r0 = data + static_cast<std::size_t>(y0) * step;
  const uint8_t* r1 = data + static_cast<std::size_t>(y1) * step;
  const float w00 = (1.0f - fx) * (1.0f - fy), w10 = fx * (1.0f - fy);
  const float w01 = (1.0f - fx) * fy, w11 = fx * fy;
  const auto i0 = static_cast<std::size_t>(3 * x0), i1 = static_cast<std::size_t>(3 * x1);
  Vec3f out;
  for (std::size_t c = 0; c < 3; ++c)  // BGR -> RGB
    out[static_cast<Eigen::Index>(2 - c)] =
        (w00 * r0[i0 + c] + w10 * r0[i1 + c] + w01 * r1[i0 + c] + w11 * r1[i1 + c]) *
        (1.0f / 255.0f);
  return out;
}

}  // namespace

Vec3f sample_texture(const cv::Mat& bgr, const Vec2f& uv, bool repeat) {
  return sample_texels(bgr.data, bgr.cols, bgr.rows, bgr.step[0], uv, repeat);
}

}  // namespace vsep
