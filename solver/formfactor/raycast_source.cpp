#include "formfactor/raycast_source.h"

#include "base/clock.h"
#include "base/parallel.h"

#include <algorithm>
#include <array>
#include <map>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "formfactor/hemicube.h"
#include "formfactor/hidden_elements.h"
#include "formfactor/sampling.h"

namespace rad {

namespace {

using glm::dvec3;

// The part of `polygon` in front of the plane through p with normal n, relative to p.
void clipToHemisphere(const dvec3& p, const dvec3& n, std::span<const dvec3> polygon, std::vector<dvec3>& out) {
  out.clear();
  const size_t m = polygon.size();
  double scale = 0.0;
  for (const dvec3& v : polygon) scale = std::max(scale, glm::length(v - p));
  const double tol = 1e-12 * scale;
  auto height = [&](const dvec3& r) {
    double d = glm::dot(n, r);
    return std::abs(d) <= tol ? 0.0 : d;
  };
  for (size_t k = 0; k < m; ++k) {
    dvec3 a = polygon[k] - p, b = polygon[(k + 1) % m] - p;
    double da = height(a), db = height(b);
    if (da >= 0.0) out.push_back(a);
    if ((da > 0.0 && db < 0.0) || (da < 0.0 && db > 0.0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
}

// One edge's term of Lambert's sum, its ends a and b relative to the receiving point.
double edgeTerm(const dvec3& n, const dvec3& a, const dvec3& b) {
  const dvec3 c = glm::cross(a, b);
  const double len = glm::length(c);
  // An edge in line with the point subtends no angle (a repeated vertex, or p on its line).
  if (!(len > 1e-14 * glm::length(a) * glm::length(b))) return 0.0;
  return std::atan2(len, glm::dot(a, b)) * glm::dot(n, c) / len;
}

// Lambert's sum over the edges of a polygon given relative to the receiving point.
double lambertSum(const dvec3& n, const std::vector<dvec3>& R) {
  if (R.size() < 3) return 0.0;
  double sum = 0.0;
  for (size_t k = 0; k < R.size(); ++k) sum += edgeTerm(n, R[k], R[(k + 1) % R.size()]);
  return std::abs(sum) / (2.0 * M_PI);
}

// Lambert's sum over a union of polygons given by the edges of its contour (the pieces' edges;
// shared ones cancel, in the sum as in the list), all in front of p's tangent plane.
double contourSum(const dvec3& p, const dvec3& n, const std::vector<std::pair<dvec3, dvec3>>& contour) {
  double sum = 0.0;
  for (const auto& [A, B] : contour) sum += edgeTerm(n, A - p, B - p);
  return std::abs(sum) / (2.0 * M_PI);
}

// The same contour with the edges along one line merged: Lambert's edge terms of collinear
// edges add (one plane through the point and the line, angles that add up), and opposite ones
// cancel, so the sum is the same (up to rounding; the rows keep floats) while the pieces'
// outline (runs of lit cells beside whole elements: 58 edges a patch on average in the Cornell
// box) shrinks to the outline proper.
// Edges lie on one line when their directions agree and their distance is under 1e-9 of
// `scale`; on each line the net count of edges over each stretch (+1 along the line's
// direction, -1 against) gives the merged edges.
std::vector<std::pair<dvec3, dvec3>> mergeCollinear(const std::vector<std::pair<dvec3, dvec3>>& edges, double scale) {
  const double tol = 1e-9 * std::max(scale, 1e-300);
  std::vector<std::pair<dvec3, dvec3>> out;
  std::vector<uint8_t> used(edges.size(), 0);
  for (size_t i = 0; i < edges.size(); ++i) {
    if (used[i]) continue;
    const dvec3 o = edges[i].first, d = glm::normalize(edges[i].second - edges[i].first);
    std::vector<std::pair<double, int>> events;  // (position along d, +1 or -1 from there)
    for (size_t j = i; j < edges.size(); ++j) {
      if (used[j]) continue;
      const dvec3 a = edges[j].first - o, b = edges[j].second - o;
      if (glm::length(glm::cross(d, a)) > tol || glm::length(glm::cross(d, b)) > tol) continue;
      used[j] = 1;
      double ta = glm::dot(a, d), tb = glm::dot(b, d);
      const int sign = tb > ta ? 1 : -1;
      if (sign < 0) std::swap(ta, tb);
      events.push_back({ta, sign}), events.push_back({tb, -sign});
    }
    std::sort(events.begin(), events.end());
    int net = 0;
    double from = 0.0;
    for (size_t k = 0; k < events.size();) {
      const double t = events[k].first;
      int next = net;
      while (k < events.size() && events[k].first - t <= tol) next += events[k++].second;
      if (next != net) {
        for (int r = 0; r < std::abs(net); ++r)  // the stretch [from, t] counted net times
          out.push_back(net > 0 ? std::pair{o + from * d, o + t * d} : std::pair{o + t * d, o + from * d});
        from = t, net = next;
      }
    }
  }
  return out;
}

std::vector<uint32_t>& scratchPerm() {
  thread_local std::vector<uint32_t> perm;
  return perm;
}

}  // namespace

double pointToPolygonFactor(const dvec3& p, const dvec3& n, std::span<const dvec3> polygon) {
  // A triangle or quad wholly in front of the plane is its own clipped polygon (clipToHemisphere
  // keeps every corner, and adds none): summed as it is, the same to the bit.
  if (polygon.size() <= 4) {
    std::array<dvec3, 4> r;
    bool front = true;
    for (size_t k = 0; k < polygon.size() && front; ++k) r[k] = polygon[k] - p, front = glm::dot(n, r[k]) >= 0.0;
    if (front) {
      if (polygon.size() < 3) return 0.0;
      double sum = 0.0;
      for (size_t k = 0; k < polygon.size(); ++k) sum += edgeTerm(n, r[k], r[(k + 1) % polygon.size()]);
      return std::abs(sum) / (2.0 * M_PI);
    }
  }
  thread_local std::vector<dvec3> clipped;  // no allocation per call
  clipToHemisphere(p, n, polygon, clipped);
  return lambertSum(n, clipped);
}

// Each contour edge's part in front of the plane, and along the plane the union's stretches.
// Those lie on one line in the plane, where an edge's term is the signed angle it subtends
// about n, and signed angles along a line add up: the stretches' terms telescope to the angles
// (from any one point of the line) of the points where contour edges cross the plane, entries
// minus exits, whichever exit a stretch joins to which entry.
double pointToContourFactor(const dvec3& p, const dvec3& n, const std::vector<std::pair<dvec3, dvec3>>& contour) {
  double scale = 0.0;  // every end of an edge is the start of another: the starts are all the corners
  for (const auto& edge : contour) scale = std::max(scale, glm::length(edge.first - p));
  const double tol = 1e-12 * scale;
  auto height = [&](const dvec3& r) {
    double d = glm::dot(n, r);
    return std::abs(d) <= tol ? 0.0 : d;
  };
  double sum = 0.0;
  bool crossed = false;
  dvec3 from(0.0);  // the first crossing: where the angles along the line are measured from
  auto crossing = [&](const dvec3& x, double sign) {
    if (crossed) sum += sign * edgeTerm(n, from, x);
    else from = x, crossed = true;
  };
  for (const auto& [A, B] : contour) {
    const dvec3 a = A - p, b = B - p;
    const double da = height(a), db = height(b);
    if (da >= 0.0 && db >= 0.0) {
      sum += edgeTerm(n, a, b);
    } else if (da >= 0.0 || db >= 0.0) {
      const dvec3 x = a + (b - a) * (da / (da - db));
      if (da >= 0.0) sum += edgeTerm(n, a, x), crossing(x, -1.0);  // leaves: a stretch along the plane begins
      else sum += edgeTerm(n, x, b), crossing(x, 1.0);             // enters: a stretch ends
    }
  }
  return std::abs(sum) / (2.0 * M_PI);
}

std::vector<uint8_t> flatSurfaces(const Geometry& g) {
  uint32_t surfaces = 0;
  for (const Element& e : g.elements) surfaces = std::max(surfaces, e.surface + 1);
  std::vector<uint8_t> flat(surfaces, 1);
  std::vector<dvec3> first(surfaces, dvec3(0.0));
  for (const Element& e : g.elements) {
    if (!(e.area > 0.0)) continue;
    if (first[e.surface] == dvec3(0.0)) first[e.surface] = e.normal;
    else if (std::abs(glm::dot(first[e.surface], e.normal)) < 0.999) flat[e.surface] = 0;
  }
  return flat;
}

struct RaycastSource::Shooter {
  uint32_t patch = 0, surface = 0;
  uint64_t seed = 0;
  dvec3 corner[4];
  uint32_t cornerCount = 0;
  dvec3 centroid{0.0}, normal{0.0};
  double area = 0.0;
  double diameter = 0.0;                       // of the patch's corners
  uint32_t firstElement = 0, elementCount = 0;  // the patch's elements
  // Their groups for SparseRow::nearWeight (groupElements): count, each element's group, each
  // group's polygon (4 corners; empty when the group is one element), lit area and whether it
  // holds a hidden element.
  uint32_t groups = 0;
  std::vector<uint8_t> groupOf;
  std::vector<std::array<dvec3, 4>> groupPolygon;
  std::vector<double> groupLitArea;
  std::vector<uint8_t> groupHidden;
  // A patch with hidden elements or cells shoots from the rest only (setHidden): its lit
  // elements whole and the lit cells of those a wall crosses, each a polygon; empty when all
  // is lit.
  struct Piece {
    uint32_t element = 0, count = 0;
    dvec3 c[4];
  };
  std::vector<Piece> lit;
  std::vector<std::pair<dvec3, dvec3>> contour;  // the lit pieces' outline (litPieces)
  ShooterUmbra umbra;  // the occluders that may hide receivers from it (prepare)
};

namespace {

// Whether every corner of a shooter lies in front of receiver e's tangent plane (so nothing of
// it is clipped), by more than clipToHemisphere's tolerance.
bool inFront(const Element& e, const dvec3* corner, uint32_t count) {
  double scale = 0.0;
  for (uint32_t k = 0; k < count; ++k) scale = std::max(scale, glm::length(corner[k] - e.centroid));
  for (uint32_t k = 0; k < count; ++k)
    if (!(glm::dot(e.normal, corner[k] - e.centroid) > 1e-9 * scale)) return false;
  return true;
}

}  // namespace

// The occluders a shooter tests its receivers against (ShooterUmbra), the largest in its view:
// a room's walls and floor, with their door pieces, and the furniture nearest the shooter.
constexpr size_t kMaxShooterOccluders = 16;

RaycastSource::RaycastSource(const Geometry& geometry, const RaycastOptions& options) : geo_(geometry), opt_(options) {
  double t = now();
  embree_ = std::make_unique<EmbreeScene>(geometry);
  flat_ = flatSurfaces(geometry);
  if (opt_.occlusion && opt_.occluderCulling) occluders_ = findMeshOccluders(geometry, 0.0);
  buildSeconds_ = now() - t;
  opt_.shadowRays = std::max(1, opt_.shadowRays);
  // N cells over the unit square: rows of nearly equal counts, so any N stratifies.
  const int N = opt_.shadowRays, rowsV = std::max(1, int(std::lround(std::sqrt(double(N)))));
  for (int row = 0; row < rowsV; ++row) {
    const int cellsU = N / rowsV + (row < N % rowsV ? 1 : 0);
    for (int col = 0; col < cellsU; ++col)
      cells_.push_back({double(col) / cellsU, double(row) / rowsV, 1.0 / cellsU, 1.0 / rowsV,
                        1.0 / (double(cellsU) * rowsV)});
  }
  threads_ = opt_.threads ? opt_.threads : hardwareThreads();
}

RaycastSource::~RaycastSource() = default;

StageTimes RaycastSource::stageTimes() const { return {{"raycast", seconds_}, {"embree_build", buildSeconds_}}; }

RaycastSource::Shooter RaycastSource::prepare(const ShooterRequest& r) const {
  const Patch& p = geo_.patches[r.patch];
  Shooter s;
  s.patch = r.patch;
  s.surface = p.surface;
  s.seed = r.seed;
  s.cornerCount = p.cornerCount;
  std::copy(p.corner, p.corner + p.cornerCount, s.corner);
  s.centroid = p.centroid;
  s.normal = p.normal;
  s.area = p.area;
  s.firstElement = p.firstElement;
  s.elementCount = p.elementCount;
  for (uint32_t a = 0; a < p.cornerCount; ++a)
    for (uint32_t b = a + 1; b < p.cornerCount; ++b) s.diameter = std::max(s.diameter, glm::length(p.corner[a] - p.corner[b]));
  if (!hidden_.empty()) litPieces(s);
  if (opt_.elementWeights) groupElements(s);
  if (!occluders_.empty()) {
    // Every point a shadow ray may end at on the shooter lies in the hull of its corners when the
    // patch is flat; a curved one's elements may bulge out of it, so their vertices count too.
    std::vector<dvec3> points(p.corner, p.corner + p.cornerCount);
    if (!flat_[p.surface])
      for (uint32_t k = 0; k < p.elementCount; ++k) {
        const Element& el = geo_.elements[p.firstElement + k];
        for (uint32_t v = 0; v < el.vertexCount; ++v) points.push_back(geo_.vertices[el.vertex[v]]);
      }
    s.umbra = ShooterUmbra(occluders_, points, geo_.diagonal, kMaxShooterOccluders);
  }
  return s;
}

// A point of the shooter at (u, v) of the unit square and the area element there: on the patch,
// or (lit part only) on lit element floor(u n), its own (u n - floor, v), the area element
// times n so the kernel weights integrate over the lit area.
dvec3 RaycastSource::shooterPoint(const Shooter& s, double u, double v, double& jacobian) const {
  if (s.lit.empty()) return pointOn(s.corner, s.cornerCount, u, v, jacobian);
  const double n = double(s.lit.size()), x = std::min(u * n, n - 1e-9);
  const Shooter::Piece& piece = s.lit[size_t(x)];
  const dvec3 y = pointOn(piece.c, piece.count, x - std::floor(x), v, jacobian);
  jacobian *= n;
  return y;
}

void RaycastSource::litPieces(Shooter& s) const {
  bool all = true;
  double litArea = 0.0;
  for (uint32_t k = 0; k < s.elementCount; ++k) {
    const uint32_t id = s.firstElement + k;
    const Element& el = geo_.elements[id];
    const uint64_t cells = hiddenMask(id);
    if (cells) all = false;
    if (cells == kAllCells) continue;
    dvec3 c[4];
    for (uint32_t v = 0; v < el.vertexCount; ++v) c[v] = geo_.vertices[el.vertex[v]];
    if (!cells) {
      Shooter::Piece piece{id, el.vertexCount, {}};
      std::copy(c, c + el.vertexCount, piece.c);
      s.lit.push_back(piece);
      litArea += el.area;
      continue;
    }
    auto at = [&](double u, double v) { return (1 - u) * (1 - v) * c[0] + u * (1 - v) * c[1] + u * v * c[2] + (1 - u) * v * c[3]; };
    for (int y = 0; y < kCellSide; ++y)  // each row's runs of lit cells, one piece each
      for (int x = 0; x < kCellSide;) {
        if (cells >> (x + kCellSide * y) & 1u) {
          ++x;
          continue;
        }
        const int x0 = x;
        while (x < kCellSide && !(cells >> (x + kCellSide * y) & 1u)) ++x;
        const double u0 = double(x0) / kCellSide, u1 = double(x) / kCellSide, v0 = double(y) / kCellSide,
                     v1 = double(y + 1) / kCellSide;
        s.lit.push_back({id, 4, {at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)}});
      }
    litArea += el.area * litFraction(cells);
  }
  if (all) s.lit.clear();  // all lit: the patch as it is
  else s.area = litArea;
  // The pieces' edges, those two pieces share (the same corners, opposite ways) cancelled.
  std::map<std::array<double, 6>, int> edges;
  for (const Shooter::Piece& piece : s.lit)
    for (uint32_t k = 0; k < piece.count; ++k) {
      const dvec3 &a = piece.c[k], &b = piece.c[(k + 1) % piece.count];
      const auto reverse = edges.find({b.x, b.y, b.z, a.x, a.y, a.z});
      if (reverse != edges.end() && --reverse->second == 0) edges.erase(reverse);
      else if (reverse == edges.end()) ++edges[{a.x, a.y, a.z, b.x, b.y, b.z}];
    }
  std::vector<std::pair<dvec3, dvec3>> pieces;
  for (const auto& [k, n] : edges)
    for (int r = 0; r < n; ++r) pieces.push_back({dvec3(k[0], k[1], k[2]), dvec3(k[3], k[4], k[5])});
  s.contour = mergeCollinear(pieces, s.diameter);
}

void RaycastSource::groupElements(Shooter& s) const {
  const bool grouped = s.elementCount > kMaxShooterGroups && s.cornerCount == 4;
  s.groups = grouped ? kMaxShooterGroups : s.elementCount;
  if (!grouped && s.elementCount > kMaxShooterGroups) {  // not a quad: no weights
    s.groups = 0;
    return;
  }
  s.groupOf.assign(s.elementCount, 0);
  s.groupLitArea.assign(s.groups, 0.0);
  s.groupHidden.assign(s.groups, 0);
  s.groupPolygon.clear();
  // Patch coordinates (u, v) in [0, 1]^2 of a point, affine from corner 0 along its two edges.
  const dvec3 o = s.corner[0], eu = s.corner[1] - o, ev = s.corner[3] - o;
  const double uu = glm::dot(eu, eu), vv = glm::dot(ev, ev), uv = glm::dot(eu, ev), det = uu * vv - uv * uv;
  auto coords = [&](const dvec3& x) {
    const dvec3 d = x - o;
    const double du = glm::dot(d, eu), dv = glm::dot(d, ev);
    return glm::dvec2((vv * du - uv * dv) / det, (uu * dv - uv * du) / det);
  };
  std::vector<glm::dvec4> bounds(s.groups, glm::dvec4(1e300, 1e300, -1e300, -1e300));
  for (uint32_t k = 0; k < s.elementCount; ++k) {
    const uint32_t id = s.firstElement + k;
    const Element& el = geo_.elements[id];
    uint32_t g = k;
    if (grouped) {
      const glm::dvec2 c = coords(el.centroid);
      g = uint32_t(std::clamp(int(c.x * 4.0), 0, 3) + 4 * std::clamp(int(c.y * 4.0), 0, 3));
      for (uint32_t v = 0; v < el.vertexCount; ++v) {
        const glm::dvec2 q = coords(geo_.vertices[el.vertex[v]]);
        bounds[g] = glm::dvec4(std::min(bounds[g].x, q.x), std::min(bounds[g].y, q.y), std::max(bounds[g].z, q.x),
                               std::max(bounds[g].w, q.y));
      }
    }
    s.groupOf[k] = uint8_t(g);
    const uint64_t cells = hiddenMask(id);
    if (cells) s.groupHidden[g] = 1;
    s.groupLitArea[g] += el.area * litFraction(cells);
  }
  if (!grouped) return;
  s.groupPolygon.resize(s.groups);
  for (uint32_t g = 0; g < s.groups; ++g) {
    const glm::dvec4& b = bounds[g];
    s.groupPolygon[g] = {o + b.x * eu + b.y * ev, o + b.z * eu + b.y * ev, o + b.z * eu + b.w * ev, o + b.x * eu + b.w * ev};
  }
}

void RaycastSource::elementWeights(const Shooter& s, const Element& receiver, float* w) const {
  thread_local std::vector<dvec3> clipped;
  thread_local std::vector<double> f;
  f.assign(s.groups, 0.0);
  auto lambert = [&](const dvec3* c, uint32_t n) {
    clipToHemisphere(receiver.centroid, receiver.normal, std::span<const dvec3>(c, n), clipped);
    return clipped.size() >= 3 ? lambertSum(receiver.normal, clipped) : 0.0;
  };
  double sum = 0.0;
  const bool grouped = !s.groupPolygon.empty();
  for (uint32_t g = 0; grouped && g < s.groups; ++g)
    if (!s.groupHidden[g]) f[g] = lambert(s.groupPolygon[g].data(), 4);
  // One element per group, or groups holding hidden elements or cells: piece by piece (lit
  // ones).
  if (s.lit.empty()) {
    for (uint32_t k = 0; k < s.elementCount; ++k) {
      const uint32_t g = s.groupOf[k];
      if (grouped) continue;  // no group holds anything hidden
      const Element& el = geo_.elements[s.firstElement + k];
      dvec3 c[4];
      for (uint32_t v = 0; v < el.vertexCount; ++v) c[v] = geo_.vertices[el.vertex[v]];
      f[g] += lambert(c, el.vertexCount);
    }
  }
  for (const Shooter::Piece& piece : s.lit) {
    const uint32_t g = s.groupOf[piece.element - s.firstElement];
    if (!grouped || s.groupHidden[g]) f[g] += lambert(piece.c, piece.count);
  }
  for (uint32_t g = 0; g < s.groups; ++g) sum += f[g];
  for (uint32_t g = 0; g < s.groups; ++g) {
    const double a = s.groupLitArea[g];
    // Uniform (1 per lit group) where no group is in view of the centroid.
    w[g] = !(a > 0.0) ? 0.0f : float(sum > 0.0 ? f[g] / sum * s.area / a : 1.0);
  }
}

double RaycastSource::factorNear(const Shooter& s, uint32_t j, std::vector<WorldRay>& rays, std::vector<double>& weight,
                                 std::vector<uint8_t>& blocked, std::vector<float>& near, bool& isNear) const {
  isNear = false;
  const double F = factor(s, j, rays, weight, blocked);
  if (!opt_.elementWeights || !(F > 0.0) || s.groups < 2) return F;
  const Element& e = geo_.elements[j];
  if (!(glm::length(e.centroid - s.centroid) < (0.5 + kNearWeightReach) * s.diameter)) return F;
  near.resize(s.groups);
  elementWeights(s, e, near.data());
  isNear = true;
  return F;
}

double RaycastSource::factor(const Shooter& s, uint32_t j, std::vector<WorldRay>& rays, std::vector<double>& weight,
                             std::vector<uint8_t>& blocked) const {
  const Element& e = geo_.elements[j];
  // A flat surface cannot see itself; a receiver must lie in front of the shooter.
  if ((e.surface == s.surface && flat_[s.surface]) || !(e.area > 0.0) || !(s.area > 0.0)) return 0.0;
  if (!(glm::dot(s.normal, e.centroid - s.centroid) > 1e-9 * geo_.diagonal)) return 0.0;
  if (s.umbra.size() > 0) {
    // The shadow rays start at the element's points pushed off it by Embree's offset.
    dvec3 points[4];
    const double off = embree_->offset();
    for (uint32_t k = 0; k < e.vertexCount; ++k) points[k] = geo_.vertices[e.vertex[k]] + off * e.normal;
    if (s.umbra.hides(std::span<const dvec3>(points, e.vertexCount))) {
      culled_.fetch_add(1, std::memory_order_relaxed);
      return 0.0;
    }
  }
  thread_local std::vector<dvec3> clipped;
  double F0 = 0.0;
  if (s.lit.empty()) {
    clipToHemisphere(e.centroid, e.normal, std::span<const dvec3>(s.corner, s.cornerCount), clipped);
    F0 = lambertSum(e.normal, clipped);
  } else if (inFront(e, s.corner, s.cornerCount)) {  // the union of the lit pieces: Lambert's sum over its contour
    F0 = contourSum(e.centroid, e.normal, s.contour);
  } else {  // the union of the lit pieces, clipped
    F0 = pointToContourFactor(e.centroid, e.normal, s.contour);
    // The fallback ray below aims at the part of the patch in view.
    clipToHemisphere(e.centroid, e.normal, std::span<const dvec3>(s.corner, s.cornerCount), clipped);
  }
  if (!(F0 > 0.0)) return 0.0;

  // Visibility: shadow rays between stratified jittered points of the receiver element and of
  // the shooter (cell k of the shooter paired with a shuffled cell of the receiver), each
  // weighted by the form-factor kernel cos_j cos_i / r^2 times its cells' areas. The ratio
  // sum(w V) / sum(w) estimates int int V K / int int K: the factor by which occlusion scales
  // F0, averaged over the receiver (so an element half under a block gets half) and weighted
  // right in the near field, where K varies across the shooter.
  const size_t N = cells_.size();
  Rng rng{mix(s.seed ^ mix(uint64_t(j) + 0x51ED270B2A1F4E3Dull))};
  std::vector<uint32_t>& perm = scratchPerm();
  perm.resize(N);
  for (size_t k = 0; k < N; ++k) perm[k] = uint32_t(k);
  for (size_t k = N; k > 1; --k) std::swap(perm[k - 1], perm[size_t(rng.next() * double(k))]);
  const double off = embree_->offset();
  dvec3 rv[4];
  for (uint32_t k = 0; k < e.vertexCount; ++k) rv[k] = geo_.vertices[e.vertex[k]];
  rays.clear();
  weight.clear();
  double total = 0.0, visible = 0.0;
  for (size_t k = 0; k < N; ++k) {
    const Cell &cs = cells_[k], &cr = cells_[perm[k]];
    double js = 0.0, jr = 0.0;
    dvec3 y = shooterPoint(s, cs.u + cs.du * rng.next(), cs.v + cs.dv * rng.next(), js);
    dvec3 x = pointOn(rv, e.vertexCount, cr.u + cr.du * rng.next(), cr.v + cr.dv * rng.next(), jr);
    dvec3 w = y - x;
    double r2 = glm::dot(w, w), cj = glm::dot(e.normal, w), ci = -glm::dot(s.normal, w);
    if (!(cj > 0.0 && ci > 0.0 && r2 > 0.0)) continue;
    double kw = cs.area * js * cr.area * jr * cj * ci / (r2 * r2);
    total += kw;
    dvec3 origin = x + off * e.normal, d = y - origin;
    double len = glm::length(d);
    if (!(len > 2.0 * off)) {  // the points touch: nothing fits between
      visible += kw;
      continue;
    }
    rays.push_back({origin, d / len, len - off});
    weight.push_back(kw);
  }
  if (!(total > 0.0)) {
    // No sample fell in the visible part of the shooter (a sliver above the horizon): one ray
    // to the middle of that part.
    dvec3 mid(0.0);
    for (const dvec3& r : clipped) mid += r;
    mid = e.centroid + mid / double(clipped.size());
    const dvec3 origin = e.centroid + off * e.normal, d = mid - origin;
    double len = glm::length(d);
    if (!(len > 2.0 * off)) return F0 * e.area / s.area;
    rays.push_back({origin, d / len, len - off});
    weight.push_back(1.0);
    total = 1.0;
  }
  if (!opt_.occlusion) {
    for (double w : weight) visible += w;
  } else if (!rays.empty()) {
    blocked.resize(rays.size());
    embree_->occluded(rays, blocked, opt_.batching);
    for (size_t k = 0; k < rays.size(); ++k)
      if (!blocked[k]) visible += weight[k];
  }
  return F0 * (visible / total) * e.area / s.area;
}

namespace {
constexpr size_t kChunk = 256;  // receivers per task
}

namespace {
// The near receivers' weights one task found: receiver ids (or indices) ascending, weights
// shooterElements each.
struct TaskNear {
  std::vector<uint32_t> at;
  std::vector<float> weight;
};
}  // namespace

void RaycastSource::computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) {
  const double t0 = now();
  const size_t N = geo_.elements.size(), chunks = (N + kChunk - 1) / kChunk;
  std::vector<Shooter> prepared;
  for (const ShooterRequest& r : shooters) prepared.push_back(prepare(r));
  std::vector<std::vector<float>> dense(shooters.size(), std::vector<float>(N, 0.0f));
  std::vector<TaskNear> near(shooters.size() * chunks);
  parallelFor(shooters.size() * chunks, [&](size_t task) {
    const size_t s = task / chunks, begin = (task % chunks) * kChunk, end = std::min(N, begin + kChunk);
    std::vector<WorldRay> rays;
    std::vector<double> weight;
    std::vector<uint8_t> blocked;
    std::vector<float> w;
    for (size_t j = begin; j < end; ++j) {
      bool isNear = false;
      dense[s][j] = float(factorNear(prepared[s], uint32_t(j), rays, weight, blocked, w, isNear));
      if (isNear && dense[s][j] > 0.0f) {
        near[task].at.push_back(uint32_t(j));
        near[task].weight.insert(near[task].weight.end(), w.begin(), w.end());
      }
    }
  }, threads_);
  for (size_t s = 0; s < shooters.size(); ++s) {
    SparseRow& row = rows[s];
    row.element.clear();
    row.factor.clear();
    row.nearAt.clear();
    row.nearWeight.clear();
    row.shooterGroup.clear();
    for (size_t j = 0; j < N; ++j)
      if (dense[s][j] > 0.0f) {
        row.element.push_back(uint32_t(j));
        row.factor.push_back(dense[s][j]);
      }
    // Near entries: the tasks of shooter s cover ascending ranges of j.
    row.shooterElements = prepared[s].groups;
    if (!prepared[s].groupPolygon.empty()) row.shooterGroup = prepared[s].groupOf;
    for (size_t c = 0, k = 0; c < chunks; ++c) {
      const TaskNear& t = near[s * chunks + c];
      for (size_t n = 0; n < t.at.size(); ++n) {
        while (row.element[k] != t.at[n]) ++k;
        row.nearAt.push_back(uint32_t(k));
      }
      row.nearWeight.insert(row.nearWeight.end(), t.weight.begin(), t.weight.end());
    }
    if (row.nearAt.empty()) row.shooterElements = 0, row.shooterGroup.clear();
  }
  rows_ += shooters.size();
  seconds_ += now() - t0;
}

void RaycastSource::factors(std::span<const ShooterRequest> shooters, std::span<const std::vector<uint32_t>> receivers,
                            std::span<std::vector<float>> out, std::span<NearWeights> weights) {
  const double t0 = now();
  std::vector<Shooter> prepared;
  std::vector<std::pair<size_t, size_t>> tasks;  // (shooter, first receiver)
  for (size_t s = 0; s < shooters.size(); ++s) {
    prepared.push_back(prepare(shooters[s]));
    out[s].assign(receivers[s].size(), 0.0f);
    for (size_t b = 0; b < receivers[s].size(); b += kChunk) tasks.emplace_back(s, b);
  }
  std::vector<TaskNear> near(tasks.size());
  parallelFor(tasks.size(), [&](size_t task) {
    auto [s, begin] = tasks[task];
    const size_t end = std::min(receivers[s].size(), begin + kChunk);
    std::vector<WorldRay> rays;
    std::vector<double> weight;
    std::vector<uint8_t> blocked;
    std::vector<float> w;
    for (size_t k = begin; k < end; ++k) {
      bool isNear = false;
      out[s][k] = float(factorNear(prepared[s], receivers[s][k], rays, weight, blocked, w, isNear));
      if (isNear && out[s][k] > 0.0f && !weights.empty()) {
        near[task].at.push_back(uint32_t(k));
        near[task].weight.insert(near[task].weight.end(), w.begin(), w.end());
      }
    }
  }, threads_);
  if (!weights.empty()) {
    for (size_t s = 0; s < shooters.size(); ++s)
      weights[s] = NearWeights{{}, {}, prepared[s].groups,
                               prepared[s].groupPolygon.empty() ? std::vector<uint8_t>{} : prepared[s].groupOf};
    for (size_t t = 0; t < tasks.size(); ++t) {  // in order: each shooter's receivers ascending
      NearWeights& nw = weights[tasks[t].first];
      nw.at.insert(nw.at.end(), near[t].at.begin(), near[t].at.end());
      nw.weight.insert(nw.weight.end(), near[t].weight.begin(), near[t].weight.end());
    }
  }
  seconds_ += now() - t0;
}

}  // namespace rad
