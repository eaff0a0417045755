// The adaptive display mesh (mesh/display_mesh.h): cells split where the evaluated values differ
// from what interpolating their corners shows, nowhere else, and the result has no T-junction.
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mesh/display_mesh.h"
#include "mesh/geometry.h"
#include "scene/scene.h"

namespace rad {
namespace {

using nlohmann::json;

// Two unit squares side by side in z = 0 (separate surfaces with a shared edge at x = 1), or one
// box, patches 0.5 and elements 0.125.
Scene twoSquares() {
  json j = {{"materials", {{"white", {{"reflectance", {0.5, 0.5, 0.5}}}}}},
            {"surfaces",
             {{{"name", "a"}, {"material", "white"}, {"polygon", {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}}},
              {{"name", "b"}, {"material", "white"}, {"polygon", {{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}}}}}},
            {"solver", {{"patch_size", 0.5}, {"element_size", 0.125}}}};
  return parseScene(j.dump(), "two_squares.json");
}

DisplayEvaluator stepAt(double edge) {
  return [edge](std::span<const DisplayPoint> pts, std::span<glm::dvec3> out) {
    for (size_t k = 0; k < pts.size(); ++k) out[k] = glm::dvec3(pts[k].position.x < edge ? 1.0 : 0.1);
  };
}

// Every triangle edge is shared by exactly two triangles of its surface, except those on the
// surface's outline; an edge used once inside the outline is a T-junction or a crack.
void expectCrackFree(const DisplayMesh& d, double width) {
  const Geometry& g = d.geometry;
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (size_t t = 0; t < g.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = g.triangles[3 * t + k], b = g.triangles[3 * t + (k + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  int interiorSingles = 0;
  for (const auto& [edge, count] : uses) {
    EXPECT_LE(count, 2);
    if (count != 1) continue;
    const glm::dvec3 &a = g.vertices[edge.first], &b = g.vertices[edge.second];
    auto onOutline = [&](const glm::dvec3& p) {
      double x = std::fmod(p.x, 1.0);
      return std::abs(p.y) < 1e-12 || std::abs(p.y - 1) < 1e-12 || std::abs(x) < 1e-12 || std::abs(x - 1) < 1e-12 ||
             std::abs(p.x - width) < 1e-12;
    };
    // both ends on one straight side of a square
    const bool sameSide = (std::abs(a.y - b.y) < 1e-12 && (std::abs(a.y) < 1e-12 || std::abs(a.y - 1) < 1e-12)) ||
                          (std::abs(a.x - b.x) < 1e-12 && onOutline(a) && onOutline(b));
    if (!sameSide) ++interiorSingles;
  }
  EXPECT_EQ(interiorSingles, 0) << "edges used by one triangle inside a surface: T-junctions";
  double area = 0.0;
  for (const Element& e : g.elements) area += e.area;
  EXPECT_NEAR(area, 2.0, 1e-9) << "the display triangles cover the surfaces once";
}

TEST(DisplayMesh, UniformValuesSplitNothing) {
  const Scene s = twoSquares();
  const Geometry g = buildGeometry(s);
  DisplayRefineOptions o;
  o.maxDepth = 3;
  const DisplayMesh d = refineDisplayMesh(g, o, stepAt(10.0));
  for (uint32_t c : d.cellsPerElement) EXPECT_EQ(c, 1u);
  EXPECT_EQ(d.geometry.triangleCount(), 2 * g.elements.size());
  EXPECT_EQ(d.geometry.vertices.size(), g.vertices.size());
  expectCrackFree(d, 2.0);
}

// minDepth (the curved quads of solve/adaptive_display.h): the marked elements split to that
// depth with uniform values, the others stay whole, and the mesh stays crack-free.
TEST(DisplayMesh, MinDepthSplitsMarkedElementsWhateverTheValues) {
  const Geometry g = buildGeometry(twoSquares());
  DisplayRefineOptions o;
  o.maxDepth = 3;
  o.minDepth.assign(g.elements.size(), 0);
  for (size_t i = 0; i < g.elements.size(); ++i)
    if (g.elements[i].surface == 0 && g.elements[i].centroid.x < 0.25) o.minDepth[i] = 2;
  const DisplayMesh d = refineDisplayMesh(g, o, stepAt(10.0));
  size_t split = 0;
  for (size_t i = 0; i < g.elements.size(); ++i) {
    EXPECT_EQ(d.cellsPerElement[i], o.minDepth[i] ? 16u : 1u) << "element " << i;
    split += o.minDepth[i] ? 1 : 0;
  }
  EXPECT_EQ(split, 16u);
  expectCrackFree(d, 2.0);
}

// A shadow edge at x = 0.43 (inside a column of elements [0.375, 0.5]): only elements that the
// edge crosses, or whose test points see it, split, down to 0.125 / 2^3; elements away from it
// stay whole, and the refined mesh has no T-junction where fine cells meet coarse ones.
TEST(DisplayMesh, SplitsAtAShadowEdgeOnly) {
  const Scene s = twoSquares();
  const Geometry g = buildGeometry(s);
  DisplayRefineOptions o;
  o.maxDepth = 3;
  const DisplayMesh d = refineDisplayMesh(g, o, stepAt(0.43));
  for (uint32_t el = 0; el < g.elements.size(); ++el) {
    const double x = g.elements[el].centroid.x;
    if (std::abs(x - 0.4375) < 1e-9) EXPECT_GT(d.cellsPerElement[el], 1u) << "the element the edge crosses splits";
    if (std::abs(x - 0.4375) > 0.2) EXPECT_EQ(d.cellsPerElement[el], 1u) << "element at x = " << x << " is uniformly lit";
  }
  // The finest cells straddle the edge: the triangles touching x = 0.43 are 1/64 wide at most.
  double widest = 0.0;
  for (size_t t = 0; t < d.geometry.triangleCount(); ++t) {
    double lo = 1e9, hi = -1e9;
    for (int k = 0; k < 3; ++k) {
      const double x = d.geometry.vertices[d.geometry.triangles[3 * t + k]].x;
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
    if (lo < 0.43 && hi > 0.43) widest = std::max(widest, hi - lo);
  }
  EXPECT_LE(widest, 0.125 / 8 + 1e-12);
  expectCrackFree(d, 2.0);
}

// The edge x = 1 is shared by two surfaces with separate vertices: a split on one side puts
// vertices on the other side's edge too (matched by position), so there is no crack between.
TEST(DisplayMesh, SplitsMatchAcrossSurfaces) {
  const Scene s = twoSquares();
  const Geometry g = buildGeometry(s);
  DisplayRefineOptions o;
  o.maxDepth = 2;
  const DisplayMesh d = refineDisplayMesh(g, o, stepAt(0.99));
  std::vector<double> ys[2];
  for (size_t v = 0; v < d.geometry.vertices.size(); ++v)
    if (std::abs(d.geometry.vertices[v].x - 1.0) < 1e-12) ys[d.geometry.vertexSurface[v]].push_back(d.geometry.vertices[v].y);
  for (auto& y : ys) std::sort(y.begin(), y.end());
  EXPECT_GT(ys[0].size(), 9u) << "the fine side has vertices between the grid's 9";
  EXPECT_EQ(ys[0], ys[1]) << "both sides of x = 1 have the same vertices";
  expectCrackFree(d, 2.0);
}

}  // namespace
}  // namespace rad
