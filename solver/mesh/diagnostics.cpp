#include "mesh/diagnostics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <string>
#include <unistd.h>

#include <glm/geometric.hpp>

#include "base/error.h"
#include "mesh/geometry.h"

namespace rad {

namespace {

using glm::dvec3;

std::string g4(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

std::string bytesText(double b) {
  const char* unit[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (b >= 1024.0 && u < 6) b /= 1024.0, ++u;
  return g4(b) + " " + unit[u];
}

struct PolygonInfo {
  dvec3 normal{0.0};  // unit Newell normal
  dvec3 center{0.0};
  double offset = 0.0;  // dot(normal, center)
  double area = 0.0;
  dvec3 lo{0.0}, hi{0.0};
  double diameter = 0.0;
};

PolygonInfo info(const std::vector<dvec3>& p) {
  PolygonInfo s;
  for (const dvec3& v : p) s.center += v / double(p.size());
  dvec3 newell(0.0);
  for (size_t i = 0; i < p.size(); ++i) newell += glm::cross(p[i] - s.center, p[(i + 1) % p.size()] - s.center);
  s.area = 0.5 * glm::length(newell);
  s.normal = s.area > 0.0 ? newell / (2.0 * s.area) : dvec3(0.0);
  s.offset = glm::dot(s.normal, s.center);
  s.lo = s.hi = p[0];
  for (const dvec3& v : p) s.lo = glm::min(s.lo, v), s.hi = glm::max(s.hi, v);
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size(); ++j) s.diameter = std::max(s.diameter, glm::distance(p[i], p[j]));
  return s;
}

// Area of the intersection of two convex polygons in the plane with normal n (both counter-
// clockwise about n): project to the two axes other than n's largest, clip (Sutherland-Hodgman).
double overlapArea(const std::vector<dvec3>& a, const std::vector<dvec3>& b, const dvec3& n) {
  int drop = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(n[k]) > std::abs(n[drop])) drop = k;
  const int u = (drop + 1) % 3, v = (drop + 2) % 3;
  const double sign = n[drop] > 0 ? 1.0 : -1.0;  // keeps the projection counter-clockwise
  using P = std::pair<double, double>;
  auto project = [&](const std::vector<dvec3>& poly) {
    std::vector<P> out;
    for (const dvec3& p : poly) out.push_back({p[u], sign * p[v]});
    return out;
  };
  std::vector<P> subject = project(a), clip = project(b);
  auto cross = [](const P& o, const P& x, const P& y) {
    return (x.first - o.first) * (y.second - o.second) - (x.second - o.second) * (y.first - o.first);
  };
  for (size_t e = 0; e < clip.size() && !subject.empty(); ++e) {
    const P &c0 = clip[e], &c1 = clip[(e + 1) % clip.size()];
    std::vector<P> kept;
    for (size_t i = 0; i < subject.size(); ++i) {
      const P &s0 = subject[i], &s1 = subject[(i + 1) % subject.size()];
      double d0 = cross(c0, c1, s0), d1 = cross(c0, c1, s1);
      if (d0 >= 0) kept.push_back(s0);
      if ((d0 >= 0) != (d1 >= 0)) {
        double t = d0 / (d0 - d1);
        kept.push_back({s0.first + t * (s1.first - s0.first), s0.second + t * (s1.second - s0.second)});
      }
    }
    subject.swap(kept);
  }
  double twice = 0.0;
  for (size_t i = 0; i < subject.size(); ++i) {
    const P &p = subject[i], &q = subject[(i + 1) % subject.size()];
    twice += p.first * q.second - q.first * p.second;
  }
  // Projected area over |n[drop]| is the area in the plane.
  return std::abs(twice) * 0.5 / std::max(std::abs(n[drop]), 1e-300);
}

bool sameVertices(const std::vector<dvec3>& a, const std::vector<dvec3>& b, double tol) {
  if (a.size() != b.size()) return false;
  for (size_t shift = 0; shift < a.size(); ++shift) {
    bool all = true;
    for (size_t i = 0; i < a.size() && all; ++i) all = glm::distance(a[i], b[(i + shift) % b.size()]) <= tol;
    if (all) return true;
  }
  return false;
}

// One kind of warning, with at most `limit` lines and a count of the rest.
struct Reporter {
  std::vector<std::string>& out;
  size_t limit;
  size_t count = 0;
  std::string more;  // "more duplicate surfaces"
  void add(const std::string& line) {
    if (count++ < limit) out.push_back(line);
  }
  void finish(const std::string& file) {
    if (count > limit) out.push_back(file + ": ... and " + std::to_string(count - limit) + " " + more);
  }
};

// A planar convex piece of the scene: a polygon surface, or one facet of a mesh or primitive.
struct Piece {
  uint32_t surface = 0;
  int64_t facet = -1;  // -1: the surface's own polygon
  const std::vector<dvec3>* polygon = nullptr;
};

std::vector<Piece> piecesOf(const Scene& scene) {
  std::vector<Piece> out;
  for (uint32_t i = 0; i < scene.surfaces.size(); ++i) {
    const Surface& s = scene.surfaces[i];
    if (s.polygon.size() >= 3) out.push_back({i, -1, &s.polygon});
    for (size_t f = 0; f < s.facets.size(); ++f)
      if (s.facets[f].polygon.size() >= 3) out.push_back({i, int64_t(f), &s.facets[f].polygon});
  }
  return out;
}

// The scene's pieces with their measurements and how warnings name them.
struct Pieces {
  const Scene& scene;
  std::vector<Piece> pieces;
  std::vector<PolygonInfo> s;
  dvec3 lo{std::numeric_limits<double>::max()}, hi{-std::numeric_limits<double>::max()};
  double diag = 0.0;

