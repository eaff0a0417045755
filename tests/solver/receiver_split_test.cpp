// ReceiverSplitSource (formfactor/receiver_split.h): a hemicube row's sum per receiving surface
// split over the elements the hemicube saw, by their analytic point-to-element factors.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "formfactor/hidden_elements.h"
#include "formfactor/receiver_split.h"
#include "mesh/geometry.h"
#include "scene/scene.h"

using namespace rad;

namespace {

// Hands out one fixed row, as a hemicube would have made it; counts the shooting points of the
// LitParts it is handed.
class FixedRow final : public FormFactorSource {
 public:
  explicit FixedRow(SparseRow row) : row_(std::move(row)) {}
  std::string name() const override { return "fixed"; }
  size_t preferredBatch() const override { return 1; }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) override {
    for (size_t s = 0; s < shooters.size(); ++s) rows[s] = row_;
  }
  uint64_t rowsComputed() const override { return 0; }
  void setLit(const LitParts& lit) override { shootingPoints = lit.shootingPoint.size(); }
  size_t shootingPoints = 0;

 private:
  SparseRow row_;
};

// A unit floor (one patch) under a unit ceiling one away, elements 1/16.
Scene twoSquares() {
  using nlohmann::json;
  auto quad = [](json a, json b, json c, json d) { return json::array({a, b, c, d}); };
  json j = {{"materials", {{"white", {{"reflectance", {0.5, 0.5, 0.5}}, {"emission", {1, 1, 1}}}}}},
            {"surfaces",
             {{{"name", "floor"}, {"material", "white"}, {"polygon", quad({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0})}},
              {{"name", "ceiling"}, {"material", "white"}, {"polygon", quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1})}}}},
            {"solver", {{"patch_size", 1.0}, {"element_size", 1.0 / 16}}}};
  return parseScene(j.dump(), "two_squares.json");
}

TEST(ReceiverSplit, KeepsTheSurfaceSumAndSplitsByAnalyticFactorsWhereTheHemicubeSaw) {
  const Scene scene = twoSquares();
  const Geometry geo = buildGeometry(scene);
  ASSERT_EQ(geo.patches.size(), 2u);
  const uint32_t shooter = geo.elements[geo.patches[0].firstElement].surface == 0 ? 0 : 1;
  const Patch& p = geo.patches[shooter];
  // R = 8: a pixel's footprint on the ceiling is 1/4, four elements. "Pixels" fall on every
  // fourth element of the ceiling's half x < 1/2 (the other half in shadow); one hit element
  // is hidden.
  SparseRow row;
  double sum = 0.0;
  uint32_t hiddenOne = UINT32_MAX;
  for (uint32_t j = 0; j < geo.elements.size(); ++j) {
    const glm::dvec3 c = geo.elements[j].centroid;
    const int i = int(c.x * 16), k = int(c.z * 16);
    if (geo.elements[j].surface == p.surface || c.x > 0.5 || i % 4 != 1 || k % 4 != 1) continue;
    row.element.push_back(j), row.factor.push_back(0.01f), sum += 0.01f;
    if (hiddenOne == UINT32_MAX && i == 1 && k == 5) hiddenOne = j;
  }
  ASSERT_NE(hiddenOne, UINT32_MAX);
  std::vector<uint8_t> hidden(geo.elements.size(), 0);
  hidden[hiddenOne] = 1;
  ReceiverSplitSource source(std::make_unique<FixedRow>(row), geo, 8);
  source.setLit(litParts(geo, hidden, {}));
  const ShooterRequest request{shooter, 0};
  SparseRow out;
  source.computeRows({&request, 1}, {&out, 1});

  EXPECT_NEAR(out.sum(), sum, 1e-6 * sum) << "the surface's sum is the hemicube's";
  double ratio = 0.0;
  size_t lit = 0;
  for (size_t a = 0; a < out.element.size(); ++a) {
    if (a > 0) {
      EXPECT_LT(out.element[a - 1], out.element[a]) << "sorted by element";
    }
    const Element& e = geo.elements[out.element[a]];
    EXPECT_NE(out.element[a], hiddenOne) << "a hidden element gets no share";
    // Nothing more than a footprint (r / 4 / sqrt(cos_r) < 0.35) beyond the last hit at x 0.34.
    EXPECT_LT(e.centroid.x, 0.34 + 0.35) << "an element in the shadow";
    const glm::dvec3 d = e.centroid - p.centroid;
    const double r2 = glm::dot(d, d), cosine = d.y / std::sqrt(r2);
    const double analytic = cosine * cosine * e.area / (M_PI * r2);
    if (ratio == 0.0) ratio = out.factor[a] / analytic;
    EXPECT_NEAR(out.factor[a] / analytic, ratio, 1e-5 * ratio) << "the split follows the analytic factors";
    lit += e.centroid.x < 0.36 ? 1 : 0;
  }
  // Every element up to the last column of hits (x < 0.36: 6 columns of 16) has its share but
  // the hidden one: no holes between the pixels. (Beyond, the shadow takes back 3/4 of a
  // footprint of the dilation: ReceiverSplitSource::split.)
  EXPECT_EQ(lit, 6u * 16u - 1u);
}

}  // namespace

TEST(ReceiverSplit, SplitsFromThePatchsShootingPointAndHandsTheLitPartsOn) {
  // A partly hidden shooter's row is split by the analytic factors from its shooting point
  // (LitParts), not from its centroid, and the hemicube below gets the same LitParts (it sits
  // there too). Every ceiling element caught a pixel; the shooting point (0.2, 0, 0.7).
  const Scene scene = twoSquares();
  const Geometry geo = buildGeometry(scene);
  const uint32_t shooter = geo.elements[geo.patches[0].firstElement].surface == 0 ? 0 : 1;
  const Patch& p = geo.patches[shooter];
  SparseRow row;
  for (uint32_t j = 0; j < geo.elements.size(); ++j)
    if (geo.elements[j].surface != p.surface) row.element.push_back(j), row.factor.push_back(0.001f);
  LitParts parts = litParts(geo, {}, {});
  const glm::dvec3 from(0.2, 0.0, 0.7);
  parts.shootingPoint[shooter] = from;
  auto inner = std::make_unique<FixedRow>(row);
  const FixedRow& seen = *inner;
  ReceiverSplitSource source(std::move(inner), geo, 8);
  source.setLit(parts);
  EXPECT_EQ(seen.shootingPoints, geo.patches.size()) << "handed on";
  const ShooterRequest request{shooter, 0};
  SparseRow out;
  source.computeRows({&request, 1}, {&out, 1});
  ASSERT_EQ(out.element.size(), row.element.size());
  double lo = INFINITY, hi = 0.0, loCentroid = INFINITY, hiCentroid = 0.0;
  for (size_t a = 0; a < out.element.size(); ++a) {
    const Element& e = geo.elements[out.element[a]];
    auto analytic = [&](const glm::dvec3& x) {
      const glm::dvec3 d = e.centroid - x;
      const double r2 = glm::dot(d, d), cosine = d.y / std::sqrt(r2);
      return cosine * cosine * e.area / (M_PI * r2);
    };
    const double r = out.factor[a] / analytic(from), rc = out.factor[a] / analytic(p.centroid);
    lo = std::min(lo, r), hi = std::max(hi, r), loCentroid = std::min(loCentroid, rc), hiCentroid = std::max(hiCentroid, rc);
  }
  EXPECT_LT(hi / lo - 1.0, 1e-5) << "proportional to the factors from the shooting point";
  EXPECT_GT(hiCentroid / loCentroid - 1.0, 0.5) << "and not to those from the centroid";
}
