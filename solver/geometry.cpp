#include "geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include <glm/geometric.hpp>

#include "error.h"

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

int cells(double length, double size) { return std::max(1, int(std::ceil(length / size - 1e-9))); }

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
  MeshCounts c;
  if (pl.quad) {
    c.patches = uint64_t(pl.patchesU) * pl.patchesV;
    c.elements = c.patches * uint64_t(pl.perPatchU) * pl.perPatchV;
  } else {
    uint64_t tris = polygonSize - 2;
    c.patches = tris * uint64_t(pl.patchesU) * pl.patchesU;
    c.elements = c.patches * uint64_t(pl.perPatchU) * pl.perPatchU;
  }
  return c;
}

struct Builder {
  Geometry& g;
  uint32_t surface = 0, material = 0;
  std::map<std::array<double, 3>, uint32_t> vertexIds;  // this surface's vertices by position

  uint32_t vertex(const dvec3& p) {
    auto [it, inserted] = vertexIds.try_emplace({p.x, p.y, p.z}, uint32_t(g.vertices.size()));
    if (inserted) {
      g.vertices.push_back(p);
      g.vertexSurface.push_back(surface);
    }
    return it->second;
  }

  // An element of 3 or 4 vertices (counter-clockwise), as 1 or 2 triangles.
  void element(uint32_t patch, std::initializer_list<uint32_t> ids) {
    Element e;
    e.surface = surface;
    e.patch = patch;
    e.material = material;
    e.vertexCount = uint32_t(ids.size());
    std::copy(ids.begin(), ids.end(), e.vertex);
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

  uint32_t beginPatch(std::initializer_list<dvec3> corners) {
    Patch p;
    p.surface = surface;
    p.firstElement = uint32_t(g.elements.size());
    p.cornerCount = uint32_t(corners.size());
    std::copy(corners.begin(), corners.end(), p.corner);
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

  void quad(const std::vector<dvec3>& P, const Plan& pl) {
    const int NU = pl.patchesU * pl.perPatchU, NV = pl.patchesV * pl.perPatchV;
    auto at = [&](int i, int j) {
      double u = double(i) / NU, v = double(j) / NV;
      return (1 - u) * (1 - v) * P[0] + u * (1 - v) * P[1] + u * v * P[2] + (1 - u) * v * P[3];
    };
    std::vector<uint32_t> ids(size_t(NU + 1) * (NV + 1));
    for (int j = 0; j <= NV; ++j)
      for (int i = 0; i <= NU; ++i) ids[size_t(j) * (NU + 1) + i] = vertex(at(i, j));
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

  void triangle(const dvec3& a, const dvec3& b, const dvec3& c, const Plan& pl) {
    const int n = pl.patchesU, k = pl.perPatchU, N = n * k;
    auto at = [&](int i, int j) { return a + (double(i) / N) * (b - a) + (double(j) / N) * (c - a); };
    auto id = [&](int i, int j) { return vertex(at(i, j)); };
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
};

}  // namespace

MeshCounts countMesh(const Scene& scene) {
  MeshCounts total;
  for (const Surface& s : scene.surfaces) {
    MeshCounts c = counts(plan(s.polygon, scene.solver.patch_size, scene.solver.element_size), s.polygon.size());
    total.patches += c.patches;
    total.elements += c.elements;
  }
  return total;
}

Geometry buildGeometry(const Scene& scene, uint64_t maxElements) {
  const double patchSize = scene.solver.patch_size, elementSize = scene.solver.element_size;
  if (!(patchSize > 0) || !(elementSize > 0)) throw InputError(locate(scene.file, "/solver", "patch_size and element_size must be > 0"));
  MeshCounts c = countMesh(scene);
  if (c.elements > maxElements)
    throw InputError(locate(scene.file, "/solver/element_size",
                            "element size " + std::to_string(elementSize) + " would make " + std::to_string(c.elements) +
                                " elements, more than the limit of " + std::to_string(maxElements) +
                                "; use a larger element_size"));
  Geometry g;
  g.patches.reserve(c.patches);
  g.elements.reserve(c.elements);
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    const Surface& surf = scene.surfaces[s];
    Builder b{g, s, surf.material, {}};
    Plan pl = plan(surf.polygon, patchSize, elementSize);
    if (pl.quad) {
      b.quad(surf.polygon, pl);
    } else {
      for (size_t i = 1; i + 1 < surf.polygon.size(); ++i)
        b.triangle(surf.polygon[0], surf.polygon[i], surf.polygon[i + 1], pl);
    }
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

}  // namespace rad