  explicit Pieces(const Scene& sc) : scene(sc), pieces(piecesOf(sc)), s(pieces.size()) {
    for (size_t i = 0; i < pieces.size(); ++i) {
      s[i] = info(*pieces[i].polygon);
      lo = glm::min(lo, s[i].lo);
      hi = glm::max(hi, s[i].hi);
    }
    diag = glm::length(hi - lo);
  }
  size_t size() const { return pieces.size(); }
  // "surface 'floor'", "facet 12 of surface 'bunny'"; the path is the surface's.
  std::string what(size_t i) const {
    const Surface& surface = scene.surfaces[pieces[i].surface];
    return (pieces[i].facet >= 0 ? "facet " + std::to_string(pieces[i].facet) + " of surface '" : "surface '") +
           surface.name + "'";
  }
  std::string path(size_t i) const { return scene.surfaces[pieces[i].surface].jsonPath; }
  std::string where(size_t i) const { return path(i) + " (" + what(i) + ")"; }
};

// Slivers: elements too thin to cover hemicube pixels stably. Quads mesh into a bilinear
// grid of cells (thin only if the cells are); other polygons into a fan of triangles, each
// cut barycentrically into copies of itself, so a thin fan triangle gives thin elements and
// a collinear one (allowed: collinear vertices along an edge) gives zero-area elements.
void sliverWarnings(const Pieces& ps, std::vector<std::string>& out, size_t limit) {
  const Scene& scene = ps.scene;
  Reporter slivers{out, limit, 0, "more sliver surfaces"};
  for (size_t i = 0; i < ps.size(); ++i) {
    const auto& p = *ps.pieces[i].polygon;
    const std::string name = ps.what(i);
    if (p.size() == 4) {
      double lu = std::max(glm::length(p[1] - p[0]), glm::length(p[2] - p[3]));
      double lv = std::max(glm::length(p[3] - p[0]), glm::length(p[2] - p[1]));
      double es = scene.solver.element_size;
      double cu = lu / std::max(1.0, std::ceil(lu / es - 1e-9)), cv = lv / std::max(1.0, std::ceil(lv / es - 1e-9));
      double aspect = std::min(cu, cv) / std::max(cu, cv);
      if (aspect < 1e-3)
        slivers.add(locate(scene.file, ps.path(i),
                           name + " meshes into sliver elements about " + g4(cu) + " x " + g4(cv) +
                               " (aspect " + g4(aspect) + "); they cover few hemicube pixels and receive a noisy "
                               "share of light"));
      continue;
    }
    double worst = 1.0;
    size_t at = 1;
    for (size_t k = 1; k + 1 < p.size(); ++k) {
      double longest = std::max({glm::distance(p[0], p[k]), glm::distance(p[k], p[k + 1]), glm::distance(p[k + 1], p[0])});
      double ratio = 0.5 * glm::length(glm::cross(p[k] - p[0], p[k + 1] - p[0])) / (longest * longest);
      if (ratio < worst) worst = ratio, at = k;
    }
    std::string tri = "fan triangle (0, " + std::to_string(at) + ", " + std::to_string(at + 1) + ")";
    if (worst < 1e-12)
      slivers.add(locate(scene.file, ps.path(i),
                         name + ": its " + tri + " has zero area (its vertices are collinear); its "
                             "elements there have zero area: they receive and shoot nothing and keep their emission"));
    else if (worst < 1e-3)
      slivers.add(locate(scene.file, ps.path(i),
                         name + ": its " + tri + " is a sliver (area over longest edge squared " +
                             g4(worst) + ", below 1e-3); its elements are as thin, cover few hemicube pixels and "
                             "receive a noisy share of light"));
  }
  slivers.finish(scene.file);
}

// Candidate pairs (a < b, sorted) of pieces facing the same way with overlapping boxes, in
// (nearly) one plane. Sorted by a coarse normal cell, then by plane offset; within a run of
// (nearly) one plane, swept along the largest in-plane axis, so a planar mesh of k triangles
// costs about k^1.5 box tests, not k^2.
std::vector<std::pair<size_t, size_t>> samePlanePairs(const Pieces& ps, double planeTol) {
  const std::vector<PolygonInfo>& s = ps.s;
  const size_t n = ps.size();
  auto cell = [](const dvec3& nrm) {
    return std::array<long, 3>{std::lround(nrm.x * 1e3), std::lround(nrm.y * 1e3), std::lround(nrm.z * 1e3)};
  };
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t(0));
  std::vector<std::array<long, 3>> cells(n);
  for (size_t i = 0; i < n; ++i) cells[i] = cell(s[i].normal);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (cells[a] != cells[b]) return cells[a] < cells[b];
    return s[a].offset < s[b].offset;
  });
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t begin = 0; begin < n;) {
    size_t end = begin + 1;
    while (end < n && cells[order[end]] == cells[order[begin]] &&
           s[order[end]].offset - s[order[end - 1]].offset <= planeTol)
      ++end;
    if (end - begin > 1) {
      std::vector<size_t> run(order.begin() + begin, order.begin() + end);
      const dvec3& nrm = s[run[0]].normal;
      int axis = std::abs(nrm.x) < std::abs(nrm.y) ? (std::abs(nrm.x) < std::abs(nrm.z) ? 0 : 2)
                                                     : (std::abs(nrm.y) < std::abs(nrm.z) ? 1 : 2);
      std::sort(run.begin(), run.end(), [&](size_t a, size_t b) {
        return s[a].lo[axis] != s[b].lo[axis] ? s[a].lo[axis] < s[b].lo[axis] : a < b;
      });
      for (size_t x = 0; x < run.size(); ++x)
        for (size_t y = x + 1; y < run.size() && s[run[y]].lo[axis] <= s[run[x]].hi[axis]; ++y) {
          size_t a = std::min(run[x], run[y]), b = std::max(run[x], run[y]);
          bool boxes = true;
          for (int k = 0; k < 3; ++k) boxes = boxes && s[a].lo[k] <= s[b].hi[k] && s[b].lo[k] <= s[a].hi[k];
          if (boxes && glm::dot(s[a].normal, s[b].normal) > 1.0 - 1e-9) pairs.push_back({a, b});
        }
    }
    begin = end;
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

// Duplicates and coplanar overlaps, facing the same way. Back-to-back polygons in one plane
// are a two-sided wall and fine.
void overlapWarnings(const Pieces& ps, std::vector<std::string>& out, size_t limit) {
  const Scene& scene = ps.scene;
  const std::vector<PolygonInfo>& s = ps.s;
  Reporter duplicates{out, limit, 0, "more duplicate surfaces"};
  Reporter overlaps{out, limit, 0, "more coplanar overlapping surfaces"};
  const double planeTol = 1e-6 * ps.diag;
  std::vector<bool> duplicated(ps.size(), false);  // each piece is reported as a duplicate once
  for (auto [a, b] : samePlanePairs(ps, planeTol)) {
    if (duplicated[b]) continue;
    const auto &pa = *ps.pieces[a].polygon, &pb = *ps.pieces[b].polygon;
    bool coplanar = true;
    for (const dvec3& v : pb) coplanar = coplanar && std::abs(glm::dot(s[a].normal, v - s[a].center)) <= planeTol;
    if (!coplanar) continue;
    if (sameVertices(pa, pb, planeTol)) {
      duplicated[b] = true;
      duplicates.add(locate(scene.file, ps.path(b),
                            ps.what(b) + " duplicates " + ps.where(a) +
                                ": the same polygon facing the same way. Where they coincide each hemicube pixel "
                                "shows one of the two (a depth tie: mostly the one listed first, the same in every "
                                "run), so they split the light they receive arbitrarily. Remove one of them"));
      continue;
    }
    double overlap = overlapArea(pa, pb, s[a].normal);
    double smaller = std::min(s[a].area, s[b].area);
    if (overlap > 1e-4 * smaller)
      overlaps.add(locate(scene.file, ps.path(b),
                          ps.what(b) + " overlaps " + ps.where(a) +
                              " in the same plane, facing the same way (overlap " + g4(overlap) + ", " +
                              g4(100.0 * overlap / smaller) + "% of the smaller): they z-fight, each hemicube "
                              "pixel of the overlap shows one of them (the same one in every run)"));
  }
  duplicates.finish(scene.file);
  overlaps.finish(scene.file);
}

// Names: surfaces.csv has one row per name. Consecutive surfaces of one name are one object
// on purpose (the Cornell box's blocks: five faces, one row); a name that comes back after
// other surfaces is most likely a copy-paste slip, merged silently into the earlier row.
void nameWarnings(const Scene& scene, std::vector<std::string>& out, size_t limit) {
  Reporter names{out, limit, 0, "more surfaces that reuse a name"};
  std::map<std::string, size_t> lastOfName;
  for (size_t i = 0; i < scene.surfaces.size(); ++i) {
    auto [it, fresh] = lastOfName.try_emplace(scene.surfaces[i].name, i);
    if (!fresh && it->second + 1 != i)
      names.add(locate(scene.file, scene.surfaces[i].jsonPath + "/name",
                       "surface name '" + scene.surfaces[i].name + "' is also the name of " +
                           scene.surfaces[it->second].jsonPath +
                           ", not next to it: surfaces.csv and baked.glb merge them into one row and node (list "
                           "the surfaces of one object together, or give each its own name)"));
    it->second = i;
  }
  names.finish(scene.file);
}

void unusedMaterialWarnings(const Scene& scene, std::vector<std::string>& out) {
  std::vector<bool> used(scene.materials.size(), false);
  for (const Surface& surface : scene.surfaces) {
    if (surface.material < used.size()) used[surface.material] = true;
    for (const Facet& f : surface.facets)
      if (f.material < used.size()) used[f.material] = true;
  }
  for (size_t m = 0; m < used.size(); ++m)
    if (!used[m])
      out.push_back(locate(scene.file, "/materials/" + scene.materials[m].name,
                           "material '" + scene.materials[m].name + "' is used by no surface"));
}

// Float vertices: the device sees coordinates as 32-bit floats (about 7 digits). A scene far
// from the origin compared with its size loses its shape.
void farFromOriginWarning(const Pieces& ps, std::vector<std::string>& out) {
  const double diag = ps.diag;
  double maxAbs = 0.0;
  for (int k = 0; k < 3; ++k) maxAbs = std::max({maxAbs, std::abs(ps.lo[k]), std::abs(ps.hi[k])});
  if (diag > 0 && maxAbs > 1e4 * diag)
    out.push_back(locate(ps.scene.file, "/surfaces",
                         "the scene lies " + g4(maxAbs) + " from the origin but is only " + g4(diag) +
                             " across: float vertex coordinates resolve only about " + g4(maxAbs * 6e-8 / diag) +
                             " of its size; move it near the origin"));
}

// The nearest hit of a ray on a convex polygon (fanned into triangles, Moller-Trumbore, both
// sides): the distance, or infinity.
double hitPolygon(const dvec3& o, const dvec3& d, const std::vector<dvec3>& poly) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 1; k + 1 < poly.size(); ++k) {
    const dvec3 e1 = poly[k] - poly[0], e2 = poly[k + 1] - poly[0], pv = glm::cross(d, e2);
    const double det = glm::dot(e1, pv);
    if (det == 0.0) continue;
    const dvec3 tv = o - poly[0];
    const double u = glm::dot(tv, pv) / det;
    if (u < 0.0 || u > 1.0) continue;
    const dvec3 qv = glm::cross(tv, e1);
    const double v = glm::dot(d, qv) / det, t = glm::dot(e2, qv) / det;
    if (v < 0.0 || u + v > 1.0 || t <= 0.0) continue;
    best = std::min(best, t);
  }
  return best;
}

