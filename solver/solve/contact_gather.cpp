#include "solve/contact_gather.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <span>

#include <glm/geometric.hpp>

#include "base/clock.h"
#include "base/parallel.h"
#include "formfactor/embree_scene.h"
#include "formfactor/hemicube.h"
#include "formfactor/raycast_source.h"
#include "solve/centroid_grid.h"

namespace rad {

namespace {

using glm::dvec3;

// Two elements' planes are one where their normals agree this closely.
constexpr double kCoplanarCosine = 0.999;

bool facing(const dvec3& xa, const dvec3& na, const dvec3& xb, const dvec3& nb) {
  return glm::dot(na, xb - xa) > 0.0 && glm::dot(nb, xa - xb) > 0.0 && glm::dot(na, nb) < kCoplanarCosine;
}

// Some corner of the polygon (normal nb) in front of x's plane, x in front of the polygon's, the
// planes not one: some of it gives x light (what lies behind x's plane pointToPolygonFactor
// clips). By corners, not the centroid: a floor triangle a block's face crosses with its
// centroid under the block still lights the face's foot with its part in front, the part a
// point at the foot sees up close (by centroid, the Cornell box's blocks showed dark dashes along
// their bases, 25-30% down where the triangles at a vertex lay mostly under the block).
bool facingPart(const dvec3& x, const dvec3& n, std::span<const dvec3> poly, const dvec3& nb) {
  if (!(glm::dot(n, nb) < kCoplanarCosine) || !(glm::dot(nb, x - poly[0]) > 0.0)) return false;
  for (const dvec3& v : poly)
    if (glm::dot(n, v - x) > 0.0) return true;
  return false;
}

// The window of the near field: 1 up to reach / 2, a cosine down to 0 at reach.
double window(double distance, double reach) {
  if (distance <= 0.5 * reach) return 1.0;
  if (distance >= reach) return 0.0;
  return 0.5 * (1.0 + std::cos(M_PI * (distance - 0.5 * reach) / (0.5 * reach)));
}

// Beyond this many element sizes an element shoots as one polygon at its display cells' mean,
// nearer each of its display triangles at its own display radiosity.
constexpr double kCellsWithin = 1.0;

// The elements that shoot in the near field: all but emitters (the emitters' light is evaluated
// at each display point already), hidden ones too: an element the face of a block crosses with
// its centroid just under the block is hidden, yet part of it lies in front of the face, where
// the face's foot sees it up close (skipped, the Cornell box's short block showed dark dashes
// along its base where the floor's grid crosses it); what lies behind the receiver's plane is
// clipped away by pointToPolygonFactor. With their display triangles, each triangle's display
// radiosity (the mean of its corners) and the elements' display means.
struct NearSources {
  const Geometry& g;
  const Geometry& tri;
  const std::vector<uint32_t>& source;  // per display triangle, its element
  std::vector<dvec3> display, elementDisplay;
  std::vector<uint32_t> first, order;  // element j's triangles: order[first[j] .. first[j + 1])
  std::vector<double> radius;  // per element, the farthest corner from its centroid
  const std::vector<dvec3>* vertexValues = nullptr;  // the display's, per display vertex
  CentroidGrid grid;
  double reach;

