#include "formfactor/hidden_elements.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "base/parallel.h"
#include "formfactor/hemicube.h"

namespace rad {

using glm::dvec3;

namespace {

// A tangent frame of n.
void tangents(const dvec3& n, dvec3& t, dvec3& b) {
  t = std::abs(n.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
  t = glm::normalize(glm::cross(n, t));
  b = glm::cross(n, t);
}

// Whether every one of kRays cosine-distributed rays from p (normal n) meets the back of a
// surface.
bool enclosed(const dvec3& p, const dvec3& n, const EmbreeScene& embree, std::vector<WorldRay>& rays,
              std::vector<uint32_t>& hit, std::vector<float>& dist) {
  constexpr int kRays = 12;
  dvec3 t, b;
  tangents(n, t, b);
  rays.clear();
  for (int k = 0; k < kRays; ++k) {  // a fixed spiral over the cosine-weighted hemisphere
    const double r2 = (k + 0.5) / kRays, phi = 2.399963229728653 * k;
    const double r = std::sqrt(r2), z = std::sqrt(1.0 - r2);
    const dvec3 d = r * std::cos(phi) * t + r * std::sin(phi) * b + z * n;
    rays.push_back({p + embree.offset() * n, d, std::numeric_limits<double>::infinity()});
  }
  hit.assign(rays.size(), 0);
  dist.assign(rays.size(), 0.0f);
  embree.firstHit(rays, hit, RayBatching::Packet16, dist);
  for (size_t k = 0; k < rays.size(); ++k)
    if (!(hit[k] == kNoElement && std::isfinite(dist[k]))) return false;
  return true;
}

// The centre of cell (x, y) of an n x n grid over a quad element (bilinear in its corners).
dvec3 cellCentre(const Geometry& g, const Element& e, int n, int x, int y) {
  const double u = (x + 0.5) / n, v = (y + 0.5) / n;
  const dvec3 &p0 = g.vertices[e.vertex[0]], &p1 = g.vertices[e.vertex[1]], &p2 = g.vertices[e.vertex[2]],
              &p3 = g.vertices[e.vertex[3]];
  return (1 - u) * (1 - v) * p0 + u * (1 - v) * p1 + u * v * p2 + (1 - u) * v * p3;
}

// Per cell of an n x n grid (bit x + n y), whether a ray along the normal from its centre meets
// the back of a surface: a candidate for the full test.
uint64_t candidateCells(const Geometry& g, const Element& e, int n, const EmbreeScene& embree, std::vector<WorldRay>& rays,
                        std::vector<uint32_t>& hit, std::vector<float>& dist) {
  rays.clear();
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      rays.push_back({cellCentre(g, e, n, x, y) + embree.offset() * e.normal, e.normal, std::numeric_limits<double>::infinity()});
  hit.assign(rays.size(), 0);
  dist.assign(rays.size(), 0.0f);
  embree.firstHit(rays, hit, RayBatching::Packet16, dist);
  uint64_t candidates = 0;
  for (size_t c = 0; c < rays.size(); ++c)
    if (hit[c] == kNoElement && std::isfinite(dist[c])) candidates |= uint64_t(1) << c;
  return candidates;
}

// The hidden cells of a quad element (hidden: what its centroid's test said). A 4 x 4 pass of
// normal rays finds the elements a wall may cross (some candidates, not all); only those get
// the kCellSide x kCellSide grid, whose candidates the full test confirms.
uint64_t elementHiddenCells(const Geometry& g, const Element& e, bool hidden, const EmbreeScene& embree,
                            std::vector<WorldRay>& rays, std::vector<uint32_t>& hit, std::vector<float>& dist) {
  const uint64_t coarse = candidateCells(g, e, 4, embree, rays, hit, dist);
  if (coarse == 0 || coarse == 0xFFFF) return hidden ? kAllCells : 0;
  const uint64_t candidates = candidateCells(g, e, kCellSide, embree, rays, hit, dist);
  uint64_t mask = 0;
  for (int c = 0; c < kElementCells; ++c)
    if ((candidates >> c & 1u) && enclosed(cellCentre(g, e, kCellSide, c % kCellSide, c / kCellSide), e.normal, embree, rays, hit, dist))
      mask |= uint64_t(1) << c;
  if (mask == 0 || mask == kAllCells) return hidden ? kAllCells : 0;  // the element's own test stands
  return mask;
}

// f(i, rays, hit, dist) for every element i, in parallel chunks of 256 that share the scratch.
template <class PerElement>
void forEachElement(size_t n, PerElement&& f) {
  parallelFor((n + 255) / 256, [&](size_t chunk) {
    std::vector<WorldRay> rays;
    std::vector<uint32_t> hit;
    std::vector<float> dist;
    for (size_t i = chunk * 256; i < std::min(n, (chunk + 1) * 256); ++i) f(i, rays, hit, dist);
  });
}

}  // namespace

std::vector<uint8_t> hiddenElements(const Geometry& g, const EmbreeScene& embree) {
  std::vector<uint8_t> hidden(g.elements.size(), 0);
  forEachElement(g.elements.size(), [&](size_t i, auto& rays, auto& hit, auto& dist) {
    const Element& e = g.elements[i];
    if (e.area > 0.0 && enclosed(e.centroid, e.normal, embree, rays, hit, dist)) hidden[i] = 1;
  });
  return hidden;
}

std::vector<uint64_t> hiddenCells(const Geometry& g, const EmbreeScene& embree, const std::vector<uint8_t>& hidden) {
  std::vector<uint64_t> cells(g.elements.size(), 0);
  forEachElement(g.elements.size(), [&](size_t i, auto& rays, auto& hit, auto& dist) {
    const Element& e = g.elements[i];
    cells[i] = hidden[i] ? kAllCells : 0;
    if (e.area > 0.0 && e.vertexCount == 4) cells[i] = elementHiddenCells(g, e, hidden[i], embree, rays, hit, dist);
  });
  return cells;
}

double litFraction(uint64_t hiddenCells) { return 1.0 - double(std::popcount(hiddenCells)) / kElementCells; }

namespace {

// Whether x, projected along e's normal, lies in element e (convex, its corners in order).
bool contains(const Geometry& g, const Element& e, const dvec3& x) {
  for (uint32_t k = 0; k < e.vertexCount; ++k) {
    const dvec3& a = g.vertices[e.vertex[k]];
    const dvec3& b = g.vertices[e.vertex[(k + 1) % e.vertexCount]];
    if (glm::dot(glm::cross(b - a, x - a), e.normal) < 0.0) return false;
  }
  return true;
}

// Where patch p's shot leaves from (LitParts::shootingPoint).
dvec3 shootingPoint(const Geometry& g, const Patch& p, const std::vector<uint64_t>& cells) {
  // The lit part's centroid: lit elements whole, the lit cells of those a wall crosses.
  dvec3 sum(0.0);
  double lit = 0.0;
  for (uint32_t k = 0; k < p.elementCount; ++k) {
    const uint32_t i = p.firstElement + k;
    const Element& e = g.elements[i];
    if (cells[i] == 0) {
      sum += e.area * e.centroid, lit += e.area;
    } else if (cells[i] != kAllCells) {
      const double a = e.area / kElementCells;
      for (int c = 0; c < kElementCells; ++c)
        if (!(cells[i] >> c & 1u)) sum += a * cellCentre(g, e, kCellSide, c % kCellSide, c / kCellSide), lit += a;
    }
  }
  if (!(lit > 0.0)) return p.centroid;
  const dvec3 c = sum / lit;
  // Kept where it lies on a wholly lit element; else (an L-shaped lit part's centroid may lie
  // on the hidden part, or on a hidden cell of an element a wall crosses) the nearest wholly lit
  // element's centroid, half an element from anything hidden, or where there is none the nearest
  // lit cell's centre.
  double best = INFINITY, bestWhole = INFINITY, bestCell = INFINITY;
  uint32_t nearest = UINT32_MAX;  // the element holding c, else the one of the nearest centroid
  bool holds = false;
  dvec3 whole = c, cell = c;
  for (uint32_t k = 0; k < p.elementCount; ++k) {
    const uint32_t i = p.firstElement + k;
    const Element& e = g.elements[i];
    if (!(e.area > 0.0)) continue;
    const double d = glm::dot(e.centroid - c, e.centroid - c);
    if (!holds && contains(g, e, c)) holds = true, nearest = i;
    if (!holds && d < best) best = d, nearest = i;
    if (cells[i] == 0 && d < bestWhole) bestWhole = d, whole = e.centroid;
    if (cells[i] == 0 || cells[i] == kAllCells) continue;
    for (int q = 0; q < kElementCells; ++q) {
      if (cells[i] >> q & 1u) continue;
      const dvec3 x = cellCentre(g, e, kCellSide, q % kCellSide, q / kCellSide);
      const double dq = glm::dot(x - c, x - c);
      if (dq < bestCell) bestCell = dq, cell = x;
    }
  }
  if (nearest == UINT32_MAX) return p.centroid;
  if (cells[nearest] == 0) return c;
  return std::isfinite(bestWhole) ? whole : cell;
}

}  // namespace

LitParts litParts(const Geometry& g, std::vector<uint8_t> hidden, std::vector<uint64_t> cells) {
  LitParts parts;
  if (hidden.empty()) hidden.assign(g.elements.size(), 0);
  if (cells.empty())
    for (uint8_t h : hidden) cells.push_back(h ? kAllCells : 0);
  parts.share.resize(g.elements.size());
  for (size_t i = 0; i < g.elements.size(); ++i) parts.share[i] = litFraction(cells[i]);
  parts.shootingPoint.resize(g.patches.size());
  parts.partlyHidden.assign(g.patches.size(), 0);
  for (uint32_t p = 0; p < g.patches.size(); ++p) {
    const Patch& patch = g.patches[p];
    double lit = 0.0;
    for (uint32_t k = 0; k < patch.elementCount; ++k) lit += g.elements[patch.firstElement + k].area * parts.share[patch.firstElement + k];
    parts.partlyHidden[p] = lit > 0.0 && lit < patch.area * (1.0 - 1e-9);
    parts.shootingPoint[p] = parts.partlyHidden[p] ? shootingPoint(g, patch, cells) : patch.centroid;
  }
  parts.hidden = std::move(hidden);
  parts.cells = std::move(cells);
  return parts;
}

LitParts litParts(const Geometry& g, const EmbreeScene& embree) {
  std::vector<uint8_t> hidden = hiddenElements(g, embree);
  std::vector<uint64_t> cells = hiddenCells(g, embree, hidden);
  return litParts(g, std::move(hidden), std::move(cells));
}

}  // namespace rad