// A camera that sees surfaces only from behind (outside a closed room) shows nothing a bake
// lights: polygons are one-sided. Rays through a grid of the image, nearest hits only.
void cameraWarning(const Pieces& ps, std::vector<std::string>& out) {
  const Scene& scene = ps.scene;
  if (!scene.camera) return;
  const Camera& c = *scene.camera;
  const dvec3 forward = glm::normalize(c.look_at - c.position), right = glm::normalize(glm::cross(forward, c.up));
  const dvec3 up = glm::cross(right, forward);
  const double h = std::tan(c.fov_y_deg * M_PI / 360.0), w = h * double(c.width) / double(c.height);
  // About 2e7 ray-triangle tests at most: 24 x 24 rays, fewer for a huge mesh.
  const int n = std::clamp(int(std::sqrt(2e7 / double(std::max<size_t>(ps.size(), 1)))), 8, 24);
  int front = 0, back = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const dvec3 d = forward + (2.0 * (i + 0.5) / n - 1.0) * w * right + (1.0 - 2.0 * (j + 0.5) / n) * h * up;
      double nearest = std::numeric_limits<double>::infinity();
      bool facing = false;
      for (size_t k = 0; k < ps.size(); ++k) {
        const std::vector<dvec3>& poly = *ps.pieces[k].polygon;
        const double t = hitPolygon(c.position, d, poly);
        if (!(t < nearest)) continue;
        nearest = t;
        facing = scene.surfaces[ps.pieces[k].surface].twoSided ||
                 glm::dot(glm::cross(poly[1] - poly[0], poly[2] - poly[0]), d) < 0.0;
      }
      if (nearest < std::numeric_limits<double>::infinity()) ++(facing ? front : back);
    }
  if (back > 0 && front == 0)
    out.push_back(locate(scene.file, "/camera",
                         "the camera sees only back faces (" + std::to_string(back) + " of " + std::to_string(n * n) +
                             " rays through its image hit the back of a surface, none a front): it is outside the "
                             "scene's surfaces, which are one-sided (the front is where the vertices run "
                             "counter-clockwise), so its images show no light; move it inside"));
}

}  // namespace