  NearSources(const Scene& scene, const Geometry& geo, const DisplayMesh& d, double r)
      : g(geo), tri(d.geometry), source(d.sourceElement), display(tri.elements.size()),
        first(geo.elements.size() + 1, 0), radius(elementRadii(geo)),
        grid(geo, skipped(scene, geo), r + 2.0 * *std::max_element(radius.begin(), radius.end())), reach(r) {
    for (size_t t = 0; t < tri.elements.size(); ++t) ++first[source[t] + 1];
    for (size_t j = 0; j < g.elements.size(); ++j) first[j + 1] += first[j];
    order.resize(tri.elements.size());
    std::vector<uint32_t> next(first.begin(), first.end() - 1);
    for (uint32_t t = 0; t < tri.elements.size(); ++t) order[next[source[t]]++] = t;
    setDisplay(d.values);
  }
  // The display radiosity per display vertex the triangles shoot with.
  // Triangle t's display radiosity in front of the plane through x with normal n: where some of
  // its corners lie behind (inside a block standing on it), the mean of those in front; else
  // the mean of its corners.
  dvec3 inFront(uint32_t t, const dvec3& x, const dvec3& n) const {
    const Element& c = tri.elements[t];
    dvec3 sum(0.0);
    int count = 0;
    for (uint32_t k = 0; k < 3; ++k)
      if (glm::dot(n, tri.vertices[c.vertex[k]] - x) > 0.0) sum += (*vertexValues)[c.vertex[k]], ++count;
    return count > 0 && count < 3 ? sum / double(count) : display[t];
  }
  void setDisplay(const std::vector<dvec3>& values) {
    vertexValues = &values;
    elementDisplay.assign(g.elements.size(), dvec3(0.0));
    std::vector<double> area(g.elements.size(), 0.0);
    for (size_t t = 0; t < tri.elements.size(); ++t) {
      const Element& e = tri.elements[t];
      display[t] = (values[e.vertex[0]] + values[e.vertex[1]] + values[e.vertex[2]]) / 3.0;
      elementDisplay[source[t]] += e.area * display[t], area[source[t]] += e.area;
    }
    for (size_t j = 0; j < g.elements.size(); ++j)
      if (area[j] > 0.0) elementDisplay[j] /= area[j];
  }
  static std::vector<uint8_t> skipped(const Scene& scene, const Geometry& g) {
    std::vector<uint8_t> out(g.elements.size(), 0);
    for (size_t j = 0; j < out.size(); ++j)
      out[j] = glm::length(scene.materials[g.elements[j].material].emission) > 0.0 || !(g.elements[j].area > 0.0);
    return out;
  }

  // A candidate shooter of element i's points: element j, and its display mean over the part in
  // front of i's plane (its triangles' centroids there; all of it where none or all are).
  struct Candidate {
    uint32_t j;
    dvec3 mean;
  };

  // The elements that can shoot to a point of element i in the near field (centroids within
  // reach plus both elements' radii of its centroid; not in its plane, nor any of their display
  // triangles: facing() refuses those at every point), in the grid's order. The mean in front:
  // a floor element that a block's face crosses shows the block's inside as well, dark, which
  // its mean over the whole element would bring to the face's base.
  std::vector<Candidate> candidates(uint32_t i) const {
    std::vector<Candidate> out;
    const Element& a = g.elements[i];
    grid.forNear(a.centroid, [&](uint32_t j) {
      const double r = reach + radius[i] + radius[j];
      const dvec3 d = g.elements[j].centroid - a.centroid;
      if (!(glm::dot(d, d) < r * r)) return;
      bool inPlane = glm::dot(a.normal, g.elements[j].normal) >= kCoplanarCosine;
      for (uint32_t o = first[j]; o < first[j + 1] && inPlane; ++o)
        inPlane = glm::dot(a.normal, tri.elements[order[o]].normal) >= kCoplanarCosine;
      if (inPlane) return;
      dvec3 sum(0.0);
      double area = 0.0;
      bool behind = false;
      for (uint32_t o = first[j]; o < first[j + 1]; ++o) {
        const Element& t = tri.elements[order[o]];
        if (glm::dot(a.normal, t.centroid - a.centroid) > 0.0)
          sum += t.area * inFront(order[o], a.centroid, a.normal), area += t.area;
        else behind = true;
      }
      out.push_back({j, behind && area > 0.0 ? sum / area : elementDisplay[j]});
    });
    return out;
  }

