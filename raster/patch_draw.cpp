#include "patch_draw.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

namespace rad {

namespace {

using glm::dvec3;

// Element (i, j) of a patch's grid: row by row, or (transposed: a two-sided surface's reversed
// copy) column by column.
uint32_t cellIndex(uint32_t i, uint32_t j, uint32_t nu, uint32_t nv, bool transposed) {
  return transposed ? i * nv + j : j * nu + i;
}

// The vertex ids of an nu x nv grid from its elements (each counter-clockwise from its (i, j)
// corner): the first corners, and the last column's and row's others. Empty where some element
// is not the cell of those ids.
std::vector<uint32_t> gridIds(const Geometry& geo, const Patch& p, uint32_t nu, uint32_t nv, bool transposed) {
  auto el = [&](uint32_t i, uint32_t j) -> const Element& {
    return geo.elements[p.firstElement + cellIndex(i, j, nu, nv, transposed)];
  };
  std::vector<uint32_t> id(size_t(nu + 1) * (nv + 1));
  auto at = [&](uint32_t i, uint32_t j) -> uint32_t& { return id[size_t(j) * (nu + 1) + i]; };
  for (uint32_t j = 0; j < nv; ++j)
    for (uint32_t i = 0; i < nu; ++i) at(i, j) = el(i, j).vertex[0];
  for (uint32_t j = 0; j < nv; ++j) at(nu, j) = el(nu - 1, j).vertex[1];
  for (uint32_t i = 0; i < nu; ++i) at(i, nv) = el(i, nv - 1).vertex[3];
  at(nu, nv) = el(nu - 1, nv - 1).vertex[2];
  for (uint32_t j = 0; j < nv; ++j)
    for (uint32_t i = 0; i < nu; ++i) {
      const Element& e = el(i, j);
      if (e.vertexCount != 4 || e.vertex[1] != at(i + 1, j) || e.vertex[2] != at(i + 1, j + 1) ||
          e.vertex[3] != at(i, j + 1))
        return {};
    }
  return id;
}

// The corners span a strictly convex quad, counter-clockwise about n, and every grid point is
// its bilinear map's, in its plane, within tol.
bool planarBilinear(const Geometry& geo, const std::vector<uint32_t>& id, uint32_t nu, uint32_t nv, double tol) {
  auto pos = [&](uint32_t i, uint32_t j) { return geo.vertices[id[size_t(j) * (nu + 1) + i]]; };
  const dvec3 c[4] = {pos(0, 0), pos(nu, 0), pos(nu, nv), pos(0, nv)};
  const double size = std::max(glm::length(c[2] - c[0]), glm::length(c[3] - c[1]));
  const dvec3 cr = glm::cross(c[2] - c[0], c[3] - c[1]);
  if (!(size > 0.0) || !(glm::length(cr) > 0.0)) return false;
  const dvec3 n = glm::normalize(cr);
  for (int k = 0; k < 4; ++k)  // turning left at every corner, by more than rounding
    if (!(glm::dot(glm::cross(c[(k + 1) % 4] - c[k], c[(k + 2) % 4] - c[(k + 1) % 4]), n) > tol * size * size))
      return false;
  for (uint32_t j = 0; j <= nv; ++j)
    for (uint32_t i = 0; i <= nu; ++i) {
      const double u = double(i) / nu, v = double(j) / nv;
      const dvec3 b = (1 - u) * (1 - v) * c[0] + u * (1 - v) * c[1] + u * v * c[2] + (1 - u) * v * c[3];
      const dvec3 q = pos(i, j);
      if (!(glm::length(q - b) <= tol * size) || !(std::abs(glm::dot(q - c[0], n)) <= tol * size)) return false;
    }
  return true;
}

}  // namespace

std::optional<PatchGrid> planarGrid(const Geometry& geo, uint32_t patch, double tolerance) {
  const Patch& p = geo.patches[patch];
  const uint32_t n = p.elementCount;
  // One element: its 2 triangles already.
  if (p.cornerCount != 4 || n < 2 || geo.elements[p.firstElement].vertexCount != 4) return std::nullopt;
  auto vertex = [&](uint32_t k, int corner) { return geo.elements[p.firstElement + k].vertex[corner]; };
  for (bool transposed : {false, true}) {
    // The first row (column): elements whose first corner is the previous one's second (fourth).
    uint32_t run = 1;
    while (run < n && vertex(run, 0) == vertex(run - 1, transposed ? 3 : 1)) ++run;
    if (n % run) continue;
    const uint32_t nu = transposed ? n / run : run, nv = transposed ? run : n / run;
    const std::vector<uint32_t> id = gridIds(geo, p, nu, nv, transposed);
    if (id.empty() || !planarBilinear(geo, id, nu, nv, tolerance)) continue;
    PatchGrid g;
    g.nu = nu;
    g.nv = nv;
    g.transposed = transposed;
    const size_t row = nu + 1;
    g.corner[0] = id[0];
    g.corner[1] = id[nu];
    g.corner[2] = id[nv * row + nu];
    g.corner[3] = id[nv * row];
    return g;
  }
  return std::nullopt;
}

gpu::PatchDraw patchDraw(const Geometry& geo, const Patch& patch, const PatchGrid& grid) {
  dvec3 c[4];
  for (int k = 0; k < 4; ++k) c[k] = geo.vertices[grid.corner[k]];
  const double size = std::max(glm::length(c[2] - c[0]), glm::length(c[3] - c[1]));
  const dvec3 n = glm::normalize(glm::cross(c[2] - c[0], c[3] - c[1]));
  // In floats, as the shader has them, so the corners are where it sees them.
  const dvec3 x = dvec3(glm::vec3(glm::normalize(c[1] - c[0]) / size)),
              y = dvec3(glm::vec3(glm::cross(n, glm::normalize(c[1] - c[0])) / size)), o = dvec3(glm::vec3(c[0]));
  auto frame = [&](const dvec3& p) { return glm::dvec2(glm::dot(p - o, x), glm::dot(p - o, y)); };
  const glm::dvec2 e = frame(dvec3(glm::vec3(c[1]))), f = frame(dvec3(glm::vec3(c[3]))),
                   g = frame(dvec3(glm::vec3(c[2]))) - e - f;
  gpu::PatchDraw d{};
  d.origin = glm::vec4(glm::vec3(o), 1.0f);
  d.axisX = glm::vec4(glm::vec3(x), 0.0f);
  d.axisY = glm::vec4(glm::vec3(y), 0.0f);
  d.edges = glm::vec4(e.x, e.y, f.x, f.y);
  d.twist = glm::vec4(g.x, g.y, 0.0f, 0.0f);
  d.grid = glm::uvec4(patch.firstElement, grid.nu, grid.nv, grid.transposed ? 1u : 0u);
  return d;
}

DrawTriangles drawTriangles(const Geometry& geo, bool wholePatches) {
  DrawTriangles out;
  constexpr uint32_t kPerElement = ~0u, kDrawn = ~0u - 1;
  // Per patch: the index of its PatchDraw until its triangles are written, then kDrawn.
  std::vector<uint32_t> draw(geo.patches.size(), kPerElement);
  std::vector<PatchGrid> grids;
  if (wholePatches)
    for (uint32_t p = 0; p < geo.patches.size(); ++p)
      if (std::optional<PatchGrid> g = planarGrid(geo, p)) {
        draw[p] = uint32_t(out.patches.size());
        out.patches.push_back(patchDraw(geo, geo.patches[p], *g));
        grids.push_back(*g);
      }
  out.corners.reserve(geo.triangles.size());
  out.tag.reserve(geo.triangleCount());
  out.surface.reserve(geo.triangleCount());
  for (size_t t = 0; t < geo.triangleCount(); ++t) {
    const Element& e = geo.elements[geo.triangleElement[t]];
    const uint32_t d = draw[e.patch];
    if (d == kDrawn) continue;
    if (d == kPerElement) {
      out.corners.insert(out.corners.end(), &geo.triangles[3 * t], &geo.triangles[3 * t] + 3);
      out.tag.push_back(geo.triangleElement[t]);
      out.surface.push_back(e.surface);
      continue;
    }
    const uint32_t* c = grids[d].corner;
    out.corners.insert(out.corners.end(), {c[0], c[1], c[2], c[0], c[2], c[3]});
    out.tag.insert(out.tag.end(), 2, RAD_PATCH_DRAW | d);
    out.surface.insert(out.surface.end(), 2, e.surface);
    draw[e.patch] = kDrawn;
  }
  return out;
}

}  // namespace rad
