#include "occluders.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include <glm/geometric.hpp>

#include "base/union_find.h"
#include "closed_solids.h"

namespace rad {

namespace {

using glm::dvec3;

// Triangles whose normals differ by less than this (about 4.5e-5 rad) lie in one plane: float
// rounding of a tilted wall's grid tilts its triangles by about 1e-5 here and there.
constexpr double kCoplanarCos = 1.0 - 1e-9;
// A corner whose edges turn by less than this (sine) is a grid vertex on a straight edge.
constexpr double kCollinearSin = 1e-6;
// The eye's height over an occluder at least this fraction of its distance to the occluder's
// part in the view (cull_tests.glsl's kEdgeOn): seen nearly edge-on, a triangle's rasterized
// depth can be anything.
constexpr double kEdgeOn = 1.0 / 64.0;

uint64_t edgeKey(uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; }

// The outline of a piece's triangles: their directed edges, each used once, in one loop of
// vertex ids; nothing where an edge is used twice the same way, a vertex starts two outline
// edges, the outline is not one loop, or the piece is no disk.
std::optional<std::vector<uint32_t>> outline(const std::vector<uint32_t>& id, const std::vector<uint32_t>& tris) {
  std::unordered_set<uint64_t> edges;
  std::unordered_set<uint32_t> vertices;
  for (uint32_t t : tris)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = id[3 * t + k], b = id[3 * t + (k + 1) % 3];
      if (a == b || !edges.insert(edgeKey(a, b)).second) return std::nullopt;
      vertices.insert(a);
    }
  std::unordered_map<uint32_t, uint32_t> next;
  for (uint64_t e : edges) {
    const uint32_t a = uint32_t(e >> 32), b = uint32_t(e);
    if (!edges.count(edgeKey(b, a)) && !next.try_emplace(a, b).second) return std::nullopt;
  }
  if (next.empty()) return std::nullopt;
  const size_t undirected = (edges.size() - next.size()) / 2 + next.size();
  if (vertices.size() + tris.size() != undirected + 1) return std::nullopt;  // V - E + F = 1
  std::vector<uint32_t> loop{next.begin()->first};
  for (uint32_t v = next.at(loop[0]); v != loop[0]; v = next.at(v)) {
    if (loop.size() > next.size()) return std::nullopt;
    loop.push_back(v);
  }
  if (loop.size() != next.size()) return std::nullopt;
  return loop;
}

// The piece's convex polygon: its outline's corners, counter-clockwise about `n`, where the
// outline turns left at every corner it does not run straight through and once around in all.
std::optional<std::vector<glm::vec3>> convexCorners(const std::vector<glm::vec3>& ring, const dvec3& n) {
  std::vector<glm::vec3> corners;
  double turning = 0.0;
  const size_t N = ring.size();
  for (size_t i = 0; i < N; ++i) {
    const dvec3 p(ring[(i + N - 1) % N]), c(ring[i]), q(ring[(i + 1) % N]);
    const dvec3 u = c - p, v = q - c;
    const double s = glm::dot(glm::cross(u, v), n) / (glm::length(u) * glm::length(v));
    const double cosine = glm::dot(u, v) / (glm::length(u) * glm::length(v));
    if (std::abs(s) < kCollinearSin && cosine > 0.0) continue;
    if (!(s > 0.0)) return std::nullopt;
    turning += std::atan2(s, cosine);
    corners.push_back(ring[i]);
  }
  if (corners.size() < 3 || corners.size() > CULL_OCCLUDER_EDGES || std::abs(turning - 2 * M_PI) > 1e-3)
    return std::nullopt;
  return corners;
}

std::optional<Occluder> pieceOccluder(std::span<const glm::vec3> p, const std::vector<uint32_t>& id,
                                      const std::vector<uint32_t>& tris, double planarity, double minArea) {
  dvec3 sum(0.0);
  for (uint32_t t : tris) sum += glm::cross(dvec3(p[3 * t + 1] - p[3 * t]), dvec3(p[3 * t + 2] - p[3 * t]));
  if (!(0.5 * glm::length(sum) >= minArea) || !(glm::length(sum) > 0.0)) return std::nullopt;
  Occluder o;
  o.normal = glm::normalize(sum);
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  std::unordered_map<uint32_t, glm::vec3> at;
  for (uint32_t t : tris) {
    const dvec3 n = glm::cross(dvec3(p[3 * t + 1] - p[3 * t]), dvec3(p[3 * t + 2] - p[3 * t]));
    if (!(glm::dot(n, o.normal) > kCoplanarCos * glm::length(n))) return std::nullopt;
    for (uint32_t v = 3 * t; v < 3 * t + 3; ++v) {
      lo = std::min(lo, glm::dot(o.normal, dvec3(p[v])));
      hi = std::max(hi, glm::dot(o.normal, dvec3(p[v])));
      at.emplace(id[v], p[v]);
    }
  }
  if (hi - lo > planarity) return std::nullopt;
  const std::optional<std::vector<uint32_t>> loop = outline(id, tris);
  if (!loop) return std::nullopt;
  std::vector<glm::vec3> ring;
  for (uint32_t v : *loop) ring.push_back(at.at(v));
  std::optional<std::vector<glm::vec3>> corners = convexCorners(ring, o.normal);
  if (!corners) return std::nullopt;
  o.corners = std::move(*corners);
  for (const glm::vec3& c : o.corners) o.centre += dvec3(c) / double(o.corners.size());
  for (const glm::vec3& c : o.corners) o.radius = std::max(o.radius, glm::length(dvec3(c) - o.centre));
  o.offset = lo;
  o.thickness = hi - lo;
  return o;
}

// The solid angle of a convex polygon seen from the origin (Van Oosterom and Strackee, by fan).
double solidAngle(const std::vector<dvec3>& q) {
  double omega = 0.0;
  for (size_t i = 1; i + 1 < q.size(); ++i) {
    const dvec3 &a = q[0], &b = q[i], &c = q[i + 1];
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
    omega += std::abs(2.0 * std::atan2(glm::dot(a, glm::cross(b, c)), den));
  }
  return omega;
}

// Clips a convex polygon to the half-space q.f >= 0 (Sutherland and Hodgman); out: scratch.
void clip(std::vector<dvec3>& poly, const dvec3& f, std::vector<dvec3>& out) {
  out.clear();
  for (size_t i = 0; i < poly.size(); ++i) {
    const dvec3 &a = poly[i], &b = poly[(i + 1) % poly.size()];
    const double da = glm::dot(a, f), db = glm::dot(b, f);
    if (da >= 0.0) out.push_back(a);
    if ((da >= 0.0) != (db >= 0.0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  poly.swap(out);
}

}  // namespace

std::vector<Occluder> findOccluders(std::span<const glm::vec3> p, std::span<const uint32_t> surface,
                                    const dvec3& sceneMin, const dvec3& sceneMax, double planarity, double minArea) {
  const uint32_t T = uint32_t(surface.size());
  std::vector<uint32_t> all(T);
  std::iota(all.begin(), all.end(), 0u);
  const std::vector<uint32_t> id = vertexIds(p, surface, all);
  // Pieces: triangles joined across an edge the other uses the other way, in one plane.
  std::unordered_map<uint64_t, uint32_t> edgeOf;
  for (uint32_t t = 0; t < T; ++t)
    for (int k = 0; k < 3; ++k) edgeOf.emplace(edgeKey(id[3 * t + k], id[3 * t + (k + 1) % 3]), t);
  auto normal = [&](uint32_t t) {
    return glm::cross(dvec3(p[3 * t + 1] - p[3 * t]), dvec3(p[3 * t + 2] - p[3 * t]));
  };
  UnionFind pieces(T);
  for (uint32_t t = 0; t < T; ++t)
    for (int k = 0; k < 3; ++k) {
      auto it = edgeOf.find(edgeKey(id[3 * t + (k + 1) % 3], id[3 * t + k]));
      if (it == edgeOf.end()) continue;
      const dvec3 a = normal(t), b = normal(it->second);
      if (glm::dot(a, b) > kCoplanarCos * glm::length(a) * glm::length(b)) pieces.join(t, it->second);
    }
  std::unordered_map<uint32_t, std::vector<uint32_t>> byPiece;
  std::vector<uint32_t> roots;
  for (uint32_t t = 0; t < T; ++t) {
    std::vector<uint32_t>& tris = byPiece[pieces.find(t)];
    if (tris.empty()) roots.push_back(pieces.find(t));
    tris.push_back(t);
  }
  std::vector<Occluder> out;
  const dvec3 centre = 0.5 * (sceneMin + sceneMax), half = 0.5 * (sceneMax - sceneMin);
  const double depth = std::max(planarity, 0.01 * glm::length(sceneMax - sceneMin));
  for (uint32_t r : roots) {
    std::optional<Occluder> o = pieceOccluder(p, id, byPiece[r], planarity, minArea);
    if (!o) continue;
    // Some of the scene's box lies behind the plane by more than 1% of its size: it may hide
    // something (a room's outer walls, slightly twisted as the measured Cornell box's, do not).
    const double deepest = glm::dot(o->normal, centre) - glm::dot(glm::abs(o->normal), half);
    if (deepest < o->offset - depth) out.push_back(std::move(*o));
  }
  return out;
}

gpu::CullOccluderSet pickOccluders(std::span<const Occluder> occluders, const FaceProjection& view, float edgeSlack) {
  const dvec3 eye(glm::vec3(view.eyeNear));
  const double near = view.eyeNear.w;
  const dvec3 x(glm::vec3(view.x)), y(glm::vec3(view.y)), w(glm::vec3(view.w));
  const dvec3 frustum[4] = {w - x, w + x, w - y, w + y};  // q.f >= 0 inside
  dvec3 unit[4];
  for (int k = 0; k < 4; ++k) unit[k] = glm::normalize(frustum[k]);
  std::vector<std::pair<double, uint32_t>> ranked;  // solid angle inside the frustum, occluder
  std::vector<dvec3> q, scratch;
  for (uint32_t i = 0; i < occluders.size(); ++i) {
    const Occluder& o = occluders[i];
    const double height = glm::dot(o.normal, eye) - o.offset - o.thickness;
    if (height < 2.0 * near) continue;
    const dvec3 c = o.centre - eye;
    bool outside = false;  // its bounding sphere wholly outside one frustum plane
    for (const dvec3& f : unit) outside = outside || glm::dot(c, f) < -o.radius;
    if (outside) continue;
    q.clear();
    for (const glm::vec3& p : o.corners) q.push_back(dvec3(p) - eye);
    for (const dvec3& f : frustum) clip(q, f, scratch);
    if (q.size() < 3) continue;
    double far = 0.0;
    for (const dvec3& p : q) far = std::max(far, glm::length(p));
    if (height >= kEdgeOn * far) ranked.emplace_back(solidAngle(q), i);
  }
  const size_t K = std::min<size_t>(ranked.size(), CULL_MAX_OCCLUDERS);
  std::partial_sort(ranked.begin(), ranked.begin() + K, ranked.end(), std::greater<>());
  gpu::CullOccluderSet set{};
  set.count = uint32_t(K);
  set.edgeSlack = edgeSlack;
  for (size_t k = 0; k < K; ++k) {
    const Occluder& o = occluders[ranked[k].second];
    gpu::CullOccluder& g = set.occluders[k];
    // The eye's height rounded up: a box is behind only where it is by more.
    const float height = std::nextafter(float(glm::dot(o.normal, eye) - o.offset), std::numeric_limits<float>::max());
    g.plane = glm::vec4(glm::vec3(o.normal), height);
    g.edges = uint32_t(o.corners.size());
    for (size_t j = 0; j < o.corners.size(); ++j) {
      const dvec3 a = dvec3(o.corners[j]) - eye, b = dvec3(o.corners[(j + 1) % o.corners.size()]) - eye;
      g.edge[j] = glm::vec4(glm::vec3(glm::normalize(glm::cross(a, b))), 0.0f);
    }
  }
  return set;
}

}  // namespace rad
