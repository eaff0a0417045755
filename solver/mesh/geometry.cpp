#include "mesh/geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include <glm/geometric.hpp>

#include "base/error.h"
#include "base/stop.h"
#include "base/union_find.h"
#include "scene/shapes.h"

namespace rad {

namespace {

using glm::dvec3;

// How a polygon is cut: quads as a bilinear grid, other polygons as a fan of triangles, each
// cut into a barycentric grid. `patches` cells per side at the patch level, `perPatch` element
// cells per patch cell per side.
struct Plan {
  bool quad = false;
  int patchesU = 1, patchesV = 1;  // quad: patch grid; triangle: patchesU only
  int perPatchU = 1, perPatchV = 1;
};

// Saturates instead of overflowing: absurd counts are refused later by the element limit.
int cells(double length, double size) {
  double c = std::ceil(length / size - 1e-9);
  return !(c >= 1) ? 1 : c > 2e9 ? 2000000000 : int(c);
}

Plan plan(const std::vector<dvec3>& p, double patchSize, double elementSize) {
  Plan pl;
  if (p.size() == 4) {
    pl.quad = true;
    double lu = std::max(glm::length(p[1] - p[0]), glm::length(p[2] - p[3]));
    double lv = std::max(glm::length(p[3] - p[0]), glm::length(p[2] - p[1]));
    pl.patchesU = cells(lu, patchSize);
    pl.patchesV = cells(lv, patchSize);
    pl.perPatchU = cells(lu / pl.patchesU, elementSize);
    pl.perPatchV = cells(lv / pl.patchesV, elementSize);
  } else {
    // One subdivision count for every triangle of the fan, so their shared edges get the same
    // vertices (no T-vertices inside a polygon).
    double longest = 0.0;
    for (size_t i = 1; i + 1 < p.size(); ++i)
      longest = std::max({longest, glm::length(p[i] - p[0]), glm::length(p[i + 1] - p[i]),
                          glm::length(p[i + 1] - p[0])});
    pl.patchesU = pl.patchesV = cells(longest, patchSize);
    pl.perPatchU = pl.perPatchV = cells(longest / pl.patchesU, elementSize);
  }
  return pl;
}

MeshCounts counts(const Plan& pl, size_t polygonSize) {
  // In double, saturated: products of saturated cell counts must not wrap around.
  auto sat = [](double x) { return x >= 9e18 ? uint64_t(9e18) : uint64_t(x); };
  double patches, perPatch;
  if (pl.quad) {
    patches = double(pl.patchesU) * pl.patchesV;
    perPatch = double(pl.perPatchU) * pl.perPatchV;
  } else {
    patches = double(polygonSize - 2) * pl.patchesU * pl.patchesU;
    perPatch = double(pl.perPatchU) * pl.perPatchU;
  }
  return {sat(patches), sat(patches * perPatch)};
}

// A facet surface's grid point: a corner (by its smooth cluster), a point of an edge shared
// smoothly (edge, cells, step from its lower corner), of an edge of one facet only (piece,
// edge, step) or inside a piece (piece, i, j). The enumerators keep the order of the map.
enum class PointKind : uint32_t { Corner, SharedEdge, OwnEdge, Interior };
struct VertexKey {
  PointKind kind;
  uint32_t a, b, c;
  auto operator<=>(const VertexKey&) const = default;
};

struct Builder {
  Geometry& g;
  uint32_t surface = 0, material = 0;
  std::map<std::array<double, 3>, uint32_t> vertexIds;  // this surface's vertices by position
  std::map<VertexKey, uint32_t> keyedIds;               // or, for facet surfaces, by key

  template <class At>
  uint32_t keyed(const VertexKey& key, At at) {
    auto [it, inserted] = keyedIds.try_emplace(key, uint32_t(g.vertices.size()));
    if (inserted) {
      g.vertices.push_back(at());
      g.vertexSurface.push_back(surface);
    }
    return it->second;
  }

  uint32_t vertex(const dvec3& p) {
    auto [it, inserted] = vertexIds.try_emplace({p.x, p.y, p.z}, uint32_t(g.vertices.size()));
    if (inserted) {
      g.vertices.push_back(p);
      g.vertexSurface.push_back(surface);
    }
    return it->second;
  }

