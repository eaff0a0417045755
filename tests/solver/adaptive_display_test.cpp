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

// The Hermite interpolant along the middle row of square a's elements at (u, 0.5), u in [0, 1].
std::vector<double> rowOfSmoothValues(const Geometry& g, const SmoothField& f, double y, int samples) {
  std::vector<double> out;
  std::vector<const Element*> row;
  for (const Element& e : g.elements)
    if (e.surface == 0 && std::abs(e.centroid.y - y) < 1e-9) row.push_back(&e);
  std::sort(row.begin(), row.end(), [](const Element* a, const Element* b) { return a->centroid.x < b->centroid.x; });
  for (const Element* e : row)
    for (int k = 0; k < samples; ++k) out.push_back(f.at(*e, double(k) / samples, 0.5).x);
  return out;
}

TEST(AdaptiveDisplay, SmoothFieldIsExactForAQuadraticAndHasNoSlopeJumps) {
  // Vertex values x^2 + 1 on square a's uniform 8 x 8 grid: the tangents are the parabola's
  // slopes, so inside the grid the cubic Hermite curve is x^2 + 1 itself (1e-12), where
  // bilinear interpolation is h^2 / 4 = 0.0039 off at an element's middle. Its slope is
  // continuous across element edges: the second difference across an edge is the curve's
  // own (2 h'^2), not bilinear's jump of 2 h' x h.
  const Geometry g = buildGeometry(twoSquares());
  std::vector<glm::dvec3> v(g.vertices.size());
  for (size_t k = 0; k < v.size(); ++k) v[k] = glm::dvec3(g.vertices[k].x * g.vertices[k].x + 1.0);
  std::vector<uint8_t> smooth(g.elements.size(), 0);
  for (size_t i = 0; i < g.elements.size(); ++i) smooth[i] = g.elements[i].surface == 0;
  const SmoothField f(g, v, smooth);
  double worst = 0.0;
  for (const Element& e : g.elements) {
    if (e.surface != 0 || e.centroid.x < 0.125 || e.centroid.x > 0.875) continue;  // a neighbour beyond each end
    for (double u : {0.1, 0.5, 0.77})
      for (double w : {0.0, 0.3, 0.5}) {
        const glm::dvec3 p = elementPoint(g, e, u, w);
        worst = std::max(worst, std::abs(f.at(e, u, w).x - (p.x * p.x + 1.0)));
      }
  }
  EXPECT_LT(worst, 1e-12);
  const int n = 8;  // samples per element, h' = 0.125 / 8
  const std::vector<double> row = rowOfSmoothValues(g, f, 0.4375, n);
  const double hs = 0.125 / n;
  for (size_t k = 2 * n; k + 1 < row.size() - n; k += n)  // at the inner edges x = 0.25 .. 0.75
    EXPECT_NEAR(row[k - 1] - 2 * row[k] + row[k + 1], 2 * hs * hs, 1e-12) << "edge at sample " << k;
}

TEST(AdaptiveDisplay, SmoothFieldDoesNotOvershootAStep) {
  // A step from 1 to 2 between x = 0.375 and 0.5: the limited tangents are 0 at both ends of
  // the ramp, so every value stays within [1, 2] and the flat parts stay flat (to 1e-12).
  const Geometry g = buildGeometry(twoSquares());
  std::vector<glm::dvec3> v(g.vertices.size());
  for (size_t k = 0; k < v.size(); ++k) v[k] = glm::dvec3(g.vertices[k].x < 0.45 ? 1.0 : 2.0);
  const std::vector<uint8_t> smooth(g.elements.size(), 1);
  const SmoothField f(g, v, smooth);
  const std::vector<double> row = rowOfSmoothValues(g, f, 0.4375, 8);
  for (size_t k = 0; k < row.size(); ++k) {
    EXPECT_GE(row[k], 1.0 - 1e-12) << k;
    EXPECT_LE(row[k], 2.0 + 1e-12) << k;
    if (k < 3 * 8) {
      EXPECT_NEAR(row[k], 1.0, 1e-12) << k;
    }
    if (k >= 4 * 8) {
      EXPECT_NEAR(row[k], 2.0, 1e-12) << k;
    }
  }
  EXPECT_NEAR(row[3 * 8 + 4], 1.5, 1e-12) << "the ramp's middle";
}

}  // namespace
}  // namespace rad
