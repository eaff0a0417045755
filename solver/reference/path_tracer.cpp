#include "reference/path_tracer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>

#include "base/clock.h"
#include "base/error.h"
#include "base/parallel.h"
#include "formfactor/light_irradiance.h"
#include "mesh/geometry.h"

namespace rad {

using glm::dvec3;

double luminanceRec709(const float* rgb) { return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]; }

namespace {

double lum(const dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

// PCG32 (O'Neill), one stream per pixel, seeded through splitmix64 from (seed, pixel).
uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

struct Rng {
  uint64_t state = 0, inc = 1;
  Rng(uint64_t seed, uint64_t stream) {
    inc = (splitmix64(stream ^ 0xA5A5A5A5DEADBEEFull) << 1) | 1u;
    state = splitmix64(seed + 0x632BE59BD9B4E019ull * (stream + 1));
    next();
  }
  uint32_t next() {
    uint64_t old = state;
    state = old * 6364136223846793005ull + inc;
    uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
  }
  // Uniform in [0, 1), 53 bits.
  double uniform() {
    uint64_t hi = next(), lo = next();
    return double(((hi << 32) | lo) >> 11) * 0x1.0p-53;
  }
};

struct Triangle {
  dvec3 p0, e1, e2;   // p0, p1 - p0, p2 - p0
  dvec3 normal;       // unit, the front (counter-clockwise) side
  double area = 0.0;
  uint32_t surface = 0;
  dvec3 reflectance{0.0};
  dvec3 radiance{0.0};  // emitted, E / pi
  bool twoSided = false;
  double lightPick = 0.0;  // probability that next-event estimation picks this triangle
};

// The scene's facets as triangles, each knowing its surface, material and sides. Meshed with
// element = patch size: the triangles of the bake's patches, planar pieces of the same surfaces.
std::vector<Triangle> sceneTriangles(const Scene& scene, std::vector<float>& vertices, std::vector<uint32_t>& index) {
  Scene oneSided = scene;  // two sides are one triangle here, shaded on both sides
  for (Surface& s : oneSided.surfaces) s.twoSided = false;
  oneSided.solver.element_size = oneSided.solver.patch_size;
  const Geometry g = buildGeometry(oneSided);
  std::vector<Triangle> tris;
  tris.reserve(g.triangleCount());
  vertices.clear();
  index.clear();
  for (size_t t = 0; t < g.triangleCount(); ++t) {
    const Element& el = g.elements[g.triangleElement[t]];
    const dvec3 a = g.vertices[g.triangles[3 * t]], b = g.vertices[g.triangles[3 * t + 1]],
                c = g.vertices[g.triangles[3 * t + 2]];
    Triangle tr;
    tr.p0 = a, tr.e1 = b - a, tr.e2 = c - a;
    dvec3 n = glm::cross(tr.e1, tr.e2);
    tr.area = 0.5 * glm::length(n);
    if (!(tr.area > 0.0)) continue;  // a sliver shows nothing and emits nothing
    n = glm::normalize(n);
    if (glm::dot(n, el.normal) < 0.0) n = -n;
    tr.normal = n;
    tr.surface = el.surface;
    const Material& m = scene.materials[el.material];
    tr.reflectance = m.reflectance;
    tr.radiance = m.emission / M_PI;
    tr.twoSided = scene.surfaces[el.surface].twoSided;
    for (const dvec3& p : {a, b, c}) {
      index.push_back(uint32_t(vertices.size() / 3));
      vertices.insert(vertices.end(), {float(p.x), float(p.y), float(p.z)});
    }
    tris.push_back(tr);
  }
  return tris;
}

// Orthonormal basis around a unit n (Duff et al. 2017).
void basis(const dvec3& n, dvec3& t, dvec3& b) {
  const double s = std::copysign(1.0, n.z);
  const double a = -1.0 / (s + n.z), c = n.x * n.y * a;
  t = dvec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
  b = dvec3(c, s + n.y * n.y * a, -n.y);
}

struct Tracer {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  dvec3 shift{0.0};
  std::vector<Triangle> tris;
  std::vector<uint32_t> lights;  // triangle indices with emission
  std::vector<double> lightCdf;  // cumulative lightPick over `lights`
  std::vector<Light> sceneLights;  // point, spot, directional: reached only by explicit connection
  double eps = 0.0;              // ray offset, relative to the scene size
  std::mutex mutex;
  std::string error;

  static void onError(void* user, RTCError code, const char* str) {
    auto* self = static_cast<Tracer*>(user);
    std::lock_guard<std::mutex> lock(self->mutex);
    if (self->error.empty()) self->error = "code " + std::to_string(int(code)) + ": " + (str ? str : "");
  }
  void check(const char* during) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!error.empty()) throw RuntimeError("embree: " + error + " (while " + during + ")");
  }

