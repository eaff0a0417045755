#include "formfactor/embree_scene.h"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <limits>
#include <mutex>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>

#include "base/error.h"
#include "formfactor/hemicube.h"

namespace rad {

namespace {

const char* errorName(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN: return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT: return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION: return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY: return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU: return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED: return "RTC_ERROR_CANCELLED";
  }
  return "RTC_ERROR_?";
}

constexpr float kInf = std::numeric_limits<float>::infinity();

}  // namespace

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  glm::dvec3 shift{0.0};  // Embree sees vertices relative to the bounds' centre, in float
  mutable std::mutex mutex;
  mutable std::string error;  // the first error the callback saw, empty if none
  std::atomic<bool> failed{false};

  static void onError(void* user, RTCError code, const char* str) {
    auto* self = static_cast<Impl*>(user);
    std::lock_guard<std::mutex> lock(self->mutex);
    if (self->error.empty()) self->error = std::string(errorName(code)) + ": " + (str ? str : "");
    self->failed.store(true);
  }

  void local(const WorldRay& r, float* o, float* d) const {
    glm::dvec3 p = r.origin - shift;
    o[0] = float(p.x), o[1] = float(p.y), o[2] = float(p.z);
    d[0] = float(r.dir.x), d[1] = float(r.dir.y), d[2] = float(r.dir.z);
  }
};

EmbreeScene::EmbreeScene(const Geometry& g) : geo_(g), impl_(std::make_unique<Impl>()) {
  offset_ = kRelativeOffset * std::max(g.diagonal, std::numeric_limits<double>::min());
  impl_->device = rtcNewDevice("verbose=0");
  if (!impl_->device)
    throw RuntimeError(std::string("embree: cannot create a device: ") + errorName(rtcGetDeviceError(nullptr)));
  // Registered once: every later Embree call reports through it, checked after each stage.
  rtcSetDeviceErrorFunction(impl_->device, &Impl::onError, impl_.get());
  impl_->shift = 0.5 * (g.boundsMin + g.boundsMax);
  if (!std::isfinite(impl_->shift.x)) impl_->shift = glm::dvec3(0.0);

  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  if (g.triangleCount() > 0) {
    RTCGeometry mesh = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(mesh, RTC_BUILD_QUALITY_HIGH);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), g.vertices.size()));
    auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(uint32_t), g.triangleCount()));
    check("allocating the triangle buffers");
    for (size_t i = 0; i < g.vertices.size(); ++i) {
      glm::dvec3 p = g.vertices[i] - impl_->shift;
      v[3 * i] = float(p.x), v[3 * i + 1] = float(p.y), v[3 * i + 2] = float(p.z);
    }
    std::copy(g.triangles.begin(), g.triangles.end(), idx);
    rtcCommitGeometry(mesh);
    rtcAttachGeometryByID(impl_->scene, mesh, 0);
    rtcReleaseGeometry(mesh);
  }
  rtcCommitScene(impl_->scene);
  check("building the scene");
}

EmbreeScene::~EmbreeScene() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

void EmbreeScene::check(const char* during) const {
  if (!impl_->failed.load(std::memory_order_relaxed)) return;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (!impl_->error.empty()) throw RuntimeError("embree: " + impl_->error + " (while " + during + ")");
}

// Fills a packet with rays[first, first + 16) (lanes past the end repeat the last ray and are
// invalid); returns how many lanes are valid.
template <class Impl>  // EmbreeScene::Impl, private to the class
size_t fillPacket(const Impl& impl, std::span<const WorldRay> rays, size_t first, RTCRay16& p, int* valid) {
  const size_t m = std::min<size_t>(16, rays.size() - first);
  for (size_t k = 0; k < 16; ++k) {
    valid[k] = k < m ? -1 : 0;
    const WorldRay& r = rays[first + std::min(k, m - 1)];
    float o[3], d[3];
    impl.local(r, o, d);
    p.org_x[k] = o[0], p.org_y[k] = o[1], p.org_z[k] = o[2];
    p.dir_x[k] = d[0], p.dir_y[k] = d[1], p.dir_z[k] = d[2];
    p.tnear[k] = 0.0f;
    p.tfar[k] = float(r.tfar);
    p.time[k] = 0.0f;
    p.mask[k] = 0xFFFFFFFFu;
    p.id[k] = unsigned(k);
    p.flags[k] = 0;
  }
  return m;
}

