#include "solve/adaptive_display.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <thread>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "base/clock.h"
#include "base/parallel.h"
#include "base/thread_priority.h"
#include "formfactor/direct_light.h"
#include "solve/centroid_grid.h"
#include "solve/contact_gather.h"

namespace rad {

namespace {

using glm::dvec3;

double luminance(const dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

// Local linear regression (Cleveland's loess of degree 1) of per-element values at each grid
// vertex: a plane through the centroids of the visible elements of the vertex's surface within
// 2 sigma, weighted by area x exp(-r^2 / 2 sigma^2), taken at the vertex. A linear field comes
// out exact everywhere, borders and corners included, where diffusing vertex averages over the
// surface pulled values near borders and hidden elements towards the inside (the tiny-elements
// box of tests/raster/adaptive_test.cpp with exact rows: 3.3% off diffused, 1.25% so). Where the
// plane is ill-posed (the elements in reach lie along a line), the weighted mean; where no
// element is in reach, `fallback`.
std::vector<dvec3> linearSmooth(const Geometry& g, const std::vector<dvec3>& v, const std::vector<uint8_t>& hidden,
                                const std::vector<dvec3>& normals, double sigma, const std::vector<dvec3>& fallback) {
  const CentroidGrid grid(g, hidden, 2.0 * sigma);
  std::vector<dvec3> out = fallback;
  auto fit = [&](size_t k) {
    const dvec3 p = g.vertices[k], n = normals[k];
    const dvec3 t = glm::normalize(glm::cross(n, std::abs(n.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0))), b = glm::cross(n, t);
    double m[3][3] = {}, w0 = 0.0;  // the normal equations of the plane a + b1 x + b2 y (x, y in sigmas)
    dvec3 r[3] = {dvec3(0.0), dvec3(0.0), dvec3(0.0)};
    grid.forNear(p, [&](uint32_t j) {
      const Element& e = g.elements[j];
      const dvec3 d = e.centroid - p;
      if (e.surface != g.vertexSurface[k] || glm::dot(d, d) > 4.0 * sigma * sigma) return;
      const double w = e.area * std::exp(-0.5 * glm::dot(d, d) / (sigma * sigma));
      const double f[3] = {1.0, glm::dot(d, t) / sigma, glm::dot(d, b) / sigma};
      for (int a = 0; a < 3; ++a) {
        for (int c = 0; c < 3; ++c) m[a][c] += w * f[a] * f[c];
        r[a] += w * f[a] * v[j];
      }
      w0 += w;
    });
    if (!(w0 > 0.0)) return;
    // The plane's value at the vertex, a: the first row of m^-1 (cofactors / det) applied to r.
    const double c0 = m[1][1] * m[2][2] - m[1][2] * m[2][1], c1 = m[1][2] * m[2][0] - m[1][0] * m[2][2],
                 c2 = m[1][0] * m[2][1] - m[1][1] * m[2][0], det = m[0][0] * c0 + m[0][1] * c1 + m[0][2] * c2;
    out[k] = det > 1e-6 * w0 * w0 * w0 ? glm::max((c0 * r[0] + c1 * r[1] + c2 * r[2]) / det, dvec3(0.0)) : r[0] / w0;
  };
  constexpr size_t kChunk = 256;
  parallelFor((g.vertices.size() + kChunk - 1) / kChunk, [&](size_t c) {
    for (size_t k = c * kChunk; k < std::min(g.vertices.size(), (c + 1) * kChunk); ++k) fit(k);
  });
  return out;
}

// Area-weighted average of per-element values at each grid vertex, over the elements not
// hidden (all of them where every element around a vertex is hidden).
std::vector<dvec3> visibleVertexAverage(const Geometry& g, const std::vector<dvec3>& v, const std::vector<uint8_t>& hidden) {
  std::vector<dvec3> sum(g.vertices.size(), dvec3(0.0)), all(g.vertices.size(), dvec3(0.0));
  std::vector<double> w(g.vertices.size(), 0.0), wAll(g.vertices.size(), 0.0);
  for (size_t i = 0; i < g.elements.size(); ++i) {
    const Element& e = g.elements[i];
    for (uint32_t k = 0; k < e.vertexCount; ++k) {
      all[e.vertex[k]] += e.area * v[i], wAll[e.vertex[k]] += e.area;
      if (!hidden[i]) sum[e.vertex[k]] += e.area * v[i], w[e.vertex[k]] += e.area;
    }
  }
  for (size_t k = 0; k < sum.size(); ++k)
    sum[k] = w[k] > 0.0 ? sum[k] / w[k] : (wAll[k] > 0.0 ? all[k] / wAll[k] : dvec3(0.0));
  return sum;
}

// Quads whose corners' vertex normals differ by more than kCurvedDegrees: facets of a curved
// surface coarse enough for the bands to show.
constexpr double kCurvedDegrees = 2.0;
std::vector<uint8_t> curvedQuads(const Geometry& g, const std::vector<dvec3>& normals) {
  std::vector<uint8_t> out(g.elements.size(), 0);
  const double cosLimit = std::cos(kCurvedDegrees * M_PI / 180.0);
  for (size_t i = 0; i < g.elements.size(); ++i) {
    const Element& e = g.elements[i];
    for (uint32_t a = 0; e.vertexCount == 4 && a < 4 && !out[i]; ++a)
      for (uint32_t b = a + 1; b < 4; ++b)
        if (glm::dot(normals[e.vertex[a]], normals[e.vertex[b]]) < cosLimit) out[i] = 1;
  }
  return out;
}

// Elements whose corners' vertex normals are not all their own: facets of a curved surface.
std::vector<uint8_t> curvedFacets(const Geometry& g, const std::vector<dvec3>& normals) {
  std::vector<uint8_t> out(g.elements.size(), 0);
  for (size_t i = 0; i < g.elements.size(); ++i)
    for (uint32_t k = 0; k < g.elements[i].vertexCount; ++k)
      if (glm::dot(normals[g.elements[i].vertex[k]], g.elements[i].normal) < 1.0 - 1e-9) out[i] = 1;
  return out;
}

// The elements split to the full depth whatever the values: curved quads (curvedQuads), and
// with contactReach the elements at a contact (solve/contact_gather.h), for the gathered light
// to show.
std::vector<uint8_t> forcedElements(const Geometry& g, const std::vector<uint8_t>& hidden,
                                    const std::vector<uint8_t>& curved, const AdaptiveDisplayOptions& o) {
  std::vector<uint8_t> out = contactElements(g, hidden, o.contactReach > 0.0 ? o.elementSize : 0.0);
  for (size_t i = 0; i < out.size(); ++i) out[i] |= curved[i];
  return out;
}

// Per element, the levels refineDisplayMesh splits a quad to whatever the values say: the full
// depth on curved quads, for the C1 indirect (SmoothField) to show (at one level, bands
// remained in the lower half of thesis_sphere_torus's sphere).
std::vector<uint8_t> forcedDepth(const std::vector<uint8_t>& curved, int maxDepth) {
  std::vector<uint8_t> out;
  for (uint8_t c : curved) out.push_back(c ? uint8_t(std::clamp(maxDepth, 0, 16)) : uint8_t(0));
  return out;
}

// The direct irradiance (emitters and lights) at a display point, what the display adds to
// the interpolated indirect part: a function of the point alone (DirectLight aims at the same
// points of each emitter for every point).
class DirectAtPoint {
 public:
  DirectAtPoint(const Scene& scene, const Geometry& g, const EmbreeScene& embree, const AdaptiveDisplayOptions& o)
      : g_(g),
        normals_(vertexNormals(g)),
        facets_(curvedFacets(g, normals_)),
        direct_(scene, g, embree, {o.shadowRays, o.penumbraRays, o.seed, o.occlusion, o.occluderCulling}),
        lights_(o.lights) {}
  // `rays` is added the shadow rays cast for p: a function of p alone, as the value is.
  dvec3 operator()(const DisplayPoint& p, uint64_t& rays) const {
    const Element& e = g_.elements[p.element];
    double w[4];
    cornerWeights(e, p.u, p.v, w);
    dvec3 n(0.0);
    for (uint32_t k = 0; k < e.vertexCount; ++k) n += w[k] * normals_[e.vertex[k]];
    // Interpolated vertex normals: smooth shading on curved surfaces, the element's own on flat ones.
    n = glm::length(n) > 0.0 ? glm::normalize(n) : e.normal;
    // A hair inside the element: a vertex on the line where a wall meets the floor is the
    // limit of the floor's values, not a point of both.
    dvec3 x = p.position + 1e-4 * (e.centroid - p.position);
    if (facets_[p.element]) x = smoothSurfacePoint(g_, e, normals_, p.u, p.v, x);
    dvec3 hd = direct_.irradiance(x, n, e.surface, &rays);
    if (lights_) hd += lights_->at(x, n, &rays);
    return hd;
  }
  const std::vector<dvec3>& normals() const { return normals_; }

 private:
  const Geometry& g_;
  std::vector<dvec3> normals_;
  std::vector<uint8_t> facets_;
  DirectLight direct_;
  const LightIrradiance* lights_;
};

// A display point bit for bit: element, u, v and position.
struct PointKey {
  std::array<uint64_t, 6> bits;
  explicit PointKey(const DisplayPoint& p) {
    const double d[5] = {p.u, p.v, p.position.x, p.position.y, p.position.z};
    bits[0] = p.element;
    std::memcpy(&bits[1], d, sizeof d);
  }
  bool operator==(const PointKey& o) const { return bits == o.bits; }
};
struct PointKeyHash {
  size_t operator()(const PointKey& k) const {
    uint64_t h = 0xcbf29ce484222325ull;
    for (uint64_t b : k.bits) h = (h ^ b) * 0x100000001B3ull;
    return size_t(h ^ (h >> 29));
  }
};

}  // namespace

struct DisplayDirectAhead::State {
  State(const Scene& scene, const Geometry& geometry, const EmbreeScene& embree, const std::vector<uint8_t>& hidden,
        const AdaptiveDisplayOptions& o)
      : scene(scene), g(geometry), at(scene, geometry, embree, o), maxDepth(o.maxDepth), tolerance(o.tolerance),
        lights(o.lights), forced(forcedElements(geometry, hidden, curvedQuads(geometry, at.normals()), o)) {}
  void run();
  // ro: the first pass's options (its forced splits of curved quads), given a tolerance.
  void guessSplits(DisplayRefineOptions ro);
  const Scene& scene;
  const Geometry& g;
  DirectAtPoint at;
  int maxDepth;
  double tolerance;
  const LightIrradiance* lights;
  std::vector<uint8_t> forced;  // forcedElements
  // The points of the cells a refinement by the direct light alone splits (guessSplits), made
  // after the others: found in `guessed` under the mutex.
  mutable std::mutex mutex;
  std::unordered_map<PointKey, std::pair<dvec3, uint64_t>, PointKeyHash> guessed;
  std::vector<DisplayPoint> points;
  std::vector<dvec3> direct;
  std::vector<uint64_t> rays;  // the shadow rays cast for each point
  std::unique_ptr<std::atomic<uint8_t>[]> done;
  std::unordered_map<PointKey, size_t, PointKeyHash> index;
  std::atomic<bool> ready{false}, stopping{false}, complete{false}, guessDone{false};
  std::thread thread;
};

// The points: those a refinement that never splits a cell by its values asks for (an infinite
// tolerance; the forced splits of curved quads stay), in its order; then their direct light,
// at the lowest priority (nice 19), so that it takes only what the solve leaves idle, one point
// at a time, so that stop() is heeded within one point's rays even on a busy machine.
void DisplayDirectAhead::State::run() {
  DisplayRefineOptions ro;
  ro.maxDepth = maxDepth;
  ro.tolerance = std::numeric_limits<double>::infinity();
  ro.minDepth = forcedDepth(forced, maxDepth);
  refineDisplayMesh(g, ro, [&](std::span<const DisplayPoint> pts, std::span<dvec3> out) {
    if (stopping.load(std::memory_order_relaxed)) return;
    points.insert(points.end(), pts.begin(), pts.end());
    std::fill(out.begin(), out.end(), dvec3(0.0));
  });
  if (stopping) return;
  direct.resize(points.size());
  rays.assign(points.size(), 0);
  done = std::make_unique<std::atomic<uint8_t>[]>(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    done[k].store(0, std::memory_order_relaxed);
    index.try_emplace(PointKey(points[k]), k);
  }
  ready.store(true, std::memory_order_release);
  lowerThisThread(19, 2);  // below the rows' ray casting too (formfactor/hybrid_source.cpp)
  for (size_t k = 0; k < points.size() && !stopping.load(std::memory_order_relaxed); ++k) {
    direct[k] = at(points[k], rays[k]);
    done[k].store(1, std::memory_order_release);
    if (k + 1 == points.size()) complete.store(true, std::memory_order_release);
  }
  if (!complete.load(std::memory_order_relaxed)) return;
  guessSplits(std::move(ro));
  if (!stopping.load(std::memory_order_relaxed)) guessDone.store(true, std::memory_order_release);
}

// What is left of the solve's idle time goes to the points of the cells the real refinement
// will most likely split: those the direct light alone splits (E + rho H_direct, against a floor
// of 1% of its mean). The indirect part, smooth and added to both sides of the test, splits
// fewer, so the guess holds nearly all the real one's points (penumbrae, shadow edges: the
// costly ones, cast again with penumbraRays); a point guessed wrong costs only idle time.
void DisplayDirectAhead::State::guessSplits(DisplayRefineOptions ro) {
  auto radiosity = [&](const DisplayPoint& p, const dvec3& hd) {
    const Material& m = scene.materials[g.elements[p.element].material];
    return m.emission + m.reflectance * hd;
  };
  double mean = 0.0;
  for (size_t k = 0; k < points.size(); ++k) mean += luminance(radiosity(points[k], direct[k])) / double(points.size());
  ro.tolerance = tolerance;
  ro.floor = 0.01 * mean;
  refineDisplayMesh(g, ro, [&](std::span<const DisplayPoint> pts, std::span<dvec3> out) {
    for (size_t k = 0; k < pts.size(); ++k) {
      if (stopping.load(std::memory_order_relaxed)) {
        out[k] = dvec3(0.0);  // no more splits: the refinement ends at once
        continue;
      }
      const auto it = index.find(PointKey(pts[k]));
      if (it != index.end()) {
        out[k] = radiosity(pts[k], direct[it->second]);
        continue;
      }
      uint64_t r = 0;
      const dvec3 hd = at(pts[k], r);
      {
        std::lock_guard<std::mutex> lock(mutex);
        guessed.try_emplace(PointKey(pts[k]), hd, r);
      }
      out[k] = radiosity(pts[k], hd);
    }
  });
}

DisplayDirectAhead::DisplayDirectAhead(const Scene& scene, const Geometry& geometry, const EmbreeScene& embree,
                                       const std::vector<uint8_t>& hidden, const AdaptiveDisplayOptions& options)
    : state_(std::make_unique<State>(scene, geometry, embree, hidden, options)) {
  state_->thread = std::thread([s = state_.get()] { s->run(); });
}

DisplayDirectAhead::~DisplayDirectAhead() {
  stop();
  if (state_->thread.joinable()) state_->thread.join();
}

void DisplayDirectAhead::stop() { state_->stopping.store(true, std::memory_order_relaxed); }

bool DisplayDirectAhead::find(const DisplayPoint& p, dvec3& direct, uint64_t& rays) const {
  if (!state_->ready.load(std::memory_order_acquire)) return false;
  const PointKey key(p);
  const auto it = state_->index.find(key);
  if (it != state_->index.end()) {
    if (!state_->done[it->second].load(std::memory_order_acquire)) return false;
    direct = state_->direct[it->second];
    rays += state_->rays[it->second];
    return true;
  }
  std::lock_guard<std::mutex> lock(state_->mutex);
  const auto g = state_->guessed.find(key);
  if (g == state_->guessed.end()) return false;
  direct = g->second.first;
  rays += g->second.second;
  return true;
}

bool DisplayDirectAhead::complete() const { return state_->complete.load(std::memory_order_acquire); }
bool DisplayDirectAhead::guessed() const { return state_->guessDone.load(std::memory_order_acquire); }


dvec3 smoothSurfacePoint(const Geometry& g, const Element& e, const std::vector<dvec3>& normals, double u, double v,
                         const dvec3& x) {
  double w[4];
  cornerWeights(e, u, v, w);
  dvec3 out = x;
  for (uint32_t k = 0; k < e.vertexCount; ++k) {
    const dvec3& nk = normals[e.vertex[k]];
    out -= w[k] * std::min(0.0, glm::dot(x - g.vertices[e.vertex[k]], nk)) * nk;
  }
  return out;
}

SmoothField::SmoothField(const Geometry& g, const std::vector<dvec3>& values, const std::vector<uint8_t>& smooth)
    : g_(g), v_(values) {
  for (size_t i = 0; i < g.elements.size(); ++i) {
    const Element& e = g.elements[i];
    for (uint32_t k = 0; smooth[i] && k < e.vertexCount; ++k) next_[e.vertex[k]];
  }
  for (const Element& e : g.elements)  // edge neighbours of the smooth elements' vertices
    for (uint32_t k = 0; k < e.vertexCount; ++k) {
      const uint32_t a = e.vertex[k], b = e.vertex[(k + 1) % e.vertexCount];
      if (auto it = next_.find(a); it != next_.end()) it->second.push_back(b);
      if (auto it = next_.find(b); it != next_.end()) it->second.push_back(a);
    }
}

dvec3 SmoothField::at(const Element& e, double u, double v) const {
  const uint32_t* c = e.vertex;
  // Derivatives along +u (corner 0 -> 1, 3 -> 2) and +v (0 -> 3, 1 -> 2) at each corner.
  const dvec3 du[4] = {tangent(c[0], c[1]), -tangent(c[1], c[0]), -tangent(c[2], c[3]), tangent(c[3], c[2])};
  const dvec3 dv[4] = {tangent(c[0], c[3]), tangent(c[1], c[2]), -tangent(c[2], c[1]), -tangent(c[3], c[0])};
  const int cu[4] = {0, 1, 1, 0}, cv[4] = {0, 0, 1, 1};
  // Hermite's basis: h for the value at end 0 or 1 of [0, 1], d for the derivative there.
  auto h = [](int end, double t) { return end ? t * t * (3.0 - 2.0 * t) : 1.0 - t * t * (3.0 - 2.0 * t); };
  auto d = [](int end, double t) { return end ? t * t * (t - 1.0) : t * (1.0 - t) * (1.0 - t); };
  dvec3 f(0.0);
  for (int k = 0; k < 4; ++k)
    f += v_[c[k]] * (h(cu[k], u) * h(cv[k], v)) + du[k] * (d(cu[k], u) * h(cv[k], v)) +
         dv[k] * (h(cu[k], u) * d(cv[k], v));
  return glm::max(f, dvec3(0.0));
}

dvec3 SmoothField::tangent(uint32_t c, uint32_t a) const {
  const dvec3 &pc = g_.vertices[c], &pa = g_.vertices[a];
  const double l1 = glm::length(pa - pc);
  uint32_t o = c;
  double best = -0.8;  // the neighbour most nearly opposite a, if one is (within about 37 degrees)
  for (uint32_t n : next_.at(c)) {
    const dvec3 w = g_.vertices[n] - pc;
    const double l = glm::length(w), cosine = l > 0.0 ? glm::dot(w, pa - pc) / (l * l1) : 0.0;
    if (cosine < best) best = cosine, o = n;
  }
  const dvec3 s2 = (v_[a] - v_[c]) / l1;
  if (o == c) return s2 * l1;  // nothing beyond c: the edge's own slope
  const double l0 = glm::length(pc - g_.vertices[o]);
  const dvec3 s1 = (v_[c] - v_[o]) / l0;
  dvec3 m(0.0);  // the parabola's slope through o, c, a; 0 at an extremum; at most 3 x the lesser secant
  for (int k = 0; k < 3; ++k) {
    const double limit = 3.0 * std::min(std::abs(s1[k]), std::abs(s2[k]));
    if (s1[k] * s2[k] > 0.0) m[k] = std::clamp((l1 * s1[k] + l0 * s2[k]) / (l0 + l1), -limit, limit);
  }
  return m * l1;
}

std::vector<dvec3> extrapolateBorders(const Geometry& g, const std::vector<dvec3>& v, const std::vector<uint8_t>& hidden) {
  std::map<std::pair<uint32_t, uint32_t>, int> edgeUse;
  std::vector<uint8_t> besideHidden(g.vertices.size(), 0);
  for (size_t i = 0; i < g.elements.size(); ++i) {
    const Element& e = g.elements[i];
    for (uint32_t k = 0; k < e.vertexCount; ++k) {
      const uint32_t a = e.vertex[k], b = e.vertex[(k + 1) % e.vertexCount];
      ++edgeUse[{std::min(a, b), std::max(a, b)}];
      if (hidden[i]) besideHidden[a] = 1;
    }
  }
  std::vector<uint8_t> border(g.vertices.size(), 0);
  for (const auto& [edge, uses] : edgeUse)
    if (uses == 1) border[edge.first] = border[edge.second] = 1;
  constexpr uint32_t kNone = UINT32_MAX;
  std::vector<uint32_t> inward(g.vertices.size(), kNone), count(g.vertices.size(), 0);
  for (const auto& [edge, uses] : edgeUse) {  // edges from the border to a vertex inside
    const auto [a, b] = edge;
    if (border[a] != border[b]) {
      const uint32_t from = border[a] ? a : b, to = border[a] ? b : a;
      inward[from] = to, ++count[from];
    }
  }
  for (const Element& e : g.elements)  // a corner's one quad: the opposite vertex
    for (uint32_t k = 0; e.vertexCount == 4 && k < 4; ++k) {
      const uint32_t c = e.vertex[k], o = e.vertex[(k + 2) % 4];
      if (count[c] == 0 && !border[o] && inward[c] == kNone) inward[c] = o;
    }
  std::vector<dvec3> out = v;
  for (uint32_t b = 0; b < g.vertices.size(); ++b) {
    if (!border[b] || besideHidden[b] || inward[b] == kNone || count[b] > 1 || besideHidden[inward[b]]) continue;
    const dvec3 x = 2.0 * v[b] - v[inward[b]];
    out[b] = glm::clamp(x, 0.5 * v[b], 1.5 * v[b]);
  }
  return out;
}

double indirectSmoothingLength(double diagonal, int resolution, double elementSize) {
  const double footprint = diagonal / double(resolution), n = (elementSize / footprint) * (elementSize / footprint);
  return n < 1.0 ? 1.5 * footprint * std::sqrt(1.0 - n) : 0.0;
}

AdaptiveDisplay buildAdaptiveDisplay(const Scene& scene, const Geometry& g, const EmbreeScene& embree,
                                     const std::vector<dvec3>& elementB, const std::vector<dvec3>& elementDirect,
                                     const std::vector<uint8_t>& hidden, const AdaptiveDisplayOptions& o,
                                     DisplayDirectAhead* ahead) {
  const double t0 = now();
  const DirectAtPoint directAt(scene, g, embree, o);
  std::atomic<uint64_t> rays{0};  // the shadow rays of the display's points, those made ahead included
  // Indirect irradiance per element, then per grid vertex (the average Gouraud shows).
  std::vector<dvec3> indirect(g.elements.size(), dvec3(0.0));
  double meanB = 0.0, area = 0.0;
  for (size_t i = 0; i < g.elements.size(); ++i) {
    const Element& e = g.elements[i];
    const Material& m = scene.materials[e.material];
    for (int c = 0; c < 3; ++c)
      if (m.reflectance[c] > 0.0) indirect[i][c] = std::max(0.0, (elementB[i][c] - m.emission[c]) / m.reflectance[c] - elementDirect[i][c]);
    meanB += luminance(elementB[i]) * e.area;
    area += e.area;
  }
  // Smoothed over what the elements' own size leaves of the length (linearSmooth), or averaged
  // at the vertices and extrapolated at the borders.
  const double rest = o.indirectSmoothing * o.indirectSmoothing - o.elementSize * o.elementSize;
  const std::vector<dvec3>& normals = directAt.normals();
  const ToVertices toVertices = [&](const std::vector<dvec3>& perElement) {
    const std::vector<dvec3> av = visibleVertexAverage(g, perElement, hidden);
    return o.elementSize > 0.0 && rest > 0.0 ? linearSmooth(g, perElement, hidden, normals, std::sqrt(rest), av)
                                             : extrapolateBorders(g, av, hidden);
  };
  const std::vector<dvec3> vertexIndirect = toVertices(indirect);
  const std::vector<uint8_t> curved = curvedQuads(g, normals);
  const SmoothField smooth(g, vertexIndirect, curved);

  // Radiosity at a display point: the direct part evaluated there (or before, by `ahead`), the
  // indirect interpolated.
  auto radiosityAt = [&](const DisplayPoint& p) {
    const Element& e = g.elements[p.element];
    const Material& m = scene.materials[e.material];
    double w[4];
    cornerWeights(e, p.u, p.v, w);
    dvec3 hi(0.0);
    for (uint32_t k = 0; k < e.vertexCount; ++k) hi += w[k] * vertexIndirect[e.vertex[k]];
    if (curved[p.element]) hi = smooth.at(e, p.u, p.v);
    dvec3 hd;
    uint64_t r = 0;
    if (!ahead || !ahead->find(p, hd, r)) hd = directAt(p, r);
    rays.fetch_add(r, std::memory_order_relaxed);
    return m.emission + m.reflectance * (hd + hi);
  };
  DisplayRefineOptions ro;
  ro.maxDepth = o.maxDepth;
  ro.tolerance = o.tolerance;
  ro.floor = area > 0.0 ? 0.01 * meanB / area : 0.0;
  ro.minDepth = forcedDepth(forcedElements(g, hidden, curved, o), o.maxDepth);
  auto evaluate = [&](std::span<const DisplayPoint> pts, std::span<dvec3> out) {
    constexpr size_t kChunk = 64;
    parallelFor((pts.size() + kChunk - 1) / kChunk, [&](size_t c) {
      for (size_t k = c * kChunk; k < std::min(pts.size(), (c + 1) * kChunk); ++k) out[k] = radiosityAt(pts[k]);
    });
  };
  AdaptiveDisplay d;
  d.mesh = refineDisplayMesh(g, ro, evaluate);
  if (ahead) ahead->stop();
  d.contact = gatherAtContacts(scene, g, elementB, indirect, vertexIndirect, hidden, toVertices,
                               o.contactReach * o.elementSize, d.mesh, {&embree, o.contactRays, o.elementSize, o.contactSources});
  d.radiosity = d.mesh.values;
  // The shadow rays of the points shown, wherever made: a function of the points alone, so
  // run.json's count does not depend on how far DisplayDirectAhead got.
  d.directRays = rays.load();
  d.seconds = now() - t0;
  return d;
}

}  // namespace rad