  explicit Tracer(const Scene& s) : sceneLights(s.lights) {
    std::vector<float> v;
    std::vector<uint32_t> idx;
    tris = sceneTriangles(s, v, idx);
    dvec3 lo(INFINITY), hi(-INFINITY);
    for (const Triangle& t : tris)
      for (const dvec3& p : {t.p0, t.p0 + t.e1, t.p0 + t.e2}) lo = glm::min(lo, p), hi = glm::max(hi, p);
    if (tris.empty()) lo = hi = dvec3(0.0);
    shift = 0.5 * (lo + hi);
    eps = 1e-5 * std::max(glm::length(hi - lo), 1e-30);
    for (size_t i = 0; i < v.size(); ++i) v[i] = float(double(v[i]) - shift[i % 3]);

    double total = 0.0;
    for (size_t i = 0; i < tris.size(); ++i)
      if (double p = lum(tris[i].radiance) * tris[i].area * (tris[i].twoSided ? 2.0 : 1.0); p > 0.0) {
        lights.push_back(uint32_t(i));
        total += p;
        lightCdf.push_back(total);
      }
    for (size_t k = 0; k < lights.size(); ++k) {
      Triangle& t = tris[lights[k]];
      t.lightPick = lum(t.radiance) * t.area * (t.twoSided ? 2.0 : 1.0) / total;
      lightCdf[k] /= total;
    }

    device = rtcNewDevice("verbose=0");
    if (!device) throw RuntimeError("embree: cannot create a device");
    rtcSetDeviceErrorFunction(device, &Tracer::onError, this);
    scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    if (!tris.empty()) {
      RTCGeometry mesh = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* vb = static_cast<float*>(
          rtcSetNewGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), v.size() / 3));
      auto* ib = static_cast<uint32_t*>(
          rtcSetNewGeometryBuffer(mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), tris.size()));
      check("allocating the triangle buffers");
      std::copy(v.begin(), v.end(), vb);
      std::copy(idx.begin(), idx.end(), ib);
      rtcCommitGeometry(mesh);
      rtcAttachGeometryByID(scene, mesh, 0);
      rtcReleaseGeometry(mesh);
    }
    rtcCommitScene(scene);
    check("building the scene");
  }
  ~Tracer() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  // The first triangle along a unit direction; returns false on a miss.
  bool intersect(const dvec3& o, const dvec3& d, uint32_t& tri, dvec3& hit) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit r;
    const dvec3 lo = o - shift;
    r.ray.org_x = float(lo.x), r.ray.org_y = float(lo.y), r.ray.org_z = float(lo.z);
    r.ray.dir_x = float(d.x), r.ray.dir_y = float(d.y), r.ray.dir_z = float(d.z);
    r.ray.tnear = 0.0f;
    r.ray.tfar = std::numeric_limits<float>::infinity();
    r.ray.time = 0.0f;
    r.ray.mask = 0xFFFFFFFFu;
    r.ray.id = 0;
    r.ray.flags = 0;
    r.hit.geomID = r.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &r);
    if (r.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    tri = r.hit.primID;
    const Triangle& t = tris[tri];
    // The hit from the barycentrics, in double: exactly on the triangle.
    hit = t.p0 + double(r.hit.u) * t.e1 + double(r.hit.v) * t.e2;
    return true;
  }

  bool occluded(const dvec3& o, const dvec3& d, double tfar) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r;
    const dvec3 lo = o - shift;
    r.org_x = float(lo.x), r.org_y = float(lo.y), r.org_z = float(lo.z);
    r.dir_x = float(d.x), r.dir_y = float(d.y), r.dir_z = float(d.z);
    r.tnear = 0.0f;
    r.tfar = float(tfar);
    r.time = 0.0f;
    r.mask = 0xFFFFFFFFu;
    r.id = 0;
    r.flags = 0;
    rtcOccluded1(scene, &ctx, &r);
    return r.tfar == -std::numeric_limits<float>::infinity();
  }

  uint32_t pickLight(double u) const {
    auto it = std::upper_bound(lightCdf.begin(), lightCdf.end(), u);
    return lights[std::min<size_t>(size_t(it - lightCdf.begin()), lights.size() - 1)];
  }

  // Irradiance at x facing n from the scene's lights, one shadow ray each toward those that
  // light it: a delta light is never hit by a sampled direction, so this is its only path. The
  // bake's conventions exactly (formfactor/light_irradiance.h); a directional light's shadow
  // ray runs to infinity. The shadow ray leaves from the offset point, as the paths do.
  dvec3 lightIrradiance(const dvec3& x, const dvec3& n, uint64_t& rays) const {
    dvec3 E(0.0);
    for (const Light& l : sceneLights) {
      dvec3 wi;
      double dist = 0.0;
      const dvec3 e = unoccludedIrradiance(l, x, n, std::numeric_limits<double>::infinity(), wi, dist);
      if (!(e.x > 0.0 || e.y > 0.0 || e.z > 0.0)) continue;
      ++rays;
      if (!occluded(x + eps * n, wi, dist - 2.0 * eps)) E += e;
    }
    return E;
  }

  // One path from the camera along unit direction d: the radiance it carries back.
  dvec3 radiance(dvec3 o, dvec3 d, Rng& rng, int maxDepth, int rrDepth, uint64_t& rays, int32_t* firstSurface) const {
    dvec3 L(0.0), beta(1.0);
    double prevPdf = 0.0;  // solid-angle pdf of the BSDF sample that made d; 0: camera ray
    for (int depth = 0; depth <= maxDepth; ++depth) {
      uint32_t ti;
      dvec3 p;
      ++rays;
      if (!intersect(o, d, ti, p)) break;
      const Triangle& t = tris[ti];
      if (depth == 0 && firstSurface) *firstSurface = int32_t(t.surface);
      dvec3 n = t.normal;
      double cosIn = -glm::dot(n, d);
      if (cosIn <= 0.0) {
        if (!t.twoSided) break;  // the back of a one-sided surface: black
        n = -n, cosIn = -cosIn;
      }
      if (t.lightPick > 0.0) {
        double w = 1.0;
        if (prevPdf > 0.0) {  // BSDF-sampled hit of an emitter: power heuristic against NEE
          const double dist2 = glm::dot(p - o, p - o);
          const double lightPdf = t.lightPick / t.area * dist2 / cosIn;
          w = prevPdf * prevPdf / (prevPdf * prevPdf + lightPdf * lightPdf);
        }
        L += beta * t.radiance * w;
      }
      if (depth == maxDepth) break;
      const dvec3 f = t.reflectance / M_PI;  // Lambertian BRDF
      if (f.x <= 0.0 && f.y <= 0.0 && f.z <= 0.0) break;
      const dvec3 origin = p + eps * n;

      // Next-event estimation: a point on an emitting triangle chosen by power.
      if (!lights.empty()) {
        const Triangle& lt = tris[pickLight(rng.uniform())];
        double u1 = rng.uniform(), u2 = rng.uniform();
        const double su = std::sqrt(u1);
        const dvec3 q = lt.p0 + su * (1.0 - u2) * lt.e1 + su * u2 * lt.e2;
        dvec3 wi = q - origin;
        const double dist2 = glm::dot(wi, wi), dist = std::sqrt(dist2);
        wi /= dist;
        const double cosS = glm::dot(n, wi);
        double cosL = -glm::dot(lt.normal, wi);
        if (lt.twoSided) cosL = std::abs(cosL);
        if (cosS > 0.0 && cosL > 0.0 && &lt != &t) {
          ++rays;
          if (!occluded(origin, wi, dist - 2.0 * eps)) {
            const double lightPdf = lt.lightPick / lt.area * dist2 / cosL;  // solid angle
            const double bsdfPdf = cosS / M_PI;
            const double w = lightPdf * lightPdf / (lightPdf * lightPdf + bsdfPdf * bsdfPdf);
            L += beta * f * lt.radiance * (cosS / lightPdf * w);
          }
        }
      }

      L += beta * f * lightIrradiance(p, n, rays);

      // BSDF sampling: cosine-weighted; f cos / pdf = reflectance.
      const double r1 = rng.uniform(), r2 = rng.uniform();
      const double rad = std::sqrt(r1), phi = 2.0 * M_PI * r2;
      const double x = rad * std::cos(phi), y = rad * std::sin(phi), z = std::sqrt(std::max(0.0, 1.0 - r1));
      dvec3 tu, tv;
      basis(n, tu, tv);
      d = glm::normalize(x * tu + y * tv + z * n);
      prevPdf = z / M_PI;
      if (!(prevPdf > 0.0)) break;
      beta *= t.reflectance;
      o = origin;
      if (depth >= rrDepth) {  // Russian roulette: the kept paths carry the terminated ones' share
        const double keep = std::min(0.95, std::max({beta.x, beta.y, beta.z}));
        if (rng.uniform() >= keep) break;
        beta /= keep;
      }
    }
    return L;
  }
};

}  // namespace