void EmbreeScene::occluded(std::span<const WorldRay> rays, std::span<uint8_t> blocked, RayBatching batching) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  const size_t n = rays.size();
  if (batching == RayBatching::Packet16) {
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (size_t first = 0; first < n; first += 16) {
      alignas(64) RTCRay16 p;
      alignas(64) int valid[16];
      const size_t m = fillPacket(*impl_, rays, first, p, valid);
      rtcOccluded16(valid, impl_->scene, &ctx, &p);
      for (size_t k = 0; k < m; ++k) blocked[first + k] = p.tfar[k] == -kInf;
    }
  } else {
    std::vector<RTCRay> rs(batching == RayBatching::Stream ? n : 1);
    if (batching == RayBatching::Stream) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (size_t k = 0; k < n; ++k) {
      RTCRay& r = rs[batching == RayBatching::Stream ? k : 0];
      impl_->local(rays[k], &r.org_x, &r.dir_x);
      r.tnear = 0.0f;
      r.tfar = float(rays[k].tfar);
      r.time = 0.0f;
      r.mask = 0xFFFFFFFFu;
      r.id = unsigned(k);
      r.flags = 0;
      if (batching == RayBatching::Single) {
        rtcOccluded1(impl_->scene, &ctx, &r);
        blocked[k] = r.tfar == -kInf;
      }
    }
    if (batching == RayBatching::Stream) {
      rtcOccluded1M(impl_->scene, &ctx, rs.data(), unsigned(n), sizeof(RTCRay));
      for (size_t k = 0; k < n; ++k) blocked[k] = rs[k].tfar == -kInf;
    }
  }
  check("casting shadow rays");
}

void EmbreeScene::firstHit(std::span<const WorldRay> rays, std::span<uint32_t> element, RayBatching batching,
                           std::span<float> distance) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  const size_t n = rays.size();
  // The side of the triangle comes from the element's own normal, not Embree's Ng convention.
  auto resolve = [&](size_t k, unsigned primID, float t) {
    uint32_t id = kNoElement;
    if (primID != RTC_INVALID_GEOMETRY_ID) {
      uint32_t e = geo_.triangleElement[primID];
      if (glm::dot(geo_.elements[e].normal, rays[k].dir) < 0.0) id = e;
    }
    element[k] = id;
    if (!distance.empty()) distance[k] = primID != RTC_INVALID_GEOMETRY_ID ? t : kInf;
  };
  if (batching == RayBatching::Packet16) {
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (size_t first = 0; first < n; first += 16) {
      alignas(64) RTCRayHit16 p;
      alignas(64) int valid[16];
      const size_t m = fillPacket(*impl_, rays, first, p.ray, valid);
      for (size_t k = 0; k < 16; ++k) p.hit.geomID[k] = p.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect16(valid, impl_->scene, &ctx, &p);
      for (size_t k = 0; k < m; ++k)
        resolve(first + k, p.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID ? RTC_INVALID_GEOMETRY_ID : p.hit.primID[k],
                p.ray.tfar[k]);
    }
    check("casting rays");
    return;
  }
  std::vector<RTCRayHit> rs(batching == RayBatching::Stream ? n : 1);
  if (batching == RayBatching::Stream) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (size_t k = 0; k < n; ++k) {
    RTCRayHit& r = rs[batching == RayBatching::Stream ? k : 0];
    impl_->local(rays[k], &r.ray.org_x, &r.ray.dir_x);
    r.ray.tnear = 0.0f;
    r.ray.tfar = float(rays[k].tfar);
    r.ray.time = 0.0f;
    r.ray.mask = 0xFFFFFFFFu;
    r.ray.id = unsigned(k);
    r.ray.flags = 0;
    r.hit.geomID = r.hit.primID = RTC_INVALID_GEOMETRY_ID;
    if (batching == RayBatching::Single) {
      rtcIntersect1(impl_->scene, &ctx, &r);
      resolve(k, r.hit.geomID == RTC_INVALID_GEOMETRY_ID ? RTC_INVALID_GEOMETRY_ID : r.hit.primID, r.ray.tfar);
    }
  }
  if (batching == RayBatching::Stream) {
    rtcIntersect1M(impl_->scene, &ctx, rs.data(), unsigned(n), sizeof(RTCRayHit));
    for (size_t k = 0; k < n; ++k)
      resolve(k, rs[k].hit.geomID == RTC_INVALID_GEOMETRY_ID ? RTC_INVALID_GEOMETRY_ID : rs[k].hit.primID,
              rs[k].ray.tfar);
  }
  check("casting rays");
}

uint32_t EmbreeScene::firstHit(const glm::dvec3& origin, const glm::dvec3& dir) const {
  WorldRay r{origin, dir, std::numeric_limits<double>::infinity()};
  uint32_t e = kNoElement;
  firstHit(std::span<const WorldRay>(&r, 1), std::span<uint32_t>(&e, 1), RayBatching::Single);
  return e;
}

}  // namespace rad