std::vector<std::string> sceneWarnings(const Scene& scene, size_t limit) {
  std::vector<std::string> out;
  const Pieces ps(scene);
  if (ps.size() == 0) return out;
  sliverWarnings(ps, out, limit);
  overlapWarnings(ps, out, limit);
  nameWarnings(scene, out, limit);
  unusedMaterialWarnings(scene, out);
  farFromOriginWarning(ps, out);
  cameraWarning(ps, out);
  return out;
}

void checkRepresentable(const Scene& scene) {
  for (const Material& m : scene.materials)
    for (int c = 0; c < 3; ++c)
      if (!(m.emission[c] <= kMaxEmission)) {
        std::string key;
        for (char ch : m.name) key += ch == '~' ? std::string("~0") : ch == '/' ? std::string("~1") : std::string(1, ch);
        throw InputError(locate(scene.file, "/materials/" + key + "/emission/" + std::to_string(c),
                                "expected an emission of at most " + g4(kMaxEmission) +
                                    " W/m^2: the outputs hold radiance as 32-bit floats (at most 3.4e38) and "
                                    "interreflection and area sums multiply it; got " + g4(m.emission[c])));
      }
  dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const Piece& piece : piecesOf(scene))
    for (size_t k = 0; k < piece.polygon->size(); ++k) {
      const dvec3& v = (*piece.polygon)[k];
      for (int c = 0; c < 3; ++c)
        if (!(std::abs(v[c]) <= 1e30)) {
          const Surface& surface = scene.surfaces[piece.surface];
          std::string at = piece.facet < 0 ? surface.jsonPath + "/polygon/" + std::to_string(k) + "/" + std::to_string(c)
                                           : surface.jsonPath;
          std::string which = piece.facet < 0 ? "" : " (facet " + std::to_string(piece.facet) + ")";
          throw InputError(locate(scene.file, at,
                                  "expected a coordinate within +-1e30 (the device holds vertices as 32-bit "
                                  "floats), got " + g4(v[c]) + which));
        }
      lo = glm::min(lo, v);
      hi = glm::max(hi, v);
    }
  const double diag = glm::length(hi - lo);
  if (!(diag >= 1e-15))
    throw InputError(locate(scene.file, "/surfaces",
                            "the scene is " + g4(diag) + " across: too small for float depth and hemicube offsets "
                            "(at least 1e-15); scale it up"));
}