ImageRGB surfaceIdsAsImage(const SurfaceIdImage& ids) {
  ImageRGB img;
  img.width = ids.width, img.height = ids.height;
  img.rgb.assign(size_t(ids.width) * ids.height * 3, 0.0f);
  for (size_t i = 0; i < ids.id.size(); ++i) {
    img.rgb[3 * i] = float(ids.id[i]);
    img.rgb[3 * i + 1] = ids.coverage[i];
  }
  return img;
}

SurfaceIdImage surfaceIdsFromImage(const ImageRGB& img) {
  SurfaceIdImage ids;
  ids.width = img.width, ids.height = img.height;
  const size_t n = size_t(img.width) * img.height;
  ids.id.resize(n);
  ids.coverage.resize(n);
  for (size_t i = 0; i < n; ++i) {
    ids.id[i] = int32_t(std::lround(img.rgb[3 * i]));
    ids.coverage[i] = img.rgb[3 * i + 1];
  }
  return ids;
}

// Mean relative standard error over lit pixels (the floor of image_compare.h).
void noiseSummary(ReferenceImage& out) {
  double sumY = 0.0;
  size_t surfacePixels = 0;
  for (size_t i = 0; i < out.surfaces.id.size(); ++i)
    if (out.surfaces.id[i] >= 0) sumY += luminanceRec709(&out.radiance.rgb[3 * i]), ++surfacePixels;
  const double floorY = surfacePixels ? 0.01 * sumY / double(surfacePixels) : 0.0;
  double rel = 0.0;
  out.litPixels = 0;
  for (size_t i = 0; i < out.surfaces.id.size(); ++i) {
    const double y = luminanceRec709(&out.radiance.rgb[3 * i]);
    if (out.surfaces.id[i] >= 0 && y > floorY) rel += out.luminanceStdError[i] / y, ++out.litPixels;
  }
  out.meanRelativeStdError = out.litPixels ? rel / double(out.litPixels) : 0.0;
}