  // The windowed gather at x (normal n) of the elements `from` (candidates of x's element):
  // each display triangle at its own radiosity (first) and at its element's display mean in
  // front (second); an element beyond kCellsWithin sizes as one polygon at that mean in both.
  // The second is what the elements' means deliver, the first the same light as the display
  // distributes it within each element. factors counts the point-to-polygon factors evaluated.
  std::pair<dvec3, dvec3> gather(const dvec3& x, const dvec3& n, std::span<const Candidate> from,
                                 uint64_t& factors) const {
    dvec3 nd(0.0), ne(0.0);
    for (const auto& [j, mean] : from) {
      const Element& e = g.elements[j];
      const double distance = glm::length(e.centroid - x);
      if (distance >= reach + radius[j]) continue;  // no triangle of it within reach either
      if (distance > kCellsWithin * std::sqrt(e.area)) {
        std::array<dvec3, 4> poly;
        for (uint32_t k = 0; k < e.vertexCount; ++k) poly[k] = g.vertices[e.vertex[k]];
        const std::span<const dvec3> corners(poly.data(), e.vertexCount);
        if (!facingPart(x, n, corners, e.normal)) continue;
        const double w = window(distance, reach);
        if (w == 0.0) continue;
        const double f = w * pointToPolygonFactor(x, n, corners);
        ++factors;
        nd += f * mean, ne += f * mean;
        continue;
      }
      for (uint32_t o = first[j]; o < first[j + 1]; ++o) {
        const Element& c = tri.elements[order[o]];
        const std::array<dvec3, 3> poly = {tri.vertices[c.vertex[0]], tri.vertices[c.vertex[1]], tri.vertices[c.vertex[2]]};
        if (!facingPart(x, n, poly, c.normal)) continue;
        const double w = window(glm::length(c.centroid - x), reach);
        if (w == 0.0) continue;
        const double f = w * pointToPolygonFactor(x, n, poly);
        ++factors;
        nd += f * inFront(order[o], x, n), ne += f * mean;
      }
    }
    return {nd, ne};
  }
};


// The far part as x sees it, occluders near x in the way: the reflected radiosity (B - E) of
// what side x side fixed cosine-distributed directions meet first, each times 1 - w of the
// element it meets, w the weight the near field gives that element at x (the gather above; 0
// where the element does not face x), averaged. `inside` (optional) is set where a quarter of
// the rays meet the back of a surface: x under a block, where nothing is seen.
// Some corner of the patch in front of x's tangent plane, and x in front of some corner's
// tangent plane of the patch (its normal): else it gives x nothing.
bool inFront(const Geometry& g, const Patch& patch, const dvec3& x, const dvec3& n) {
  const double eps = 1e-9 * g.diagonal;
  bool ahead = false, facingX = false;
  for (uint32_t c = 0; c < patch.cornerCount; ++c) {
    ahead |= glm::dot(n, patch.corner[c] - x) > eps;
    facingX |= glm::dot(patch.normal, x - patch.corner[c]) > eps;
  }
  return ahead && facingX;
}

struct FarVisibility {
  const Scene& scene;
  const Geometry& g;
  const EmbreeScene& embree;
  const std::vector<dvec3>& elementB;
  double reach;
  int side;