  // An element of 3 or 4 vertices (counter-clockwise), as 1 or 2 triangles.
  void element(uint32_t patch, std::initializer_list<uint32_t> ids) { element(patch, ids.begin(), uint32_t(ids.size())); }
  void element(uint32_t patch, const uint32_t* ids, uint32_t count) {
    Element e;
    e.surface = surface;
    e.patch = patch;
    e.material = material;
    e.vertexCount = count;
    std::copy(ids, ids + count, e.vertex);
    const uint32_t id = uint32_t(g.elements.size());
    dvec3 areaVec(0.0), centroid(0.0);
    for (uint32_t k = 1; k + 1 < e.vertexCount; ++k) {
      const dvec3 &a = g.vertices[e.vertex[0]], &b = g.vertices[e.vertex[k]], &c = g.vertices[e.vertex[k + 1]];
      dvec3 cr = glm::cross(b - a, c - a);
      double area = 0.5 * glm::length(cr);
      areaVec += 0.5 * cr;
      centroid += area * (a + b + c) / 3.0;
      e.area += area;
      g.triangles.insert(g.triangles.end(), {e.vertex[0], e.vertex[k], e.vertex[k + 1]});
      g.triangleElement.push_back(id);
    }
    double len = glm::length(areaVec);
    e.normal = len > 0.0 ? areaVec / len : dvec3(0.0);
    e.centroid = e.area > 0.0 ? centroid / e.area : g.vertices[e.vertex[0]];
    g.elements.push_back(e);
  }

  uint32_t beginPatch(std::initializer_list<dvec3> corners) { return beginPatch(corners.begin(), uint32_t(corners.size())); }
  uint32_t beginPatch(const dvec3* corners, uint32_t count) {
    Patch p;
    p.surface = surface;
    p.firstElement = uint32_t(g.elements.size());
    p.cornerCount = count;
    std::copy(corners, corners + count, p.corner);
    g.patches.push_back(p);
    return uint32_t(g.patches.size() - 1);
  }

  void endPatch(uint32_t id) {
    Patch& p = g.patches[id];
    p.elementCount = uint32_t(g.elements.size()) - p.firstElement;
    dvec3 n(0.0), c(0.0);
    for (uint32_t e = p.firstElement; e < p.firstElement + p.elementCount; ++e) {
      const Element& el = g.elements[e];
      p.area += el.area;
      c += el.area * el.centroid;
      n += el.area * el.normal;
    }
    p.centroid = p.area > 0.0 ? c / p.area : p.corner[0];
    double len = glm::length(n);
    p.normal = len > 0.0 ? n / len : dvec3(0.0);
  }