ReferenceImage mergeReferences(const std::vector<ReferenceImage>& parts) {
  if (parts.empty()) throw InputError("merge: no references given");
  const ReferenceImage& first = parts[0];
  const size_t n = size_t(first.radiance.width) * first.radiance.height;
  for (const ReferenceImage& p : parts) {
    if (p.radiance.width != first.radiance.width || p.radiance.height != first.radiance.height)
      throw InputError("merge: the references differ in size");
    if (p.surfaces.id != first.surfaces.id) throw InputError("merge: the references show different surfaces (another camera or scene?)");
  }
  ReferenceImage out = first;
  out.spp = 0, out.seconds = 0.0, out.rays = 0;
  for (const ReferenceImage& p : parts) out.spp += p.spp, out.seconds += p.seconds, out.rays += p.rays;
  const double total = out.spp;
  // Pooled mean and variance from each part's mean m_i and standard error SE_i over n_i samples:
  // s_i^2 = n_i SE_i^2, S = sum (n_i - 1) s_i^2 + n_i (m_i - m)^2, SE = sqrt(S / (n - 1) / n).
  auto pool = [&](auto mean, auto se, double& m, double& e) {
    m = 0.0;
    for (const ReferenceImage& p : parts) m += p.spp * mean(p) / total;
    double S = 0.0;
    for (const ReferenceImage& p : parts) {
      const double s2 = p.spp * double(se(p)) * double(se(p)), d = mean(p) - m;
      S += (p.spp - 1) * s2 + p.spp * d * d;
    }
    e = total > 1 ? std::sqrt(S / (total - 1) / total) : 0.0;
  };
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      double m, e;
      pool([&](const ReferenceImage& p) { return double(p.radiance.rgb[3 * i + c]); },
           [&](const ReferenceImage& p) { return p.stdError.rgb[3 * i + c]; }, m, e);
      out.radiance.rgb[3 * i + c] = float(m), out.stdError.rgb[3 * i + c] = float(e);
    }
    double m, e;
    pool([&](const ReferenceImage& p) { return luminanceRec709(&p.radiance.rgb[3 * i]); },
         [&](const ReferenceImage& p) { return p.luminanceStdError[i]; }, m, e);
    out.luminanceStdError[i] = float(e);
    double cov = 0.0;
    for (const ReferenceImage& p : parts) cov += p.spp * double(p.surfaces.coverage[i]) / total;
    out.surfaces.coverage[i] = float(cov);
  }
  noiseSummary(out);
  return out;
}

