// solve/adaptive_display.h without a device: the indirect part's values at surfaces' borders.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "mesh/geometry.h"
#include "scene/scene.h"
#include "solve/adaptive_display.h"

namespace rad {
namespace {

// Two unit squares side by side in z = 0 (separate surfaces meeting at x = 1), patches 0.5,
// elements 0.125 (8 x 8 each).
Scene twoSquares() {
  using nlohmann::json;
  json j = {{"materials", {{"white", {{"reflectance", {0.5, 0.5, 0.5}}}}}},
            {"surfaces",
             {{{"name", "a"}, {"material", "white"}, {"polygon", {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}}},
              {{"name", "b"}, {"material", "white"}, {"polygon", {{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}}}}}},
            {"solver", {{"patch_size", 0.5}, {"element_size", 0.125}}}};
  return parseScene(j.dump(), "two_squares.json");
}

// A linear field, as element means (its value at the centroid) and their area-weighted vertex averages.
glm::dvec3 field(const glm::dvec3& p) { return glm::dvec3(1.0 + 0.3 * p.x - 0.2 * p.y, 0.5 + 0.1 * p.y, 2.0); }

std::vector<glm::dvec3> vertexAverages(const Geometry& g, const std::vector<uint8_t>& hidden) {
  std::vector<glm::dvec3> sum(g.vertices.size(), glm::dvec3(0.0));
  std::vector<double> w(g.vertices.size(), 0.0);
  for (size_t i = 0; i < g.elements.size(); ++i) {
    const Element& e = g.elements[i];
    if (hidden[i]) continue;
    for (uint32_t k = 0; k < e.vertexCount; ++k) sum[e.vertex[k]] += e.area * field(e.centroid), w[e.vertex[k]] += e.area;
  }
  for (size_t v = 0; v < sum.size(); ++v) sum[v] = w[v] > 0.0 ? sum[v] / w[v] : glm::dvec3(0.0);
  return sum;
}

TEST(AdaptiveDisplay, BordersOfALinearFieldAreExact) {
  // Vertex averages of a linear field's element means are exact inside a surface and half an
  // element off at its borders (the border element's mean); extrapolated, every vertex of both
  // squares (edges, corners, the line where they meet) holds the field's value to 1e-12.
  const Scene scene = twoSquares();
  const Geometry g = buildGeometry(scene);
  const std::vector<uint8_t> none(g.elements.size(), 0);
  const std::vector<glm::dvec3> averaged = vertexAverages(g, none);
  const std::vector<glm::dvec3> shown = extrapolateBorders(g, averaged, none);
  double worstAveraged = 0.0, worstShown = 0.0;
  for (size_t v = 0; v < g.vertices.size(); ++v)
    for (int c = 0; c < 3; ++c) {
      const double want = field(g.vertices[v])[c];
      worstAveraged = std::max(worstAveraged, std::abs(averaged[v][c] - want));
      worstShown = std::max(worstShown, std::abs(shown[v][c] - want));
    }
  EXPECT_LT(worstShown, 1e-12);
  // Half an element of the gradient: 0.5 x 0.125 x (0.3 + 0.2) at a corner.
  EXPECT_NEAR(worstAveraged, 0.5 * 0.125 * 0.5, 1e-12) << "the averages are off at the borders (the test would notice)";
}

TEST(AdaptiveDisplay, BordersBesideHiddenElementsKeepTheirAverages) {
  // An element nothing can light at square a's corner (0, 0): its vertices keep the average of
  // the lit elements, as before; border vertices elsewhere are still extrapolated.
  const Scene scene = twoSquares();
  const Geometry g = buildGeometry(scene);
  std::vector<uint8_t> hidden(g.elements.size(), 0);
  size_t corner = 0;
  for (size_t i = 0; i < g.elements.size(); ++i)
    if (glm::length(g.elements[i].centroid - glm::dvec3(0.0625, 0.0625, 0.0)) < 1e-9) corner = i;
  hidden[corner] = 1;
  const std::vector<glm::dvec3> averaged = vertexAverages(g, hidden);
  const std::vector<glm::dvec3> shown = extrapolateBorders(g, averaged, hidden);
  size_t kept = 0, moved = 0;
  for (size_t v = 0; v < g.vertices.size(); ++v) {
    bool beside = false;
    for (uint32_t k = 0; k < g.elements[corner].vertexCount; ++k) beside = beside || g.elements[corner].vertex[k] == v;
    if (beside) {
      EXPECT_EQ(shown[v], averaged[v]) << "vertex " << v << " beside the hidden element";
      ++kept;
    } else if (shown[v] != averaged[v]) {
      ++moved;
    }
  }
  EXPECT_EQ(kept, 4u);
  EXPECT_GT(moved, 40u) << "the other border vertices are extrapolated";
}

TEST(AdaptiveDisplay, SmoothingLengthFallsToNothingWhereAnElementCatchesAPixel) {
  // diagonal 960, R = 128: a pixel's footprint diagonal / R = 7.5. Far smaller elements get
  // 1.5 footprints; 5 mm elements (N = 4/9 pixels each) 1.5 x 7.5 x sqrt(5/9); from one
  // footprint up (N >= 1), none. It never grows with the element size.
  EXPECT_NEAR(indirectSmoothingLength(960, 128, 1e-6), 11.25, 1e-6);
  EXPECT_NEAR(indirectSmoothingLength(960, 128, 5), 11.25 * std::sqrt(5.0 / 9.0), 1e-9);
  EXPECT_EQ(indirectSmoothingLength(960, 128, 7.5), 0.0);
  EXPECT_EQ(indirectSmoothingLength(960, 128, 15), 0.0);
  double last = 1e300;
  for (double h = 0.5; h < 8; h += 0.5) {
    EXPECT_LE(indirectSmoothingLength(960, 128, h), last) << h;
    last = indirectSmoothingLength(960, 128, h);
  }
}

}  // namespace
}  // namespace rad