uint64_t maxElements(const MemoryLimits& l) {
  uint64_t m = kMaxElementIds;
  if (l.hostBytes) m = std::min(m, l.hostBytes / kHostBytesPerElement);
  if (l.deviceBytes) m = std::min(m, l.deviceBytes / kDeviceBytesPerElement);
  if (l.deviceBufferRange) m = std::min(m, l.deviceBufferRange / sizeof(uint64_t));
  return m;
}

double estimateElementCount(const Scene& scene) {
  double total = 0.0;
  for (const Surface& surface : scene.surfaces)
    total += estimateElements(surface, scene.solver.patch_size, scene.solver.element_size);
  return total;
}

// A patch is an element as large as a patch: the same planning, one element per patch.
double estimatePatches(const Surface& surface, double ps) { return estimateElements(surface, ps, ps); }

namespace {

std::string countText(double c) {
  return c < 1e15 ? std::to_string(uint64_t(c)) : std::isfinite(c) ? g4(c) : "more than 1e308";
}

// "; the most: surface 'x' /surfaces/3 with 123": where to look first.
template <class Count>
std::string largestSurface(const Scene& scene, Count count) {
  double best = -1.0;
  size_t at = 0;
  for (size_t i = 0; i < scene.surfaces.size(); ++i)
    if (double c = count(scene.surfaces[i]); c > best) best = c, at = i;
  if (scene.surfaces.size() < 2) return "";
  return " (the most: surface '" + scene.surfaces[at].name + "' " + scene.surfaces[at].jsonPath + " with " +
         countText(best) + ")";
}

}  // namespace