  // A quad's bilinear grid of (patchesU x perPatchU) x (patchesV x perPatchV) cells. at(i, j):
  // the grid point's position; id(i, j): its vertex.
  template <class At, class Id>
  void quadGrid(const Plan& pl, At at, Id idOf) {
    const int NU = pl.patchesU * pl.perPatchU, NV = pl.patchesV * pl.perPatchV;
    std::vector<uint32_t> ids(size_t(NU + 1) * (NV + 1));
    for (int j = 0; j <= NV; ++j)
      for (int i = 0; i <= NU; ++i) ids[size_t(j) * (NU + 1) + i] = idOf(i, j);
    auto id = [&](int i, int j) { return ids[size_t(j) * (NU + 1) + i]; };
    for (int pj = 0; pj < pl.patchesV; ++pj)
      for (int pi = 0; pi < pl.patchesU; ++pi) {
        int i0 = pi * pl.perPatchU, j0 = pj * pl.perPatchV, i1 = i0 + pl.perPatchU, j1 = j0 + pl.perPatchV;
        uint32_t patch = beginPatch({at(i0, j0), at(i1, j0), at(i1, j1), at(i0, j1)});
        for (int j = j0; j < j1; ++j)
          for (int i = i0; i < i1; ++i) element(patch, {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
        endPatch(patch);
      }
  }

  // A triangle's barycentric grid of N = patchesU x perPatchU cells per side: point (i, j) is
  // a + (i/N)(b - a) + (j/N)(c - a).
  template <class At, class Id>
  void triangleGrid(const Plan& pl, At at, Id id) {
    const int n = pl.patchesU, k = pl.perPatchU;
    // Patch cells: "up" triangles (I,J),(I+1,J),(I,J+1) and "down" ones (I+1,J),(I+1,J+1),(I,J+1).
    for (int J = 0; J < n; ++J)
      for (int I = 0; I + J < n; ++I)
        for (int down = 0; down < 2; ++down) {
          if (down && I + J + 1 >= n) continue;
          uint32_t patch = down ? beginPatch({at((I + 1) * k, J * k), at((I + 1) * k, (J + 1) * k), at(I * k, (J + 1) * k)})
                                : beginPatch({at(I * k, J * k), at((I + 1) * k, J * k), at(I * k, (J + 1) * k)});
          // Fine triangles whose centroid lies in this patch cell (local coordinates li, lj).
          for (int lj = 0; lj < k; ++lj)
            for (int li = 0; li < k; ++li) {
              int i = I * k + li, j = J * k + lj;
              if (!down) {
                if (li + lj <= k - 1) element(patch, {id(i, j), id(i + 1, j), id(i, j + 1)});
                if (li + lj <= k - 2) element(patch, {id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
              } else {
                // Fine centroids lie at li + lj + 2/3 (up) and + 4/3 (down): past k, the down cell.
                if (li + lj >= k - 1) element(patch, {id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
                if (li + lj >= k) element(patch, {id(i, j), id(i + 1, j), id(i, j + 1)});
              }
            }
          endPatch(patch);
        }
  }

  // Polygons: vertices shared by exact position, as they always were.
  void quad(const std::vector<dvec3>& P, const Plan& pl) {
    const int NU = pl.patchesU * pl.perPatchU, NV = pl.patchesV * pl.perPatchV;
    auto at = [&](int i, int j) {
      double u = double(i) / NU, v = double(j) / NV;
      return (1 - u) * (1 - v) * P[0] + u * (1 - v) * P[1] + u * v * P[2] + (1 - u) * v * P[3];
    };
    quadGrid(pl, at, [&](int i, int j) { return vertex(at(i, j)); });
  }

  void triangle(const dvec3& a, const dvec3& b, const dvec3& c, const Plan& pl) {
    const int N = pl.patchesU * pl.perPatchU;
    auto at = [&](int i, int j) { return a + (double(i) / N) * (b - a) + (double(j) / N) * (c - a); };
    triangleGrid(pl, at, [&](int i, int j) { return vertex(at(i, j)); });
  }
};


Plan uniformPlan(double length, double patchSize, double elementSize, bool quad) {
  Plan pl;
  pl.quad = quad;
  pl.patchesU = pl.patchesV = cells(length, patchSize);
  pl.perPatchU = pl.perPatchV = cells(length / pl.patchesU, elementSize);
  return pl;
}

// The pieces a facet is meshed as (itself, or a fan of triangles beyond 4 vertices) and their
// plans: the same for counting and for meshing.
template <class F>
void forEachPiece(const Facet& f, double patchSize, double elementSize, F&& fn) {
  const std::vector<dvec3>& p = f.polygon;
  if (p.size() < 3) return;
  Plan pl = f.planLength > 0 ? uniformPlan(f.planLength, patchSize, elementSize, p.size() == 4)
                             : plan(p, patchSize, elementSize);
  if (p.size() <= 4) return fn(p, pl);
  for (size_t i = 1; i + 1 < p.size(); ++i) fn(std::vector<dvec3>{p[0], p[i], p[i + 1]}, pl);
}

// A facet piece of a surface being meshed, and where its corners sit among the surface's.
struct FacetPiece {
  std::vector<dvec3> p;
  Plan plan;
  uint32_t material = 0;
  dvec3 normal{0.0};
  uint32_t corner[4] = {0, 0, 0, 0};  // corner ids (by exact position)
  uint32_t node = 0;                  // its corners are union-find nodes node .. node + size - 1
};

// The facets' pieces with their normals and corner ids (cornerPos: by id); returns the number
// of union-find nodes (one per piece corner).
uint32_t facetPieces(const Surface& surf, double patchSize, double elementSize, std::vector<FacetPiece>& pieces,
                     std::vector<dvec3>& cornerPos) {
  for (const Facet& f : surf.facets)
    forEachPiece(f, patchSize, elementSize, [&](const std::vector<dvec3>& p, const Plan& pl) {
      pieces.push_back({p, pl, f.material});
    });
  std::map<std::array<double, 3>, uint32_t> cornerIds;
  uint32_t nodes = 0;
  for (FacetPiece& pc : pieces) {
    dvec3 n = newellNormal(pc.p);
    pc.normal = glm::length(n) > 0 ? glm::normalize(n) : dvec3(0.0);
    pc.node = nodes;
    nodes += uint32_t(pc.p.size());
    for (size_t k = 0; k < pc.p.size(); ++k) {
      auto [it, inserted] = cornerIds.try_emplace({pc.p[k].x, pc.p[k].y, pc.p[k].z}, uint32_t(cornerPos.size()));
      if (inserted) cornerPos.push_back(pc.p[k]);
      pc.corner[k] = it->second;
    }
  }
  return nodes;
}

// Edges by their corners; smooth ones join the corner nodes at both ends and get an id in
// smoothEdge (by piece node + edge). Warns of non-manifold and flipped edges.
void joinSmoothEdges(Builder& b, const Surface& surf, const std::vector<FacetPiece>& pieces, double cosCrease,
                     UnionFind& clusters, std::vector<int64_t>& smoothEdge) {
  struct Use {
    uint32_t piece, edge;
    bool forward;  // runs from the lower corner id to the higher
  };
  std::map<std::pair<uint32_t, uint32_t>, std::vector<Use>> edges;
  for (uint32_t i = 0; i < pieces.size(); ++i)
    for (uint32_t e = 0, n = uint32_t(pieces[i].p.size()); e < n; ++e) {
      uint32_t A = pieces[i].corner[e], B = pieces[i].corner[(e + 1) % n];
      if (A != B) edges[{std::min(A, B), std::max(A, B)}].push_back({i, e, A < B});
    }
  uint32_t nextEdge = 0;
  size_t nonManifold = 0, flipped = 0;
  for (const auto& [key, uses] : edges) {
    if (uses.size() > 2) ++nonManifold;
    if (uses.size() != 2) continue;
    const Use &u = uses[0], &v = uses[1];
    if (u.forward == v.forward) {
      ++flipped;
      continue;
    }
    const FacetPiece &P = pieces[u.piece], &Q = pieces[v.piece];
    if (glm::dot(P.normal, Q.normal) < cosCrease) continue;
    smoothEdge[P.node + u.edge] = smoothEdge[Q.node + v.edge] = nextEdge++;
    // P's edge runs from its corner u.edge to u.edge + 1; Q's the other way.
    const uint32_t np = uint32_t(P.p.size()), nq = uint32_t(Q.p.size());
    clusters.join(P.node + u.edge, Q.node + (v.edge + 1) % nq);
    clusters.join(P.node + (u.edge + 1) % np, Q.node + v.edge);
  }
  if (nonManifold)
    b.g.warnings.push_back(surf.jsonPath + ": " + std::to_string(nonManifold) +
                           " edges are shared by more than two faces (non-manifold); they are kept sharp");
  if (flipped)
    b.g.warnings.push_back(surf.jsonPath + ": " + std::to_string(flipped) +
                           " edges join faces wound opposite ways (their fronts face different sides); they are kept sharp");
}

// Meshes piece pi, sharing its corners by cluster and its smooth edges' points by edge.
void meshPiece(Builder& b, const FacetPiece& pc, uint32_t pi, UnionFind& clusters,
               const std::vector<int64_t>& smoothEdge, const std::vector<dvec3>& cornerPos) {
  const uint32_t n = uint32_t(pc.p.size());
  b.material = pc.material;
  auto corner = [&](uint32_t k) { return b.keyed({PointKind::Corner, clusters.find(pc.node + k), 0, 0}, [&] { return pc.p[k]; }); };
  // Point `step` of `count` along edge e (corner e to e + 1), placed from the edge's lower
  // corner so that both facets of a shared edge compute the same point.
  auto edgePoint = [&](uint32_t e, int step, int count) {
    const uint32_t A = pc.corner[e], B = pc.corner[(e + 1) % n];
    const uint32_t s = uint32_t(A < B ? step : count - step);
    const dvec3 &lo = cornerPos[std::min(A, B)], &hi = cornerPos[std::max(A, B)];
    auto at = [&] { return lo + (double(s) / count) * (hi - lo); };
    const int64_t edge = smoothEdge[pc.node + e];
    return edge >= 0 ? b.keyed({PointKind::SharedEdge, uint32_t(edge), uint32_t(count), s}, at)
                     : b.keyed({PointKind::OwnEdge, pi, e, s}, at);
  };
  if (pc.plan.quad) {
    const int NU = pc.plan.patchesU * pc.plan.perPatchU, NV = pc.plan.patchesV * pc.plan.perPatchV;
    const std::vector<dvec3>& P = pc.p;
    auto id = [&](int i, int j) -> uint32_t {
      if (j == 0) return i == 0 ? corner(0) : i == NU ? corner(1) : edgePoint(0, i, NU);
      if (j == NV) return i == NU ? corner(2) : i == 0 ? corner(3) : edgePoint(2, NU - i, NU);
      if (i == NU) return edgePoint(1, j, NV);
      if (i == 0) return edgePoint(3, NV - j, NV);
      return b.keyed({PointKind::Interior, pi, uint32_t(i), uint32_t(j)}, [&] {
        double u = double(i) / NU, v = double(j) / NV;
        return (1 - u) * (1 - v) * P[0] + u * (1 - v) * P[1] + u * v * P[2] + (1 - u) * v * P[3];
      });
    };
    b.quadGrid(pc.plan, [&](int i, int j) { return b.g.vertices[id(i, j)]; }, id);
  } else {
    const int N = pc.plan.patchesU * pc.plan.perPatchU;
    const dvec3 &a = pc.p[0], &pb = pc.p[1], &c = pc.p[2];
    auto id = [&](int i, int j) -> uint32_t {
      if (j == 0) return i == 0 ? corner(0) : i == N ? corner(1) : edgePoint(0, i, N);
      if (i == 0) return j == N ? corner(2) : edgePoint(2, N - j, N);
      if (i + j == N) return edgePoint(1, j, N);
      return b.keyed({PointKind::Interior, pi, uint32_t(i), uint32_t(j)},
                     [&] { return a + (double(i) / N) * (pb - a) + (double(j) / N) * (c - a); });
    };
    b.triangleGrid(pc.plan, [&](int i, int j) { return b.g.vertices[id(i, j)]; }, id);
  }
}

// Meshes a surface's facets; vertices are shared as geometry.h describes.
void meshFacets(Builder& b, const Surface& surf, double patchSize, double elementSize, double cosCrease) {
  std::vector<FacetPiece> pieces;
  std::vector<dvec3> cornerPos;
  const uint32_t nodes = facetPieces(surf, patchSize, elementSize, pieces, cornerPos);
  UnionFind clusters(nodes);
  std::vector<int64_t> smoothEdge(nodes, -1);  // by piece node + edge: the shared edge's id
  joinSmoothEdges(b, surf, pieces, cosCrease, clusters, smoothEdge);
  for (uint32_t pi = 0; pi < pieces.size(); ++pi) meshPiece(b, pieces[pi], pi, clusters, smoothEdge, cornerPos);
}

// The reversed copy of what was meshed of this surface since (v0, p0): each vertex pushed
// back along its normal by `offset`, each patch and element wound the other way.
void addBackSide(Builder& b, uint32_t v0, uint32_t p0, double offset) {
  Geometry& g = b.g;
  const uint32_t v1 = uint32_t(g.vertices.size()), p1 = uint32_t(g.patches.size());
  std::vector<dvec3> normal(v1 - v0, dvec3(0.0));
  for (uint32_t e = g.patches[p0].firstElement; e < g.elements.size(); ++e)
    for (uint32_t k = 0; k < g.elements[e].vertexCount; ++k)
      normal[g.elements[e].vertex[k] - v0] += g.elements[e].area * g.elements[e].normal;
  for (uint32_t v = v0; v < v1; ++v) {
    const dvec3 n = normal[v - v0];
    g.vertices.push_back(g.vertices[v] - offset * (glm::length(n) > 0 ? glm::normalize(n) : n));
    g.vertexSurface.push_back(b.surface);
  }
  for (uint32_t p = p0; p < p1; ++p) {
    const Patch front = g.patches[p];  // a copy: beginPatch grows the vector
    dvec3 corners[4];
    for (uint32_t k = 0; k < front.cornerCount; ++k)
      corners[k] = front.corner[(front.cornerCount - k) % front.cornerCount] - offset * front.normal;
    const uint32_t patch = b.beginPatch(corners, front.cornerCount);
    for (uint32_t e = front.firstElement; e < front.firstElement + front.elementCount; ++e) {
      const Element el = g.elements[e];
      uint32_t ids[4];
      for (uint32_t k = 0; k < el.vertexCount; ++k) ids[k] = el.vertex[(el.vertexCount - k) % el.vertexCount] - v0 + v1;
      b.material = el.material;
      b.element(patch, ids, el.vertexCount);
    }
    b.endPatch(patch);
  }
}

double sceneDiagonal(const Scene& scene) {
  dvec3 lo(INFINITY), hi(-INFINITY);
  for (const Surface& s : scene.surfaces) {
    for (const dvec3& v : s.polygon) lo = glm::min(lo, v), hi = glm::max(hi, v);
    for (const Facet& f : s.facets)
      for (const dvec3& v : f.polygon) lo = glm::min(lo, v), hi = glm::max(hi, v);
  }
  return lo.x <= hi.x ? glm::length(hi - lo) : 0.0;
}

}  // namespace

MeshCounts countMesh(const Scene& scene) {
  MeshCounts total;
  const double ps = scene.solver.patch_size, es = scene.solver.element_size;
  for (const Surface& s : scene.surfaces) {
    MeshCounts c;
    if (s.type == "polygon") {
      c = counts(plan(s.polygon, ps, es), s.polygon.size());
    } else {
      for (const Facet& f : s.facets)
        forEachPiece(f, ps, es, [&](const std::vector<dvec3>& p, const Plan& pl) {
          MeshCounts piece = counts(pl, p.size());
          c.patches += piece.patches;
          c.elements += piece.elements;
        });
    }
    const uint64_t sides = s.twoSided ? 2 : 1;
    total.patches += sides * c.patches;
    total.elements += sides * c.elements;
  }
  return total;
}

double estimateElements(const Surface& surface, double ps, double es) {
  auto cellsOf = [](double length, double size) {
    double c = std::ceil(length / size - 1e-9);
    return std::isnan(c) ? double(INFINITY) : std::max(1.0, c);
  };
  auto facet = [&](const std::vector<dvec3>& p, double planLength) {
    if (p.size() < 3) return 0.0;
    if (planLength > 0 || p.size() != 4) {
      double longest = planLength;
      for (size_t i = 1; planLength <= 0 && i + 1 < p.size(); ++i)
        longest = std::max({longest, glm::length(p[i] - p[0]), glm::length(p[i + 1] - p[i]), glm::length(p[i + 1] - p[0])});
      double n = cellsOf(longest, ps), k = cellsOf(longest / n, es);
      return double(p.size() == 4 ? 1 : p.size() - 2) * n * n * k * k;
    }
    double lu = std::max(glm::length(p[1] - p[0]), glm::length(p[2] - p[3]));
    double lv = std::max(glm::length(p[3] - p[0]), glm::length(p[2] - p[1]));
    double pu = cellsOf(lu, ps), pv = cellsOf(lv, ps);
    return pu * pv * cellsOf(lu / pu, es) * cellsOf(lv / pv, es);
  };
  double total = surface.type == "polygon" ? facet(surface.polygon, 0.0) : 0.0;
  for (const Facet& f : surface.facets) total += facet(f.polygon, f.planLength);
  return (surface.twoSided ? 2.0 : 1.0) * total;
}

void checkElementCount(const Scene& scene, uint64_t elements, uint64_t maxElements) {
  if (elements > maxElements)
    throw InputError(locate(scene.file, "/solver/element_size",
                            "element size " + std::to_string(scene.solver.element_size) + " would make " +
                                std::to_string(elements) + " elements, more than the limit of " +
                                std::to_string(maxElements) + "; use a larger element_size"));
}

Geometry buildGeometry(const Scene& scene, uint64_t maxElements) {
  const double patchSize = scene.solver.patch_size, elementSize = scene.solver.element_size;
  if (!(patchSize > 0) || !(elementSize > 0)) throw InputError(locate(scene.file, "/solver", "patch_size and element_size must be > 0"));
  MeshCounts c = countMesh(scene);
  checkElementCount(scene, c.elements, maxElements);
  Geometry g;
  g.warnings = scene.warnings;
  g.patches.reserve(c.patches);
  g.elements.reserve(c.elements);
  const double cosCrease = std::cos(scene.solver.crease_angle_deg * M_PI / 180.0) - 1e-12;
  const double backOffset = kTwoSidedOffset * sceneDiagonal(scene);
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    throwIfStopped("meshing");
    const Surface& surf = scene.surfaces[s];
    Builder b{g, s, surf.material, {}, {}};
    const uint32_t v0 = uint32_t(g.vertices.size()), p0 = uint32_t(g.patches.size());
    if (surf.type != "polygon") {
      meshFacets(b, surf, patchSize, elementSize, cosCrease);
    } else {
      Plan pl = plan(surf.polygon, patchSize, elementSize);
      if (pl.quad) {
        b.quad(surf.polygon, pl);
      } else {
        for (size_t i = 1; i + 1 < surf.polygon.size(); ++i)
          b.triangle(surf.polygon[0], surf.polygon[i], surf.polygon[i + 1], pl);
      }
    }
    if (surf.twoSided && g.patches.size() > p0) addBackSide(b, v0, p0, backOffset);
  }
  g.boundsMin = dvec3(INFINITY);
  g.boundsMax = dvec3(-INFINITY);
  for (const dvec3& v : g.vertices) {
    g.boundsMin = glm::min(g.boundsMin, v);
    g.boundsMax = glm::max(g.boundsMax, v);
  }
  g.diagonal = g.vertices.empty() ? 0.0 : glm::length(g.boundsMax - g.boundsMin);
  for (const Element& e : g.elements) g.totalArea += e.area;
  size_t degenerate = 0;
  for (const Element& e : g.elements)
    if (!(e.area > 1e-14 * g.diagonal * g.diagonal)) ++degenerate;
  if (degenerate)
    g.warnings.push_back(std::to_string(degenerate) +
                         " elements have (near) zero area; they receive no light and keep their emission");
  return g;
}

std::vector<glm::dvec3> vertexAverage(const Geometry& g, const std::vector<glm::dvec3>& perElement) {
  std::vector<glm::dvec3> sum(g.vertices.size(), dvec3(0.0));
  std::vector<double> weight(g.vertices.size(), 0.0);
  for (size_t i = 0; i < g.elements.size(); ++i) {
    const Element& e = g.elements[i];
    for (uint32_t k = 0; k < e.vertexCount; ++k) {
      sum[e.vertex[k]] += e.area * perElement[i];
      weight[e.vertex[k]] += e.area;
    }
  }
  for (size_t v = 0; v < sum.size(); ++v)
    if (weight[v] > 0.0) sum[v] /= weight[v];
  return sum;
}

std::vector<double> elementRadii(const Geometry& g) {
  std::vector<double> out(g.elements.size(), 0.0);
  for (size_t j = 0; j < g.elements.size(); ++j)
    for (uint32_t k = 0; k < g.elements[j].vertexCount; ++k)
      out[j] = std::max(out[j], glm::length(g.vertices[g.elements[j].vertex[k]] - g.elements[j].centroid));
  return out;
}

std::vector<glm::dvec3> vertexNormals(const Geometry& g) {
  std::vector<glm::dvec3> n(g.vertices.size(), dvec3(0.0));
  for (const Element& e : g.elements)
    for (uint32_t k = 0; k < e.vertexCount; ++k) n[e.vertex[k]] += e.area * e.normal;
  for (dvec3& v : n)
    if (glm::length(v) > 0) v = glm::normalize(v);
  return n;
}

}  // namespace rad