ReferenceImage downsampleReference(const ReferenceImage& in, int f) {
  const int W = in.radiance.width, H = in.radiance.height;
  if (f < 1 || W % f || H % f)
    throw InputError("downsample: factor " + std::to_string(f) + " does not divide " + std::to_string(W) + "x" +
                     std::to_string(H));
  const int w = W / f, h = H / f;
  ReferenceImage out;
  out.spp = in.spp * f * f, out.seconds = in.seconds, out.rays = in.rays;
  out.radiance.width = out.stdError.width = out.surfaces.width = w;
  out.radiance.height = out.stdError.height = out.surfaces.height = h;
  out.radiance.rgb.assign(size_t(w) * h * 3, 0.0f);
  out.stdError.rgb.assign(size_t(w) * h * 3, 0.0f);
  out.luminanceStdError.assign(size_t(w) * h, 0.0f);
  out.surfaces.id.assign(size_t(w) * h, -1);
  out.surfaces.coverage.assign(size_t(w) * h, 0.0f);
  const double k = 1.0 / (f * f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t o = size_t(y) * w + x;
      dvec3 m(0.0), v(0.0);
      double vy = 0.0;
      std::vector<int32_t> ids;
      for (int sy = 0; sy < f; ++sy)
        for (int sx = 0; sx < f; ++sx) {
          const size_t i = size_t(y * f + sy) * W + size_t(x * f + sx);
          for (int c = 0; c < 3; ++c) {
            m[c] += k * in.radiance.rgb[3 * i + c];
            v[c] += k * k * double(in.stdError.rgb[3 * i + c]) * in.stdError.rgb[3 * i + c];
          }
          vy += k * k * double(in.luminanceStdError[i]) * in.luminanceStdError[i];
          ids.push_back(in.surfaces.id[i]);
        }
      int32_t best = ids[0];
      size_t bestCount = 0;
      for (int32_t id : ids)
        if (size_t c = size_t(std::count(ids.begin(), ids.end(), id)); c > bestCount) best = id, bestCount = c;
      double cov = 0.0;
      for (int sy = 0; sy < f; ++sy)
        for (int sx = 0; sx < f; ++sx) {
          const size_t i = size_t(y * f + sy) * W + size_t(x * f + sx);
          if (in.surfaces.id[i] == best) cov += k * in.surfaces.coverage[i];
        }
      for (int c = 0; c < 3; ++c) out.radiance.rgb[3 * o + c] = float(m[c]), out.stdError.rgb[3 * o + c] = float(std::sqrt(v[c]));
      out.luminanceStdError[o] = float(std::sqrt(vy));
      out.surfaces.id[o] = best;
      out.surfaces.coverage[o] = float(cov);
    }
  noiseSummary(out);
  return out;
}

