#include "formfactor/occluders.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

namespace rad {

using glm::dvec3;

namespace {

// Surfaces with more planes than this (spheres, tori, detailed meshes) give no occluders: their
// facets are small, and grouping them would cost elements x planes.
constexpr size_t kMaxPlanesPerSurface = 64;

struct Group {
  dvec3 normal{0.0};
  double offset = 0.0;
  double area = 0.0;
  std::vector<uint32_t> vertices;  // with repeats
};

double cross2(const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// The convex hull (Andrew's monotone chain) of p, counter-clockwise, as indices into p.
std::vector<size_t> hull2(const std::vector<glm::dvec2>& p) {
  std::vector<size_t> order(p.size());
  for (size_t k = 0; k < p.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return p[a].x < p[b].x || (p[a].x == p[b].x && p[a].y < p[b].y); });
  if (order.size() < 3) return order;
  std::vector<size_t> h(2 * order.size());
  size_t k = 0;
  for (size_t i = 0; i < order.size(); ++i) {  // lower chain
    while (k >= 2 && cross2(p[h[k - 2]], p[h[k - 1]], p[order[i]]) <= 0.0) --k;
    h[k++] = order[i];
  }
  for (size_t i = order.size() - 1, t = k + 1; i-- > 0;) {  // upper chain
    while (k >= t && cross2(p[h[k - 2]], p[h[k - 1]], p[order[i]]) <= 0.0) --k;
    h[k++] = order[i];
  }
  h.resize(k - 1);
  return h;
}

// The group as an occluder, when its elements tile the convex hull of their vertices.
bool toOccluder(const Geometry& g, Group& grp, ConvexOccluder& out) {
  std::sort(grp.vertices.begin(), grp.vertices.end());
  grp.vertices.erase(std::unique(grp.vertices.begin(), grp.vertices.end()), grp.vertices.end());
  const dvec3 n = grp.normal;
  const dvec3 u = glm::normalize(std::abs(n.x) < 0.9 ? glm::cross(n, dvec3(1, 0, 0)) : glm::cross(n, dvec3(0, 1, 0)));
  const dvec3 v = glm::cross(n, u);
  std::vector<glm::dvec2> p;
  p.reserve(grp.vertices.size());
  for (uint32_t id : grp.vertices) {
    const dvec3& x = g.vertices[id];
    if (std::abs(glm::dot(n, x) - grp.offset) > 1e-9 * g.diagonal) return false;  // not flat after all
    p.push_back({glm::dot(u, x), glm::dot(v, x)});
  }
  const std::vector<size_t> h = hull2(p);
  if (h.size() < 3) return false;
  double area = 0.0;
  for (size_t k = 0; k < h.size(); ++k) area += 0.5 * cross2(glm::dvec2(0.0), p[h[k]], p[h[(k + 1) % h.size()]]);
  if (!(std::abs(area - grp.area) <= 1e-7 * area)) return false;  // a hole or a notch: not convex
  out.polygon.clear();
  out.centroid = dvec3(0.0);
  for (size_t k : h) {
    out.polygon.push_back(g.vertices[grp.vertices[k]]);
    out.centroid += out.polygon.back();
  }
  out.centroid /= double(out.polygon.size());
  out.normal = n;
  out.offset = grp.offset;
  out.area = area;
  return true;
}

}  // namespace

std::vector<ConvexOccluder> findMeshOccluders(const Geometry& g, double minArea) {
  uint32_t surfaces = 0;
  for (const Element& e : g.elements) surfaces = std::max(surfaces, e.surface + 1);
  std::vector<std::vector<Group>> groups(surfaces);
  std::vector<uint8_t> tooMany(surfaces, 0);
  for (const Element& e : g.elements) {
    if (tooMany[e.surface] || !(e.area > 0.0)) continue;
    std::vector<Group>& gs = groups[e.surface];
    Group* at = nullptr;
    for (Group& grp : gs)
      if (glm::dot(grp.normal, e.normal) > 1.0 - 1e-9 && std::abs(glm::dot(grp.normal, e.centroid) - grp.offset) < 1e-9 * g.diagonal) {
        at = &grp;
        break;
      }
    if (!at) {
      if (gs.size() == kMaxPlanesPerSurface) {
        tooMany[e.surface] = 1;
        gs.clear();
        continue;
      }
      gs.push_back({e.normal, glm::dot(e.normal, e.centroid), 0.0, {}});
      at = &gs.back();
    }
    at->area += e.area;
    at->vertices.insert(at->vertices.end(), e.vertex, e.vertex + e.vertexCount);
  }
  std::vector<ConvexOccluder> out;
  for (std::vector<Group>& gs : groups)
    for (Group& grp : gs) {
      ConvexOccluder o;
      if (grp.area >= minArea && toOccluder(g, grp, o)) out.push_back(std::move(o));
    }
  return out;
}

ShooterUmbra::ShooterUmbra(std::span<const ConvexOccluder> occluders, std::span<const dvec3> shooter, double diagonal,
                           size_t maxOccluders)
    : points_(shooter.size()), margin_(kMargin * diagonal) {
  if (shooter.empty()) return;
  dvec3 c(0.0);
  for (const dvec3& y : shooter) c += y;
  c /= double(shooter.size());
  // The shooter must lie in front of the occluder by 4 margins: the crossing stays more than
  // Embree's ray offset (EmbreeScene::kRelativeOffset, the margin) from the shooter's end.
  const double minDepth = 4.0 * margin_;
  std::vector<std::pair<double, size_t>> ranked;
  for (size_t o = 0; o < occluders.size(); ++o) {
    const ConvexOccluder& occ = occluders[o];
    double lo = INFINITY, hi = -INFINITY;
    for (const dvec3& y : shooter) {
      const double s = glm::dot(occ.normal, y) - occ.offset;
      lo = std::min(lo, s), hi = std::max(hi, s);
    }
    if (!(lo >= minDepth || hi <= -minDepth)) continue;
    const dvec3 q = occ.centroid;
    const double r = std::max(glm::length(q - c), 1e-12 * diagonal);
    ranked.push_back({occ.area * std::abs(glm::dot(occ.normal, q - c)) / (r * r * r), o});
  }
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
  if (ranked.size() > maxOccluders) ranked.resize(maxOccluders);
  for (const auto& [score, o] : ranked) {
    const ConvexOccluder& occ = occluders[o];
    Umbra u;
    const double side = glm::dot(occ.normal, shooter[0]) - occ.offset > 0.0 ? -1.0 : 1.0;  // shooter negative
    u.face = {side * occ.normal, side * occ.offset};
    const dvec3 inside = occ.centroid;
    u.edgeCount = occ.polygon.size();
    for (const dvec3& y : shooter) {
      u.depth.push_back(-(glm::dot(u.face.n, y) - u.face.d));
      for (size_t e = 0; e < u.edgeCount; ++e) {
        const dvec3 a = occ.polygon[e], b = occ.polygon[(e + 1) % u.edgeCount];
        dvec3 n = glm::normalize(glm::cross(a - y, b - y));
        if (glm::dot(n, inside - y) < 0.0) n = -n;
        u.edges.push_back({n, glm::dot(n, y)});
      }
    }
    umbrae_.push_back(std::move(u));
  }
}

bool ShooterUmbra::hides(std::span<const dvec3> receiver) const {
  for (const Umbra& u : umbrae_) {
    bool all = true;
    for (const dvec3& p : receiver) {
      const double behind = glm::dot(u.face.n, p) - u.face.d;
      if (!(behind >= margin_)) {
        all = false;
        break;
      }
      // The crossing c = y + t (p - y), t = depth / (depth + behind), lies t x p's distance
      // inside each edge plane through y: that must be at least the margin.
      for (size_t k = 0; k < points_ && all; ++k) {
        const double need = margin_ * (u.depth[k] + behind) / u.depth[k];
        const Plane* e = &u.edges[k * u.edgeCount];
        for (size_t m = 0; m < u.edgeCount; ++m)
          if (!(glm::dot(e[m].n, p) - e[m].d >= need)) {
            all = false;
            break;
          }
      }
      if (!all) break;
    }
    if (all) return true;
  }
  return false;
}

}  // namespace rad