  dvec3 at(const dvec3& x, const dvec3& n, bool* inside = nullptr) const {
    const dvec3 t = glm::normalize(glm::cross(n, std::abs(n.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0))), b = glm::cross(n, t);
    const size_t count = size_t(side) * side;
    thread_local std::vector<WorldRay> rays;
    thread_local std::vector<uint32_t> hit;
    thread_local std::vector<float> distance;
    rays.resize(count), hit.resize(count), distance.resize(count);
    for (int i = 0; i < side; ++i)
      for (int j = 0; j < side; ++j) {
        const double u = (i + 0.5) / side, phi = 2.0 * M_PI * (j + 0.5) / side, r = std::sqrt(u);
        WorldRay& ray = rays[size_t(i) * side + j];
        ray.origin = x + embree.offset() * n;
        ray.dir = r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(1.0 - u) * n;
        ray.tfar = 1e30;
      }
    embree.firstHit(rays, hit, RayBatching::Packet16, distance);
    dvec3 sum(0.0);
    size_t back = 0;
    for (size_t k = 0; k < count; ++k) {
      if (hit[k] == kNoElement) {
        back += std::isfinite(distance[k]);
        continue;
      }
      const Element& e = g.elements[hit[k]];
      const double near = facing(x, n, e.centroid, e.normal) ? window(glm::length(e.centroid - x), reach) : 0.0;
      sum += (1.0 - near) * glm::max(elementB[hit[k]] - scene.materials[e.material].emission, dvec3(0.0));
    }
    if (inside) *inside = 4 * back > count;
    return sum / double(count);
  }
};

// The far part as x sees it, sampled by source instead of by direction: every patch that faces
// x gets its own shadow rays whatever its solid angle, so a bright surface at grazing angles (the
// lit floor seen from a face's base) is not decided by the few fixed directions that happen to
// meet it. A patch wholly beyond the reach (its centroid farther than its radius plus the
// reach) is one source: its exact unoccluded factor F(x -> P) (clipped at x's tangent plane)
// times the kernel-weighted mean, over `points` clusters of its elements (farthest-point seeds,
// each element to its nearest seed), of the cluster's reflected radiosity (B - E) where a
// shadow ray to its seed gets through. Nearer,
// each element is a source: its exact factor times 1 - the near field's window at it, one
// shadow ray to its centroid. `inside` (optional) is set where every ray is blocked (x under a
// block). Deterministic: fixed points, fixed order.
struct FarBySource {
  struct Cluster {
    dvec3 point{0.0}, reflected{0.0};
    double area = 0.0;
  };
  const Scene& scene;
  const Geometry& g;
  const EmbreeScene& embree;
  const std::vector<dvec3>& elementB;
  double reach;
  std::vector<uint32_t> patches;         // the patches that can light anything: not emitters
  std::vector<uint32_t> clusterFirst;    // patch k's clusters: clusters[clusterFirst[k] .. [k + 1])
  std::vector<Cluster> clusters;
  std::vector<double> radius;            // per patch k: the farthest corner from its centroid

  FarBySource(const Scene& s, const Geometry& geo, const EmbreeScene& e, const std::vector<dvec3>& B, double r,
              int points)
      : scene(s), g(geo), embree(e), elementB(B), reach(r) {
    clusterFirst.push_back(0);
    for (uint32_t p = 0; p < g.patches.size(); ++p) {
      const Patch& patch = g.patches[p];
      if (patch.elementCount == 0 || !(patch.area > 0.0) || emits(patch.firstElement)) continue;
      patches.push_back(p);
      double rad = 0.0;
      for (uint32_t c = 0; c < patch.cornerCount; ++c) rad = std::max(rad, glm::length(patch.corner[c] - patch.centroid));
      radius.push_back(rad);
      addClusters(patch, std::max(points, 1));
      clusterFirst.push_back(uint32_t(clusters.size()));
    }
  }
  bool emits(uint32_t element) const {
    return glm::length(scene.materials[g.elements[element].material].emission) > 0.0;
  }
  dvec3 reflected(uint32_t j) const {
    return glm::max(elementB[j] - scene.materials[g.elements[j].material].emission, dvec3(0.0));
  }
  // Farthest-point seeds among the patch's element centroids (the first: the one nearest its
  // centroid), each element joined to its nearest seed.
  void addClusters(const Patch& patch, int points) {
    const uint32_t first = patch.firstElement, count = patch.elementCount, m = std::min<uint32_t>(points, count);
    std::vector<uint32_t> seeds;
    std::vector<double> gap(count, 1e300);
    uint32_t next = 0;
    for (uint32_t k = 1; k < count; ++k)
      if (glm::length(g.elements[first + k].centroid - patch.centroid) < glm::length(g.elements[first + next].centroid - patch.centroid))
        next = k;
    while (seeds.size() < m) {
      seeds.push_back(next);
      for (uint32_t k = 0; k < count; ++k)
        gap[k] = std::min(gap[k], glm::length(g.elements[first + k].centroid - g.elements[first + next].centroid));
      next = uint32_t(std::max_element(gap.begin(), gap.end()) - gap.begin());
    }
    const size_t base = clusters.size();
    clusters.resize(base + m);
    for (uint32_t s = 0; s < m; ++s) clusters[base + s].point = g.elements[first + seeds[s]].centroid;
    for (uint32_t k = 0; k < count; ++k) {
      uint32_t best = 0;
      for (uint32_t s = 1; s < m; ++s)
        if (glm::length(g.elements[first + k].centroid - clusters[base + s].point) <
            glm::length(g.elements[first + k].centroid - clusters[base + best].point))
          best = s;
      Cluster& c = clusters[base + best];
      c.reflected += g.elements[first + k].area * reflected(first + k), c.area += g.elements[first + k].area;
    }
    for (uint32_t s = 0; s < m; ++s)
      if (clusters[base + s].area > 0.0) clusters[base + s].reflected /= clusters[base + s].area;
  }