void checkPatchBudget(const Scene& scene) {
  double total = 0.0;
  for (const Surface& surface : scene.surfaces) total += estimatePatches(surface, scene.solver.patch_size);
  if (total <= double(kMaxPatches)) return;
  const char* knob = scene.patchSizeGiven ? "/solver/patch_size" : "/solver";
  throw InputError(locate(scene.file, knob,
                          "patch size " + g4(scene.solver.patch_size) + " would make " + countText(total) +
                              " patches" +
                              largestSurface(scene, [&](const Surface& s) {
                                return estimatePatches(s, scene.solver.patch_size);
                              }) +
                              ", more than the " + std::to_string(kMaxPatches) +
                              " a bake allows (each shot searches every patch); use a larger patch_size or "
                              "fewer, larger faces"));
}

void checkElementBudget(const Scene& scene, double elements, const MemoryLimits& l) {
  checkPatchBudget(scene);
  const uint64_t limit = maxElements(l);
  if (elements <= double(limit)) return;
  std::string count = elements < 1e15 ? std::to_string(uint64_t(elements))
                      : std::isfinite(elements) ? g4(elements) : "more than 1e308";
  std::string why;
  if (elements > double(kMaxElementIds))
    why = "more than the " + std::to_string(kMaxElementIds) + " that 32-bit element ids and the mesher's counts allow";
  else if (l.hostBytes && elements > double(l.hostBytes / kHostBytesPerElement))
    why = "needing about " + bytesText(elements * kHostBytesPerElement) + " of host memory (" +
          std::to_string(kHostBytesPerElement) + " bytes each), more than the " + bytesText(double(l.hostBytes)) +
          " available";
  else if (l.deviceBufferRange && elements > double(l.deviceBufferRange / sizeof(uint64_t)))
    why = "but one form-factor row of that many elements (" + bytesText(elements * 8) +
          ") exceeds the device's largest storage buffer (" + bytesText(double(l.deviceBufferRange)) + ")";
  else
    why = "needing about " + bytesText(elements * kDeviceBytesPerElement) + " of device memory (" +
          std::to_string(kDeviceBytesPerElement) + " bytes each), more than its " + bytesText(double(l.deviceBytes)) +
          " heap";
  const char* knob = scene.elementSizeGiven ? "/solver/element_size" : "/solver";
  throw InputError(locate(scene.file, knob,
                          "element size " + g4(scene.solver.element_size) + " would make " + count + " elements" +
                              largestSurface(scene, [&](const Surface& s) {
                                return estimateElements(s, scene.solver.patch_size, scene.solver.element_size);
                              }) +
                              ", " + why + "; use a larger element_size"));
}

uint64_t minimumHemicubeDeviceBytes(uint32_t R, double elements) {
  return uint64_t(5.0 * double(R) * R * 8 + elements * double(kDeviceBytesPerElement));
}

void checkHemicubeMinimum(const Scene& scene, double elements, uint64_t heap) {
  const uint32_t R = uint32_t(scene.solver.hemicube_resolution);
  const double images = 5.0 * double(R) * R * 8;
  if (heap == 0 || double(minimumHemicubeDeviceBytes(R, elements)) <= double(heap)) return;
  throw InputError(locate(scene.file, "/solver/hemicube_resolution",
                          "one shooter's item and depth images at R = " + std::to_string(R) + " (" +
                              bytesText(images) + ") and the buffers of " + g4(elements) + " elements (" +
                              bytesText(elements * kDeviceBytesPerElement) +
                              ") need more than the device's largest memory heap (" + bytesText(double(heap)) +
                              "); use a smaller hemicube_resolution or a larger element_size"));
}

uint64_t availableHostMemory() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  uint64_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024;
  long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
  return pages > 0 && size > 0 ? uint64_t(pages) * uint64_t(size) : 0;
}

}  // namespace rad