namespace {

// The bake's camera (raster/camera_view.cpp, shaders/view.vert): a direction
// forward + a tanX right + b tanY down shows at NDC (a, b), and NDC y = -1 is row 0.
struct ViewRays {
  dvec3 fwd, right, down;
  double tanY, tanX;
  int W, H;
  explicit ViewRays(const Camera& cam)
      : fwd(glm::normalize(cam.look_at - cam.position)),
        right(glm::normalize(glm::cross(fwd, cam.up))),
        down(-glm::cross(right, fwd)),
        tanY(std::tan(cam.fov_y_deg * M_PI / 360.0)),
        tanX(tanY * double(cam.width) / double(cam.height)),
        W(cam.width),
        H(cam.height) {}
  dvec3 direction(double px, double py) const {
    const double a = 2.0 * px / W - 1.0, b = 2.0 * py / H - 1.0;
    return glm::normalize(fwd + a * tanX * right + b * tanY * down);
  }
};

// Pixel (x, y) of `out`: opt.spp jittered paths, their mean, standard errors and the
// surface seen through the pixel centre with the fraction of samples that agree.
void renderPixel(const Tracer& tracer, const dvec3& eye, const ViewRays& view, const ReferenceOptions& opt, int x,
                 size_t y, ReferenceImage& out, uint64_t& rowRays) {
  const size_t pix = size_t(y) * view.W + x;
  Rng rng(opt.seed, pix);
  int32_t centre = -1;
  uint64_t r = 0;
  tracer.radiance(eye, view.direction(x + 0.5, y + 0.5), rng, 0, 0, r, &centre);  // the id only
  rowRays += r;
  dvec3 sum(0.0), sum2(0.0);
  double sumY2 = 0.0;
  int same = 0;
  for (int s = 0; s < opt.spp; ++s) {
    const double jx = rng.uniform(), jy = rng.uniform();
    int32_t seen = -1;
    const dvec3 L = tracer.radiance(eye, view.direction(x + jx, y + jy), rng, opt.maxDepth, opt.rouletteDepth, rowRays, &seen);
    same += seen == centre;
    sum += L;
    sum2 += L * L;
    sumY2 += lum(L) * lum(L);
  }
  const double n = opt.spp;
  const dvec3 mean = sum / n;
  for (int c = 0; c < 3; ++c) {
    out.radiance.rgb[3 * pix + c] = float(mean[c]);
    const double var = n > 1 ? std::max(0.0, (sum2[c] - n * mean[c] * mean[c]) / (n - 1)) : 0.0;
    out.stdError.rgb[3 * pix + c] = float(std::sqrt(var / n));
  }
  const double my = lum(mean);
  const double varY = n > 1 ? std::max(0.0, (sumY2 - n * my * my) / (n - 1)) : 0.0;
  out.luminanceStdError[pix] = float(std::sqrt(varY / n));
  out.surfaces.id[pix] = centre;
  out.surfaces.coverage[pix] = float(same / n);
}

}  // namespace

ReferenceImage renderReference(const Scene& scene, const ReferenceOptions& opt) {
  if (!scene.camera) throw InputError(locate(scene.file, "/camera", "the reference renders the camera view; the scene has no camera"));
  const Camera& cam = *scene.camera;
  if (cam.width < 1 || cam.height < 1) throw InputError(locate(scene.file, "/camera", "empty image"));
  if (opt.spp < 1) throw InputError("--spp: expected at least 1 sample per pixel");
  const double t0 = now();
  const Tracer tracer(scene);
  const ViewRays view(cam);
  const int W = cam.width, H = cam.height;

  ReferenceImage out;
  out.spp = opt.spp;
  out.radiance.width = out.stdError.width = W;
  out.radiance.height = out.stdError.height = H;
  out.radiance.rgb.assign(size_t(W) * H * 3, 0.0f);
  out.stdError.rgb.assign(size_t(W) * H * 3, 0.0f);
  out.luminanceStdError.assign(size_t(W) * H, 0.0f);
  out.surfaces.width = W, out.surfaces.height = H;
  out.surfaces.id.assign(size_t(W) * H, -1);
  out.surfaces.coverage.assign(size_t(W) * H, 0.0f);

  std::atomic<uint64_t> rays{0};
  std::atomic<int> rowsDone{0};
  std::mutex progressMutex;
  const unsigned threads = opt.threads ? opt.threads : hardwareThreads();
  parallelFor(size_t(H), [&](size_t y) {
    uint64_t rowRays = 0;
    for (int x = 0; x < W; ++x) renderPixel(tracer, cam.position, view, opt, x, y, out, rowRays);
    rays += rowRays;
    const int done = ++rowsDone;
    if (opt.progress && (done * 100 / H != (done - 1) * 100 / H)) {
      std::lock_guard<std::mutex> lock(progressMutex);
      opt.progress(double(done) / H);
    }
  }, threads);

  noiseSummary(out);
  out.rays = rays.load();
  out.seconds = now() - t0;
  return out;
}

}  // namespace rad