  struct Pending {
    std::vector<WorldRay> rays;
    std::vector<double> weight;
    std::vector<dvec3> value;
    std::vector<uint8_t> blocked;
    void clear() { rays.clear(), weight.clear(), value.clear(); }
  };
  void ray(Pending& q, const dvec3& x, const dvec3& n, const dvec3& y, double weight, const dvec3& value) const {
    const dvec3 origin = x + embree.offset() * n, d = y - origin;
    const double len = glm::length(d);
    if (!(len > 2.0 * embree.offset()) || !(weight > 0.0)) return;
    q.rays.push_back({origin, d / len, len - embree.offset()});
    q.weight.push_back(weight), q.value.push_back(value);
  }
  // Patch k as its elements, each its own source.
  void elementSources(Pending& q, uint32_t k, const dvec3& x, const dvec3& n) const {
    const Patch& patch = g.patches[patches[k]];
    for (uint32_t j = patch.firstElement; j < patch.firstElement + patch.elementCount; ++j) {
      const Element& e = g.elements[j];
      if (!facing(x, n, e.centroid, e.normal)) continue;
      const double w = 1.0 - window(glm::length(e.centroid - x), reach);
      if (w == 0.0) continue;
      std::array<dvec3, 4> poly;
      for (uint32_t c = 0; c < e.vertexCount; ++c) poly[c] = g.vertices[e.vertex[c]];
      ray(q, x, n, e.centroid, w * pointToPolygonFactor(x, n, std::span<const dvec3>(poly.data(), e.vertexCount)), reflected(j));
    }
  }
  // Patch k as one source: its factor split over its clusters by the point-to-point kernel.
  void patchSource(Pending& q, uint32_t k, const dvec3& x, const dvec3& n) const {
    const Patch& patch = g.patches[patches[k]];
    const double f = pointToPolygonFactor(x, n, std::span<const dvec3>(patch.corner, patch.cornerCount));
    if (!(f > 0.0)) return;
    double total = 0.0;
    const size_t start = q.rays.size();
    for (uint32_t c = clusterFirst[k]; c < clusterFirst[k + 1]; ++c) {
      const dvec3 w = clusters[c].point - x;
      const double r2 = glm::dot(w, w), cx = glm::dot(n, w), cy = -glm::dot(patch.normal, w);
      if (!(cx > 0.0 && cy > 0.0 && r2 > 0.0)) continue;
      const double kw = clusters[c].area * cx * cy / (r2 * r2);
      total += kw;
      ray(q, x, n, clusters[c].point, kw, clusters[c].reflected);
    }
    for (size_t r = start; r < q.rays.size(); ++r) q.weight[r] *= f / total;
  }

  dvec3 at(const dvec3& x, const dvec3& n, bool* inside = nullptr) const {
    thread_local Pending q;
    q.clear();
    for (uint32_t k = 0; k < patches.size(); ++k) {
      const Patch& patch = g.patches[patches[k]];
      const double distance = glm::length(patch.centroid - x);
      if (!inFront(g, patch, x, n)) continue;
      if (distance > radius[k] + reach) patchSource(q, k, x, n);
      else elementSources(q, k, x, n);
    }
    q.blocked.resize(q.rays.size());
    if (!q.rays.empty()) embree.occluded(q.rays, q.blocked, RayBatching::Packet16);
    dvec3 sum(0.0);
    double open = 0.0, all = 0.0;
    for (size_t r = 0; r < q.rays.size(); ++r) {
      all += q.weight[r];
      if (q.blocked[r]) continue;
      sum += q.weight[r] * q.value[r], open += q.weight[r];
    }
    if (inside) *inside = !(open > 0.02 * all);
    return sum;
  }
};

int raySide(int rays) { return int(std::floor(std::sqrt(double(std::max(rays, 0)) + 1e-9))); }

// FarVisibility at the centroids of the contact elements and two rings of their neighbours
// (what their points' interpolation reads: vertex averages, the borders' extrapolation one
// vertex inwards), 0 elsewhere and at hidden elements, as per-grid-vertex values.
// The far part at a point with a normal; sets *inside (if not null) where x sees nothing.
using FarAt = std::function<dvec3(const dvec3&, const dvec3&, bool*)>;

std::vector<dvec3> farAtCentroids(const Geometry& g, const FarAt& fv, const std::vector<uint8_t>& contact,
                                  const std::vector<uint8_t>& hidden, const ToVertices& toVertices) {
  std::vector<uint8_t> need = contact;
  for (int ring = 0; ring < 2; ++ring) {
    std::vector<uint8_t> atVertex(g.vertices.size(), 0);
    for (size_t i = 0; i < g.elements.size(); ++i)
      for (uint32_t c = 0; need[i] && c < g.elements[i].vertexCount; ++c) atVertex[g.elements[i].vertex[c]] = 1;
    for (size_t i = 0; i < g.elements.size(); ++i)
      for (uint32_t c = 0; c < g.elements[i].vertexCount; ++c) need[i] |= atVertex[g.elements[i].vertex[c]];
  }
  std::vector<dvec3> atCentroid(g.elements.size(), dvec3(0.0));
  parallelFor(g.elements.size(), [&](size_t i) {
    if (!hidden[i] && need[i]) atCentroid[i] = fv(g.elements[i].centroid, g.elements[i].normal, nullptr);
  });
  return toVertices(atCentroid);
}

// The far part's change by the occluders near x, V(x) less its interpolation from the
// centroids (0 where x sees nothing: under a block); x nudged into e as the display's points are.
dvec3 farChange(const FarAt& fv, const std::vector<dvec3>& farVisV, const Element& e, double u,
                double v, const dvec3& position) {
  const dvec3 x = position + 1e-4 * (e.centroid - position);
  bool inside = false;
  dvec3 change = fv(x, e.normal, &inside);
  double w[4];
  cornerWeights(e, u, v, w);
  for (uint32_t c = 0; c < e.vertexCount; ++c) change -= w[c] * farVisV[e.vertex[c]];
  return inside ? dvec3(0.0) : change;
}

// By source, the change is first found at the corners of each contact quad; where none differs
// from 0 by more than kProbe of the indirect light there (summed over the channels) (no occluder's edge in view: the room's
// edges, most of the Cornell box's contact line), it is interpolated over the quad from them,
// else found at every display vertex. Per element: its corners' changes (4 a quad) and 1 where
// every display vertex needs its own.
constexpr double kProbe = 0.02;
struct CornerProbe {
  std::vector<dvec3> corner;
  std::vector<uint8_t> full;
  uint64_t points = 0;
};
CornerProbe probeCorners(const Geometry& g, const FarAt& fv, const std::vector<uint8_t>& contact,
                         const std::vector<dvec3>& farVisV, const std::vector<dvec3>& vertexIndirect) {
  CornerProbe p{std::vector<dvec3>(4 * g.elements.size(), dvec3(0.0)), std::vector<uint8_t>(g.elements.size(), 0)};
  static constexpr double u[4] = {0, 1, 1, 0}, v[4] = {0, 0, 1, 1};
  parallelFor(g.elements.size(), [&](size_t i) {
    const Element& e = g.elements[i];
    if (!contact[i]) return;
    if (e.vertexCount != 4) {
      p.full[i] = 1;
      return;
    }
    for (uint32_t c = 0; c < 4; ++c) {
      const dvec3 d = farChange(fv, farVisV, e, u[c], v[c], g.vertices[e.vertex[c]]);
      p.corner[4 * i + c] = d;
      const dvec3& h = vertexIndirect[e.vertex[c]];
      p.full[i] |= std::abs(d.x) + std::abs(d.y) + std::abs(d.z) > kProbe * (h.x + h.y + h.z);
    }
  });
  for (size_t i = 0; i < g.elements.size(); ++i) p.points += contact[i] && g.elements[i].vertexCount == 4 ? 4 : 0;
  return p;
}

// ContactVisibility's far part: by source where `sources` > 0, else by direction where `rays`
// > 0; empty where neither (or no Embree scene).
FarAt farAt(const Scene& scene, const Geometry& g, const std::vector<dvec3>& elementB, double reach,
            const ContactVisibility& v) {
  if (!v.embree) return {};
  if (v.sources > 0) {
    auto fs = std::make_shared<const FarBySource>(scene, g, *v.embree, elementB, reach, v.sources);
    return [fs](const dvec3& x, const dvec3& n, bool* inside) { return fs->at(x, n, inside); };
  }
  if (raySide(v.rays) == 0) return {};
  const FarVisibility fd{scene, g, *v.embree, elementB, reach, raySide(v.rays)};
  return [fd](const dvec3& x, const dvec3& n, bool* inside) { return fd.at(x, n, inside); };
}

}  // namespace

dvec3 farPartAt(const Scene& scene, const Geometry& g, const EmbreeScene& embree, const std::vector<dvec3>& elementB,
                double reach, int rays, const dvec3& x, const dvec3& n) {
  const FarVisibility fv{scene, g, embree, elementB, reach, raySide(rays)};
  return fv.at(x, n);
}

dvec3 farBySourceAt(const Scene& scene, const Geometry& g, const EmbreeScene& embree, const std::vector<dvec3>& elementB,
                    double reach, int points, const dvec3& x, const dvec3& n) {
  return FarBySource(scene, g, embree, elementB, reach, points).at(x, n);
}

std::vector<uint8_t> contactElements(const Geometry& g, const std::vector<uint8_t>& skip, double distance) {
  std::vector<uint8_t> out(g.elements.size(), 0);
  if (!(distance > 0.0)) return out;
  const CentroidGrid grid(g, skip, distance);
  for (uint32_t i = 0; i < g.elements.size(); ++i) {
    if (skip[i]) continue;
    const Element& a = g.elements[i];
    grid.forNear(a.centroid, [&](uint32_t j) {
      const Element& b = g.elements[j];
      if (!out[i] && glm::length(b.centroid - a.centroid) < distance && facing(a.centroid, a.normal, b.centroid, b.normal))
        out[i] = 1;
    });
  }
  return out;
}

ContactGatherStats gatherAtContacts(const Scene& scene, const Geometry& g, const std::vector<dvec3>& elementB,
                                    const std::vector<dvec3>& indirect, const std::vector<dvec3>& vertexIndirect,
                                    const std::vector<uint8_t>& hidden, const ToVertices& toVertices, double reach,
                                    DisplayMesh& d, const ContactVisibility& visibility) {
  ContactGatherStats stats;
  if (!(reach > 0.0)) return stats;
  const double t0 = now();
  const NearSources src(scene, g, d, reach);
  // Each element's far part: its indirect light less what its near field gave it, G at its
  // centroid, where the ray-cast near field of the solve evaluates the factors to its shooters
  // (formfactor/raycast_source.h); interpolated as the indirect light is.
  std::vector<dvec3> far = indirect;
  std::vector<uint8_t> near(g.elements.size(), 0);
  std::vector<uint64_t> factors(g.elements.size(), 0);
  std::vector<std::vector<NearSources::Candidate>> candidates(g.elements.size());
  parallelFor(g.elements.size(), [&](size_t i) {
    if (hidden[i]) return;
    candidates[i] = src.candidates(uint32_t(i));
    far[i] -= src.gather(g.elements[i].centroid, g.elements[i].normal, candidates[i], factors[i]).second;
    near[i] = factors[i] > 0;
    if (!near[i]) candidates[i] = {};
  });
  const std::vector<dvec3> farV = toVertices(far);
  // The far part's change by the occluders near the points of contact elements: FarVisibility
  // there less as interpolated from their elements' centroids.
  const FarAt fv = farAt(scene, g, elementB, reach, visibility);
  const bool vis = bool(fv);
  const std::vector<uint8_t> contact = contactElements(g, hidden, vis ? visibility.distance : 0.0);
  const std::vector<dvec3> farVisV = vis ? farAtCentroids(g, fv, contact, hidden, toVertices) : std::vector<dvec3>();
  const std::optional<CornerProbe> probe =
      vis && visibility.sources > 0 ? std::optional(probeCorners(g, fv, contact, farVisV, vertexIndirect)) : std::nullopt;
  // At the display vertices on those elements: far part + N(x) in place of the indirect light
  // the display interpolated; x a hair inside, as the display's own points.
  std::vector<dvec3> change(d.points.size(), dvec3(0.0));
  for (size_t k = 0; k < d.points.size(); ++k) {
    const DisplayPoint& p = d.points[k];
    const Element& e = g.elements[p.element];
    if (!near[p.element]) continue;
    double w[4];
    cornerWeights(e, p.u, p.v, w);
    for (uint32_t c = 0; c < e.vertexCount; ++c) change[k] += w[c] * (farV[e.vertex[c]] - vertexIndirect[e.vertex[c]]);
    ++stats.vertices;
  }
  // One pass: each side gathers the other's display as it was (the floor's light at a block's
  // base is nearly all direct, evaluated at its points; a second pass, the floor corrected by the
  // face, moved the Cornell box's strip by under 2%).
  std::vector<uint64_t> vertexFactors(d.points.size(), 0);
  std::vector<uint8_t> visiblePoints(d.points.size(), 0);
  std::vector<dvec3> out = d.values;
  parallelFor(d.points.size(), [&](size_t k) {
    const DisplayPoint& p = d.points[k];
    const Element& e = g.elements[p.element];
    if (!near[p.element]) return;
    const dvec3 x = p.position + 1e-4 * (e.centroid - p.position);
    dvec3 visible(0.0);
    if (vis && contact[p.element] && (!probe || probe->full[p.element])) {
      visible = farChange(fv, farVisV, e, p.u, p.v, p.position);
      ++visiblePoints[k];
    } else if (vis && contact[p.element]) {
      double w[4];
      cornerWeights(e, p.u, p.v, w);
      for (uint32_t c = 0; c < 4; ++c) visible += w[c] * probe->corner[4 * p.element + c];
    }
    const Material& m = scene.materials[e.material];
    out[k] = glm::max(d.values[k] + m.reflectance * (change[k] + visible + src.gather(x, e.normal, candidates[p.element], vertexFactors[k]).first), m.emission);
  });
  d.values = std::move(out);
  for (uint64_t f : factors) stats.factors += f;
  for (uint64_t f : vertexFactors) stats.factors += f;
  for (uint8_t v : visiblePoints) stats.visibilityPoints += v;
  if (probe) stats.visibilityPoints += probe->points;
  stats.seconds = now() - t0;
  return stats;
}

}  // namespace rad
