// The ray-cast form factors (Embree, CPU; no Vulkan): Lambert's point-to-polygon formula
// against closed forms, Embree's occlusion and front/back semantics, analytic area-to-area
// factors through the progressive solver, a closed box's rows, scale invariance and
// determinism, and the hybrid source's near field and row merge.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <random>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "formfactor/embree_scene.h"
#include "mesh/geometry.h"
#include "formfactor/hemicube.h"
#include "formfactor/hidden_elements.h"
#include "formfactor/hybrid_source.h"
#include "solve/progressive.h"
#include "formfactor/raycast_source.h"
#include "scene/scene.h"

#include "block_box.h"
#include "test_support.h"

using namespace rad;
using glm::dvec3;

namespace {

using testing_support::scenePath;

// Point dA to a parallel a x b rectangle at distance c, dA opposite one corner (Howell B-3):
// F = (1/2pi) [X/sqrt(1+X^2) atan(Y/sqrt(1+X^2)) + Y/sqrt(1+Y^2) atan(X/sqrt(1+Y^2))], X=a/c, Y=b/c.
double parallelCorner(double a, double b, double c) {
  double X = a / c, Y = b / c;
  return (X / std::sqrt(1 + X * X) * std::atan(Y / std::sqrt(1 + X * X)) +
          Y / std::sqrt(1 + Y * Y) * std::atan(X / std::sqrt(1 + Y * Y))) /
         (2 * M_PI);
}

// Point dA to a rectangle in a perpendicular plane, of height a (away from dA's plane) and
// width b along the line where the planes meet, dA at distance c from that line opposite one
// end of it (Howell B-4): F = (1/2pi) [atan(1/Y) - Y/sqrt(X^2+Y^2) atan(1/sqrt(X^2+Y^2))],
// X = a/b, Y = c/b.
double perpendicularCorner(double a, double b, double c) {
  double X = a / b, Y = c / b, r = std::sqrt(X * X + Y * Y);
  return (std::atan(1 / Y) - Y / r * std::atan(1 / r)) / (2 * M_PI);
}

struct Baked {
  Scene scene;
  Geometry geo;
  Solution sol;
};

Baked bakeRaycast(Scene scene, int shadowRays = 16) {
  Baked b{std::move(scene), {}, {}};
  b.geo = buildGeometry(b.scene);
  RaycastSource source(b.geo, {shadowRays});
  SolveOptions so = testing_support::solveOptions(b.scene);
  b.sol = ProgressiveSolver(b.scene, b.geo, source, so).solve();
  return b;
}

double meanB(const Baked& b, const std::string& name, int channel = 0) {
  return testing_support::surfaceMean(b.scene, b.geo, b.sol.B, name, channel);
}

std::string polygonJson(const std::vector<dvec3>& p) {
  nlohmann::json a = nlohmann::json::array();
  for (const dvec3& v : p) a.push_back({v.x, v.y, v.z});
  return a.dump();
}

// Emitter (E = 1, reflectance 0) and receiver (reflectance 0.5), plus optional blockers.
std::string pairScene(const std::vector<dvec3>& emitter, const std::vector<dvec3>& receiver, double patch,
                      double element, const std::vector<std::vector<dvec3>>& blockers = {}) {
  std::string s = R"({"materials": {"e": {"reflectance": [0,0,0], "emission": [1,1,1]},
                                    "g": {"reflectance": [0.5,0.5,0.5]}, "k": {"reflectance": [0,0,0]}},
    "surfaces": [{"name": "emitter", "material": "e", "polygon": )" +
                  polygonJson(emitter) + R"(}, {"name": "receiver", "material": "g", "polygon": )" +
                  polygonJson(receiver) + "}";
  for (const auto& b : blockers) s += R"(, {"name": "blocker", "material": "k", "polygon": )" + polygonJson(b) + "}";
  return s + R"(], "solver": {"patch_size": )" + std::to_string(patch) + R"(, "element_size": )" +
         std::to_string(element) + R"(, "tolerance": 1e-5}})";
}

std::vector<dvec3> square(double z, bool up) {  // unit square at height z facing +z or -z
  if (up) return {{0, 0, z}, {1, 0, z}, {1, 1, z}, {0, 1, z}};
  return {{0, 0, z}, {0, 1, z}, {1, 1, z}, {1, 0, z}};
}

}  // namespace

TEST(Lambert, PointToParallelSquareFromItsCentre) {
  // A unit square one unit above the centre of dA: four corner rectangles of 0.5 x 0.5,
  // F = 4 (1/2pi) 2 (0.5/sqrt(1.25)) atan(0.5/sqrt(1.25)) = (4/pi) atan(1/sqrt5)/sqrt5 = 0.239456.
  double exact = 4 * parallelCorner(0.5, 0.5, 1.0);
  EXPECT_NEAR(exact, 0.239456, 1e-6);
  std::vector<dvec3> sq = {{-0.5, -0.5, 1}, {0.5, -0.5, 1}, {0.5, 0.5, 1}, {-0.5, 0.5, 1}};
  EXPECT_NEAR(pointToPolygonFactor(dvec3(0), dvec3(0, 0, 1), sq), exact, 1e-12);
  // Orientation does not matter; off-centre against the corner formula.
  std::vector<dvec3> rev(sq.rbegin(), sq.rend());
  EXPECT_NEAR(pointToPolygonFactor(dvec3(0), dvec3(0, 0, 1), rev), exact, 1e-12);
  std::vector<dvec3> r = {{0, 0, 2}, {3, 0, 2}, {3, 1.5, 2}, {0, 1.5, 2}};
  EXPECT_NEAR(pointToPolygonFactor(dvec3(0), dvec3(0, 0, 1), r), parallelCorner(3, 1.5, 2), 1e-12);
}

TEST(Lambert, PointToPerpendicularSquareSharingAnEdgeFromTheCentre) {
  // dA at the centre of a unit square; the other square stands on one of its edges, 0.5 away:
  // two rectangles 1 high and 0.5 wide, F = 2 (1/2pi) [atan 1 - atan(1/sqrt5)/sqrt5] = 0.190136
  // (the issue's 0.1901: a hemicube at the centre measures this, not the area factor 0.2000).
  double exact = 2 * perpendicularCorner(1.0, 0.5, 0.5);
  EXPECT_NEAR(exact, 0.190136, 1e-6);
  // dA at (0.5, 0.5, 0) facing +z; the square in the plane x = 1 from z = 0 to 1.
  std::vector<dvec3> sq = {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}};
  EXPECT_NEAR(pointToPolygonFactor(dvec3(0.5, 0.5, 0), dvec3(0, 0, 1), sq), exact, 1e-12);
}

TEST(Lambert, PolygonCrossingTheHorizonCountsOnlyItsUpperPart) {
  // The same perpendicular square extended to z = -1: the half below dA's tangent plane is
  // clipped away, so the factor is unchanged. Without clipping Lambert's sum would subtract
  // the lower half's contribution and give ~0.
  std::vector<dvec3> tall = {{1, 0, -1}, {1, 1, -1}, {1, 1, 1}, {1, 0, 1}};
  double exact = 2 * perpendicularCorner(1.0, 0.5, 0.5);
  EXPECT_NEAR(pointToPolygonFactor(dvec3(0.5, 0.5, 0), dvec3(0, 0, 1), tall), exact, 1e-12);
  // Entirely below the horizon: nothing.
  std::vector<dvec3> below = {{1, 0, -1}, {1, 1, -1}, {1, 1, -0.1}, {1, 0, -0.1}};
  EXPECT_EQ(pointToPolygonFactor(dvec3(0.5, 0.5, 0), dvec3(0, 0, 1), below), 0.0);
  // A whole hemisphere's worth: a huge square above dA sees almost everything, F -> 1.
  std::vector<dvec3> sky = {{-1e4, -1e4, 1}, {1e4, -1e4, 1}, {1e4, 1e4, 1}, {-1e4, 1e4, 1}};
  EXPECT_NEAR(pointToPolygonFactor(dvec3(0), dvec3(0, 0, 1), sky), 1.0, 1e-4);
}

TEST(Lambert, UnionByItsContourEqualsTheSumOverItsPiecesWherePlanesCutIt) {
  // Random cells of a 6 x 6 grid on the plane x = 1 (holes and islands), wound alike; the
  // contour is their edges with the shared ones cancelled. Points in front with tangent planes
  // that cut the union, some through grid vertices and along grid lines (z = 0.5): the contour's
  // clipped sum is the pieces' clipped sums added up, to rounding.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 6;
  std::vector<std::array<dvec3, 4>> pieces;
  std::map<std::array<double, 6>, int> edges;
  for (int y = 0; y < n; ++y)
    for (int z = 0; z < n; ++z) {
      if (u(rng) < 0.4) continue;
      const double y0 = double(y) / n, y1 = double(y + 1) / n, z0 = double(z) / n, z1 = double(z + 1) / n;
      pieces.push_back({dvec3(1, y0, z0), dvec3(1, y1, z0), dvec3(1, y1, z1), dvec3(1, y0, z1)});
      for (int k = 0; k < 4; ++k) {
        const dvec3 &a = pieces.back()[k], &b = pieces.back()[(k + 1) % 4];
        auto reverse = edges.find({b.x, b.y, b.z, a.x, a.y, a.z});
        if (reverse != edges.end()) edges.erase(reverse);
        else ++edges[{a.x, a.y, a.z, b.x, b.y, b.z}];
      }
    }
  std::vector<std::pair<dvec3, dvec3>> contour;
  for (const auto& [k, count] : edges) contour.push_back({dvec3(k[0], k[1], k[2]), dvec3(k[3], k[4], k[5])});
  int cut = 0;
  for (int t = 0; t < 200; ++t) {
    const dvec3 p(0.05 + 0.9 * u(rng), u(rng), t % 4 == 0 ? 0.5 : u(rng));
    const dvec3 nrm = t % 4 == 0 ? dvec3(0, 0, 1) : glm::normalize(dvec3(u(rng) - 0.3, u(rng) - 0.5, u(rng) - 0.5));
    double pieceSum = 0.0;
    bool allIn = true;
    for (const auto& piece : pieces) {
      pieceSum += pointToPolygonFactor(p, nrm, piece);
      for (const dvec3& c : piece) allIn = allIn && glm::dot(nrm, c - p) > 0.0;
    }
    cut += !allIn && pieceSum > 0.0;
    EXPECT_NEAR(pointToContourFactor(p, nrm, contour), pieceSum, 1e-12) << "point " << t;
  }
  EXPECT_GT(cut, 100) << "most tangent planes should cut the union";
}

TEST(Embree, FrontFacesShowTheirElementBackFacesOccludeAndShowNone) {
  for (bool facing : {true, false}) {
    Scene scene = parseScene(pairScene(square(0, true), square(1, !facing), 1, 1), "inline.json");
    Geometry geo = buildGeometry(scene);
    EmbreeScene embree(geo);
    // From below the receiver, looking up at it (the receiver is surface 1, element 1).
    uint32_t hit = embree.firstHit(dvec3(0.5, 0.5, 0.5), dvec3(0, 0, 1));
    EXPECT_EQ(hit, facing ? 1u : kNoElement) << "facing " << facing;
    WorldRay r{dvec3(0.5, 0.5, 0.5), dvec3(0, 0, 1), 1.0};
    uint8_t blocked = 0;
    for (RayBatching b : {RayBatching::Single, RayBatching::Packet16, RayBatching::Stream}) {
      embree.occluded(std::span<const WorldRay>(&r, 1), std::span<uint8_t>(&blocked, 1), b);
      EXPECT_EQ(blocked, 1) << "a polygon occludes from either side";
    }
    WorldRay shortRay{dvec3(0.5, 0.5, 0.5), dvec3(0, 0, 1), 0.4};
    embree.occluded(std::span<const WorldRay>(&shortRay, 1), std::span<uint8_t>(&blocked, 1));
    EXPECT_EQ(blocked, 0) << "nothing within tfar";
    EXPECT_EQ(embree.firstHit(dvec3(0.5, 0.5, 0.5), dvec3(1, 0, 0)), kNoElement) << "nothing there";
  }
}

TEST(Raycast, ParallelUnitSquaresMatchHowellC11) {
  // Emitter E = 1, receiver reflectance 0.5 one unit above: mean B_receiver = 0.5 F with
  // F = 0.19982 (Howell C-11). The ray caster integrates the emitter exactly and the receiver
  // by its element centroids (0.05 apart): within 0.5%.
  Baked b = bakeRaycast(loadScene(scenePath("parallel_squares.json")));
  EXPECT_EQ(b.sol.reason, StopReason::Converged);
  double F = meanB(b, "receiver") / 0.5;
  std::printf("raycast parallel squares: F = %.5f (analytic 0.19982, error %+.3f%%)\n", F, 100 * (F / 0.19982 - 1));
  EXPECT_NEAR(F, 0.19982, 0.005 * 0.19982);
}

TEST(Raycast, PerpendicularSquaresSharingAnEdgeMatchHowellC14) {
  // Same, perpendicular, sharing an edge: F = 0.20004 (Howell C-14), within 0.5%.
  Baked b = bakeRaycast(loadScene(scenePath("perpendicular_squares.json")));
  double F = meanB(b, "receiver") / 0.5;
  std::printf("raycast perpendicular squares: F = %.5f (analytic 0.20004, error %+.3f%%)\n", F,
              100 * (F / 0.20004 - 1));
  EXPECT_NEAR(F, 0.20004, 0.005 * 0.20004);
}

TEST(Raycast, CoaxialParallelDisksMatchHowellC41) {
  // Disks of radius 1 one unit apart: F = (X - sqrt(X^2 - 4))/2 with X = 2 + 1/R^2 (Howell
  // C-41), 0.381966 for R = 1. The disks are regular 64-gons, whose area is
  // (64/2) sin(2pi/64) = 0.99839 pi: as disks of the same area (R = 0.99920) the exact value is
  // 0.381693, 0.07% lower, well inside the 1% allowed for the receiver's midpoint quadrature.
  const int n = 64;
  std::vector<dvec3> lower, upper;
  for (int k = 0; k < n; ++k) {
    double a = 2 * M_PI * k / n;
    lower.push_back({std::cos(a), std::sin(a), 0.0});  // counter-clockwise seen from +z
  }
  for (int k = 0; k < n; ++k) upper.push_back({lower[k].x, -lower[k].y, 1.0});  // facing -z
  auto disks = [](double R) {
    double X = 2 + 1 / (R * R);
    return (X - std::sqrt(X * X - 4)) / 2;
  };
  double Req = std::sqrt(n / 2.0 * std::sin(2 * M_PI / n) / M_PI);
  EXPECT_NEAR(disks(1.0), 0.38197, 1e-5);
  // One patch per fan triangle (patch 2), elements 0.25: 62 shooters, 3968 receivers.
  Baked b = bakeRaycast(parseScene(pairScene(lower, upper, 2.0, 0.25), "disks.json"));
  double F = meanB(b, "receiver") / 0.5;
  std::printf("raycast disks: F = %.5f (disk 0.38197, equal-area 64-gon %.5f, error %+.3f%%)\n", F, disks(Req),
              100 * (F / disks(Req) - 1));
  EXPECT_NEAR(F, 0.38197, 0.01 * 0.38197);
  EXPECT_NEAR(F, disks(Req), 0.01 * disks(Req));
}

TEST(Raycast, ShadowRaysSeeBlockers) {
  // A black square between two parallel squares, the same size: every ray is blocked, from
  // its front or its back, and the receiver stays dark. Half the size (centred): the factor
  // drops but stays above zero.
  for (bool backwards : {false, true}) {
    auto blocker = backwards ? square(0.5, false) : square(0.5, true);
    Baked b = bakeRaycast(parseScene(pairScene(square(0, true), square(1, false), 0.25, 0.125, {blocker}), "x.json"));
    EXPECT_EQ(meanB(b, "receiver"), 0.0) << "blocker facing " << (backwards ? "down" : "up");
  }
  std::vector<dvec3> half = {{0.25, 0.25, 0.5}, {0.75, 0.25, 0.5}, {0.75, 0.75, 0.5}, {0.25, 0.75, 0.5}};
  Baked open = bakeRaycast(parseScene(pairScene(square(0, true), square(1, false), 0.25, 0.125), "x.json"));
  Baked part = bakeRaycast(parseScene(pairScene(square(0, true), square(1, false), 0.25, 0.125, {half}), "x.json"));
  double Fo = meanB(open, "receiver") / 0.5, Fp = meanB(part, "receiver") / 0.5;
  std::printf("raycast blocker: open F = %.4f, with a centred half-size blocker %.4f\n", Fo, Fp);
  EXPECT_LT(Fp, 0.8 * Fo);
  EXPECT_GT(Fp, 0.1 * Fo);
}

TEST(Raycast, RowsInAClosedBoxSumToOne) {
  // Inside a closed box every direction from a shooter meets a wall: each row (F from the
  // patch to every element, by reciprocity from the elements' point-to-patch factors) sums
  // to 1 within 1.5%, the receivers' midpoint quadrature beside the box's edges. Rows are
  // sorted, positive, and never name the shooter's own surface.
  Scene scene = loadScene(scenePath("closed_box.json"));
  Geometry geo = buildGeometry(scene);
  RaycastSource source(geo, {16});
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < geo.patches.size(); ++p) req.push_back({p, 100 + p});
  std::vector<SparseRow> rows(req.size());
  source.computeRows(req, rows);
  double worst = 0.0;
  for (size_t s = 0; s < rows.size(); ++s) {
    worst = std::max(worst, std::abs(rows[s].sum() - 1.0));
    for (size_t k = 0; k < rows[s].element.size(); ++k) {
      EXPECT_GT(rows[s].factor[k], 0.0f);
      if (k) {
        EXPECT_LT(rows[s].element[k - 1], rows[s].element[k]);
      }
      EXPECT_NE(geo.elements[rows[s].element[k]].surface, geo.patches[req[s].patch].surface);
    }
  }
  std::printf("raycast closed box: %zu rows, worst |row sum - 1| = %.2e\n", rows.size(), worst);
  EXPECT_LT(worst, 0.015);
  EXPECT_EQ(source.rowsComputed(), rows.size());
}

TEST(Raycast, SameSeedSameRowsOnAnyThreadCount) {
  Scene scene = loadScene(scenePath("cornell_box.json"), {{"solver.patch_size", 120}, {"solver.element_size", 60}});
  Geometry geo = buildGeometry(scene);
  RaycastSource one(geo, {16, 1}), many(geo, {16, 4});
  std::vector<ShooterRequest> req = {{3, 11}, {40, 12}, {77, 13}};
  std::vector<SparseRow> a(3), b(3);
  one.computeRows(req, a);
  many.computeRows(req, b);
  for (size_t s = 0; s < 3; ++s) {
    EXPECT_EQ(a[s].element, b[s].element);
    EXPECT_EQ(a[s].factor, b[s].factor);
  }
}

TEST(Raycast, SceneScaleDoesNotMatter) {
  // The Cornell box at 1e-3 and 1e4 times its size: every ray offset is relative to the scene
  // diagonal, so each surface's radiosity is the same within 1e-4 (float rounding of the
  // vertices decides a few grazing shadow rays differently).
  nlohmann::json doc = nlohmann::json::parse(std::ifstream(scenePath("cornell_box.json")));
  doc.erase("camera");
  std::vector<std::vector<double>> B;
  for (double scale : {1e-3, 1.0, 1e4}) {
    nlohmann::json d = doc;
    for (auto& s : d["surfaces"])
      for (auto& v : s["polygon"])
        for (auto& x : v) x = x.get<double>() * scale;
    d["solver"] = {{"patch_size", 120 * scale}, {"element_size", 40 * scale}};
    Baked b = bakeRaycast(parseScene(d.dump(), "scaled.json"));
    std::vector<double> perSurface;
    for (const Surface& s : b.scene.surfaces) perSurface.push_back(meanB(b, s.name, 1));
    B.push_back(perSurface);
  }
  for (size_t s = 0; s < B[0].size(); ++s) {
    EXPECT_NEAR(B[0][s], B[1][s], 1e-4 * B[1][s]) << doc["surfaces"][s]["name"];
    EXPECT_NEAR(B[2][s], B[1][s], 1e-4 * B[1][s]) << doc["surfaces"][s]["name"];
  }
}

namespace {
// A stand-in for the hemicube: every even element gets 1e-2 (the hybrid only replaces entries).
struct ConstantSource final : FormFactorSource {
  const Geometry& geo;
  explicit ConstantSource(const Geometry& g) : geo(g) {}
  std::string name() const override { return "constant"; }
  size_t preferredBatch() const override { return 2; }
  uint64_t rowsComputed() const override { return 0; }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) override {
    for (size_t s = 0; s < shooters.size(); ++s) {
      rows[s] = {};
      for (uint32_t e = 0; e < geo.elements.size(); e += 2) {  // "misses" every odd element
        rows[s].element.push_back(e);
        rows[s].factor.push_back(1e-2f);
      }
    }
  }
};
}  // namespace

TEST(Hybrid, TheNearFieldFromTheGridIsTheOneOfTestingEveryElement) {
  // nearField tests the elements of the grid cells its reach overlaps; the answer is the one of
  // testing every element (within near_field x the shooter's diameter of its polygon, or
  // touching it; not on its own flat surface), for every patch of the Cornell box at three near
  // fields, the adaptive bake's 2 among them.
  Scene scene = loadScene(scenePath("cornell_box.json"), {{"solver.patch_size", 120}, {"solver.element_size", 40}});
  const Geometry geo = buildGeometry(scene);
  const std::vector<uint8_t> flat = flatSurfaces(geo);
  ConstantSource constant(geo);
  RaycastSource raycast(geo, {1});
  size_t compared = 0;
  for (double nearField : {0.5, 1.0, 2.0}) {
    HybridSource hybrid(constant, raycast, geo, nearField);
    for (uint32_t s = 0; s < geo.patches.size(); ++s) {
      const Patch& p = geo.patches[s];
      std::span<const glm::dvec3> poly(p.corner, p.cornerCount);
      double diam = 0.0;
      for (uint32_t a = 0; a < p.cornerCount; ++a)
        for (uint32_t b = a + 1; b < p.cornerCount; ++b) diam = std::max(diam, glm::length(p.corner[a] - p.corner[b]));
      std::vector<uint32_t> every;
      for (uint32_t j = 0; j < geo.elements.size(); ++j) {
        const Element& e = geo.elements[j];
        if (e.surface == p.surface && flat[p.surface]) continue;
        bool near = distanceToPolygon(e.centroid, poly, p.normal) < nearField * diam;
        for (uint32_t k = 0; k < e.vertexCount && !near; ++k)
          near = distanceToPolygon(geo.vertices[e.vertex[k]], poly, p.normal) <= 1e-6 * geo.diagonal;
        if (near) every.push_back(j);
      }
      ASSERT_EQ(hybrid.nearField(s), every) << "patch " << s << ", near field " << nearField;
      compared += every.size();
    }
  }
  EXPECT_GT(compared, 1000u);
}

TEST(Hybrid, NearFieldEntriesTakeTheRayCastValue) {
  // Perpendicular unit squares sharing an edge, patches 0.25, elements 0.125. Near field of a
  // shooter patch at the shared edge with near_field 1 (diameter 0.354): receivers whose
  // centroid is within 0.354 of the patch, or that touch it. Those entries (also the ones the
  // stand-in "missed") equal the ray caster's; the others keep the stand-in's 1e-2.
  Scene scene = loadScene(scenePath("perpendicular_squares.json"),
                          {{"solver.patch_size", 0.25}, {"solver.element_size", 0.125}});
  Geometry geo = buildGeometry(scene);
  ConstantSource constant(geo);
  RaycastSource raycast(geo, {16});
  HybridSource hybrid(constant, raycast, geo, 1.0, /*keepRowSum=*/false);
  HybridSource kept(constant, raycast, geo, 1.0, /*keepRowSum=*/true);
  uint32_t shooter = 0;  // the emitter's first patch touches the shared edge (x = 0, z = 0)
  std::vector<uint32_t> near = hybrid.nearField(shooter);
  ASSERT_FALSE(near.empty());
  const Patch& p = geo.patches[shooter];
  double diam = glm::length(p.corner[2] - p.corner[0]);
  for (uint32_t j = 0; j < geo.elements.size(); ++j) {
    const Element& e = geo.elements[j];
    bool expected = e.surface != p.surface &&
                    (distanceToPolygon(e.centroid, std::span<const dvec3>(p.corner, p.cornerCount), p.normal) < diam ||
                     distanceToPolygon(geo.vertices[e.vertex[0]], std::span<const dvec3>(p.corner, 4), p.normal) < 1e-9 ||
                     distanceToPolygon(geo.vertices[e.vertex[1]], std::span<const dvec3>(p.corner, 4), p.normal) < 1e-9 ||
                     distanceToPolygon(geo.vertices[e.vertex[2]], std::span<const dvec3>(p.corner, 4), p.normal) < 1e-9 ||
                     distanceToPolygon(geo.vertices[e.vertex[3]], std::span<const dvec3>(p.corner, 4), p.normal) < 1e-9);
    EXPECT_EQ(std::binary_search(near.begin(), near.end(), j), expected) << "element " << j;
  }
  std::vector<ShooterRequest> req = {{shooter, 5}};
  std::vector<SparseRow> hy(1), rc(1);
  hybrid.computeRows(req, hy);
  raycast.computeRows(req, rc);
  auto value = [](const SparseRow& r, uint32_t e) {
    auto it = std::lower_bound(r.element.begin(), r.element.end(), e);
    return it != r.element.end() && *it == e ? double(r.factor[it - r.element.begin()]) : 0.0;
  };
  for (size_t k = 1; k < hy[0].element.size(); ++k) EXPECT_LT(hy[0].element[k - 1], hy[0].element[k]);
  for (uint32_t j = 0; j < geo.elements.size(); ++j) {
    bool isNear = std::binary_search(near.begin(), near.end(), j);
    double expected = isNear ? value(rc[0], j) : (j % 2 == 0 ? 1e-2 : 0.0);
    EXPECT_FLOAT_EQ(value(hy[0], j), expected) << "element " << j << (isNear ? " (near)" : "");
  }
  EXPECT_EQ(hybrid.nearEntries(), near.size());

  // keepRowSum: the same near entries, the far ones scaled by one factor so that the row sums
  // to the stand-in's sum.
  std::vector<SparseRow> kr(1), cr(1);
  kept.computeRows(req, kr);
  constant.computeRows(req, cr);
  EXPECT_NEAR(kr[0].sum(), cr[0].sum(), 1e-6 * cr[0].sum());
  double scale = -1.0;
  for (uint32_t j = 0; j < geo.elements.size(); ++j) {
    if (std::binary_search(near.begin(), near.end(), j)) {
      EXPECT_FLOAT_EQ(value(kr[0], j), value(rc[0], j)) << "element " << j;
    } else if (j % 2 == 0) {
      if (scale < 0) scale = value(kr[0], j) / 1e-2;
      EXPECT_NEAR(value(kr[0], j), scale * 1e-2, 1e-8) << "element " << j;
    }
  }
  EXPECT_GT(scale, 0.0);
}

TEST(Hybrid, DistanceToPolygon) {
  std::vector<dvec3> sq = square(0, true);
  dvec3 n(0, 0, 1);
  EXPECT_DOUBLE_EQ(distanceToPolygon(dvec3(0.5, 0.5, 2), sq, n), 2.0);   // above the inside
  EXPECT_DOUBLE_EQ(distanceToPolygon(dvec3(2, 0.5, 0), sq, n), 1.0);     // beside an edge
  EXPECT_DOUBLE_EQ(distanceToPolygon(dvec3(-3, -4, 0), sq, n), 5.0);     // beyond a corner
  EXPECT_DOUBLE_EQ(distanceToPolygon(dvec3(1, 0.3, 0), sq, n), 0.0);     // on an edge
}

// The adaptive bake's element-wise near field (SparseRow::nearAt): perpendicular unit squares
// sharing an edge, one 0.5 patch of 16 elements at the edge shooting. When only one element e*
// of the patch holds unshot radiosity 1, a near receiver j must receive what that element alone
// gives it, F(dA_j -> A_e*) (Lambert's formula, nothing occludes here), not the patch-mean
// share F(dA_j -> patch) A_e* / A_patch, which for a receiver beside the edge is off by a
// large factor. Checked within 1e-4 relative, for the ray-cast rows and the hybrid's near
// entries alike; and for uniform unshot the weights give the patch's power (sum w_e A_e =
// patch area, 1e-5).
namespace {
// One shooter patch's near entries checked as the test below says; elementSize 0.125 gives one
// weight per element (16), 0.0625 groups of 2 x 2 elements (64 elements, 16 groups).
void checkNearWeights(double elementSize) {
  Scene scene = loadScene(scenePath("perpendicular_squares.json"),
                          {{"solver.patch_size", 0.5}, {"solver.element_size", elementSize}});
  Geometry geo = buildGeometry(scene);
  RaycastOptions ro;
  ro.shadowRays = 16;
  ro.elementWeights = true;
  RaycastSource raycast(geo, ro);
  ConstantSource constant(geo);
  HybridSource hybrid(constant, raycast, geo, 1.0, /*keepRowSum=*/false);
  const uint32_t shooter = 0;  // touches the shared edge
  const Patch& p = geo.patches[shooter];
  const bool grouped = p.elementCount > kMaxShooterGroups;
  ASSERT_EQ(p.elementCount, grouped ? 64u : 16u);
  std::vector<ShooterRequest> req = {{shooter, 3}};
  for (int useHybrid = 0; useHybrid < 2; ++useHybrid) {
    std::vector<SparseRow> rows(1);
    if (useHybrid) hybrid.computeRows(req, rows);
    else raycast.computeRows(req, rows);
    const SparseRow& r = rows[0];
    ASSERT_EQ(r.shooterElements, 16u);
    ASSERT_EQ(r.shooterGroup.size(), grouped ? 64u : 0u);
    auto groupOf = [&](uint32_t e) { return grouped ? r.shooterGroup[e] : e; };
    std::vector<double> groupArea(16, 0.0);
    for (uint32_t e = 0; e < p.elementCount; ++e) groupArea[groupOf(e)] += geo.elements[p.firstElement + e].area;
    for (double a : groupArea) EXPECT_NEAR(a, p.area / 16, 1e-9) << "groups of equal area";
    ASSERT_FALSE(r.nearAt.empty());
    ASSERT_EQ(r.nearWeight.size(), r.nearAt.size() * r.shooterElements);
    double worstPatchMean = 0.0;
    const std::vector<uint32_t> rayCast = hybrid.nearField(shooter);  // the hybrid's ray-cast entries
    for (size_t n = 0; n < r.nearAt.size(); ++n) {
      const size_t k = r.nearAt[n];
      const Element& rec = geo.elements[r.element[k]];
      const float* w = r.nearWeight.data() + n * r.shooterElements;
      double areaSum = 0.0;
      for (uint32_t g = 0; g < 16; ++g) areaSum += w[g] * groupArea[g];
      EXPECT_NEAR(areaSum, p.area, 1e-5 * p.area) << "receiver " << r.element[k];
      if (useHybrid && !std::binary_search(rayCast.begin(), rayCast.end(), r.element[k])) continue;
      const double Fij_over_Aj = double(r.factor[k]) / rec.area;
      std::vector<double> exact(16, 0.0);  // Lambert's factor to each group: the sum over its elements
      for (uint32_t e = 0; e < p.elementCount; ++e) {
        const Element& el = geo.elements[p.firstElement + e];
        std::vector<dvec3> poly;
        for (uint32_t v = 0; v < el.vertexCount; ++v) poly.push_back(geo.vertices[el.vertex[v]]);
        exact[groupOf(e)] += pointToPolygonFactor(rec.centroid, rec.normal, poly);
      }
      for (uint32_t g = 0; g < 16; ++g) {
        const double got = w[g] * groupArea[g] * Fij_over_Aj;  // B_j per unit rho from B = 1 on group g
        EXPECT_NEAR(got, exact[g], 1e-4 * exact[g] + 1e-7) << "receiver " << r.element[k] << ", shooter group " << g;
        if (exact[g] > 1e-3) worstPatchMean = std::max(worstPatchMean, std::abs(groupArea[g] * Fij_over_Aj / exact[g] - 1.0));
      }
    }
    EXPECT_GT(worstPatchMean, 0.5) << "the patch-mean share is far off for some near pair (the test would not notice)";
  }
}
}  // namespace

TEST(Raycast, NearReceiversSeeTheShootersElementsWhereTheyAre) { checkNearWeights(0.125); }
// At elements a quarter of the patch's 16 groups, the weights are per group of 2 x 2.
TEST(Raycast, NearReceiversSeeTheShootersElementGroupsWhereTheyAre) { checkNearWeights(0.0625); }

namespace {
// Keeps the rows a source made, per shooter patch, for the shot-by-shot check below.
struct RecordingSource final : FormFactorSource {
  FormFactorSource& inner;
  std::map<uint32_t, SparseRow> rows;
  explicit RecordingSource(FormFactorSource& s) : inner(s) {}
  std::string name() const override { return "recording"; }
  size_t preferredBatch() const override { return inner.preferredBatch(); }
  uint64_t rowsComputed() const override { return inner.rowsComputed(); }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> out) override {
    inner.computeRows(shooters, out);
    for (size_t s = 0; s < shooters.size(); ++s) rows[shooters[s].patch] = out[s];
  }
};
}  // namespace

TEST(Raycast, ShotsWithNearWeightsConservePower) {
  // A closed unit box (rho 0.5) lit by its whole top, patches 1/4, elements 1/16: after the
  // first shots the walls' elements are dark at the box's edges and bright in the middle, so
  // a shooter's near weights (its elements' own unshot power for receivers within reach) send
  // its parts different shares. Each shot must still deliver what the patch-mean would, the
  // shooter's unshot power x its row's sum, to 1e-6: the near entries exact, the far ones the
  // rest. The near weights alone were off by up to 0.9% per shot here, and a closed Cornell
  // box lost 0.25-0.4% of its power by them.
  using nlohmann::json;
  auto quad = [](json a, json b, json c, json d) { return json::array({a, b, c, d}); };
  json j = {{"materials",
             {{"white", {{"reflectance", {0.5, 0.5, 0.5}}}},
              {"glow", {{"reflectance", {0.5, 0.5, 0.5}}, {"emission", {1, 1, 1}}}}}},
            {"surfaces",
             {{{"name", "bottom"}, {"material", "white"}, {"polygon", quad({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0})}},
              {{"name", "top"}, {"material", "glow"}, {"polygon", quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1})}},
              {{"name", "front"}, {"material", "white"}, {"polygon", quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0})}},
              {{"name", "back"}, {"material", "white"}, {"polygon", quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1})}},
              {{"name", "left"}, {"material", "white"}, {"polygon", quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1})}},
              {{"name", "right"}, {"material", "white"}, {"polygon", quad({1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0})}}}},
            {"solver", {{"patch_size", 0.25}, {"element_size", 1.0 / 16}, {"tolerance", 1e-4}}}};
  const Scene scene = parseScene(j.dump(), "near_weights_box.json");
  const Geometry geo = buildGeometry(scene);
  RaycastOptions ro;
  ro.shadowRays = 16;
  ro.elementWeights = true;
  RaycastSource raycast(geo, ro);
  RecordingSource source(raycast);
  SolveOptions so = testing_support::solveOptions(scene);
  so.batch = 1;
  ProgressiveSolver solver(scene, geo, source, so);
  solver.begin();
  double worst = 0.0, worstNearOnly = 0.0;
  int resolvedShots = 0;
  for (int shot = 0; shot < 150; ++shot) {
    const std::vector<glm::dvec3> B0 = solver.radiosity(), U0 = solver.unshot();
    if (!solver.step()) break;
    const std::vector<glm::dvec3>& B1 = solver.radiosity();
    const std::vector<glm::dvec3>& U1 = solver.unshot();
    uint32_t patch = UINT32_MAX;  // the shooter: its elements' unshot went to 0
    for (uint32_t p = 0; p < geo.patches.size() && patch == UINT32_MAX; ++p) {
      const uint32_t e = geo.patches[p].firstElement;
      if (U0[e].x > 0.0 && U1[e].x == 0.0) patch = p;
    }
    ASSERT_NE(patch, UINT32_MAX);
    const Patch& p = geo.patches[patch];
    const SparseRow& row = source.rows.at(patch);
    double power = 0.0, delivered = 0.0;
    for (uint32_t e = p.firstElement; e < p.firstElement + p.elementCount; ++e) power += U0[e].x * geo.elements[e].area;
    for (size_t i = 0; i < geo.elements.size(); ++i) delivered += (B1[i].x - B0[i].x) * geo.elements[i].area / 0.5;
    worst = std::max(worst, std::abs(delivered / (power * row.sum()) - 1.0));
    if (row.nearAt.empty()) continue;
    ++resolvedShots;
    // What the near weights alone would deliver: near entries their weighted power, far ones the patch's.
    ASSERT_EQ(row.shooterElements, p.elementCount);
    double nearOnly = 0.0;
    for (size_t k = 0, n = 0; k < row.element.size(); ++k) {
      double shot = power;
      if (n < row.nearAt.size() && row.nearAt[n] == k) {
        shot = 0.0;
        for (uint32_t e = 0; e < p.elementCount; ++e)
          shot += row.nearWeight[n * row.shooterElements + e] * U0[p.firstElement + e].x * geo.elements[p.firstElement + e].area;
        ++n;
      }
      nearOnly += double(row.factor[k]) * shot;
    }
    worstNearOnly = std::max(worstNearOnly, std::abs(nearOnly / (power * row.sum()) - 1.0));
  }
  std::printf("near-weight shots: %d, worst |delivered / (power x row sum) - 1| %.2e (near weights alone %.2e)\n",
              resolvedShots, worst, worstNearOnly);
  EXPECT_GT(resolvedShots, 50);
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(worstNearOnly, 1e-3) << "the elements' unshot power is uniform enough that the test would not notice";
}

TEST(Raycast, FloorElementsAWallCrossesShootFromTheirLitPart) {
  // A closed unit box with a closed block (0.36 wide, 0.4 high, open only at its foot) on its
  // floor; the block's walls cross floor elements (1/16) at 0.8 and 0.56 of their width. The
  // hidden cells of the floor's lit elements, with its hidden elements, leave the floor's lit
  // area 1 - 0.36^2 to within half a cell along the block's perimeter. A floor patch the block
  // crosses then shoots from its lit part: its row sums to 1 within 5%: 1.2% is the receivers'
  // quadrature at the block's foot (the same with the block's walls on element borders) and up
  // to 3.3% the lit cells the wall at 0.66 crosses in the patch at [0.5, 0.75]^2 (0.0012 of
  // its lit 0.0369; measured 4.0% in all). Shot from the whole of each lit element and from lit
  // elements only (hidden elements' own test), rays from under the block are blocked and the
  // worst row falls short by more than 15% (measured 19%).
  const double a = testing_support::kBlockLow, b = testing_support::kBlockHigh;
  const Scene scene = testing_support::blockBox();
  const Geometry geo = buildGeometry(scene);
  RaycastSource source(geo, {16});
  const std::vector<uint8_t> hidden = hiddenElements(geo, source.embree());
  const std::vector<uint64_t> cells = hiddenCells(geo, source.embree(), hidden);
  const uint32_t floor = geo.elements[geo.patches[0].firstElement].surface;
  double lit = 0.0;
  std::vector<uint32_t> crossed;  // floor patches holding hidden cells
  for (uint32_t p = 0; p < geo.patches.size(); ++p) {
    const Patch& patch = geo.patches[p];
    bool any = false;
    for (uint32_t e = patch.firstElement; e < patch.firstElement + patch.elementCount; ++e) {
      if (geo.elements[e].surface != floor) continue;
      lit += geo.elements[e].area * litFraction(cells[e]);
      any = any || (cells[e] != 0 && cells[e] != kAllCells);
    }
    if (any) crossed.push_back(p);
  }
  const double cellWidth = 1.0 / 16 / 4, perimeter = 4 * (b - a);
  EXPECT_NEAR(lit, 1.0 - (b - a) * (b - a), 0.5 * cellWidth * perimeter);
  ASSERT_EQ(crossed.size(), 4u);
  auto worstShortfall = [&](bool withCells) {
    source.setHidden(hidden, withCells ? cells : std::vector<uint64_t>{});
    std::vector<ShooterRequest> req;
    for (uint32_t p : crossed) req.push_back({p, 7 + p});
    std::vector<SparseRow> rows(req.size());
    source.computeRows(req, rows);
    double worst = 0.0;
    for (const SparseRow& row : rows) worst = std::max(worst, std::abs(1.0 - row.sum()));
    return worst;
  };
  const double shortfall = worstShortfall(true), before = worstShortfall(false);
  std::printf("floor patches a wall crosses: %zu, lit area %.4f, worst |row sum - 1| %.4f (whole elements: %.4f)\n",
              crossed.size(), lit, shortfall, before);
  EXPECT_LT(shortfall, 0.05);
  EXPECT_GT(before, 0.15);
}

TEST(LitParts, APartlyHiddenPatchShootsFromALitPointOfItself) {
  // The block box's four floor patches the block's walls cross are the partly hidden ones, and
  // each shoots (a hemicube, a point estimate) from a point of its lit part: their L-shaped lit
  // parts' centroids lie under the block, so the point is the nearest wholly lit element's
  // centroid, at least half an element (1/32) outside the block's foot, or in a patch without
  // one (arms 0.05 wide, on elements the walls cross) a lit cell's centre. Every other patch
  // shoots from its centroid. With patches of 1/2 the lit centroid of the patch at [0, 1/2]^2
  // (that square less [0.3, 1/2]^2: (0.2214, 0.2214)) lies on a lit element and is kept, to
  // within the lit cells' quadrature along the block (cells of 1/128).
  const double a = testing_support::kBlockLow, b = testing_support::kBlockHigh;
  for (double patchSize : {0.25, 0.5}) {
    Scene scene = testing_support::blockBox();
    scene.solver.patch_size = patchSize;
    const Geometry geo = buildGeometry(scene);
    const EmbreeScene embree(geo);
    const LitParts parts = litParts(geo, embree);
    ASSERT_EQ(parts.shootingPoint.size(), geo.patches.size());
    int partly = 0;
    for (uint32_t p = 0; p < geo.patches.size(); ++p) {
      const Patch& patch = geo.patches[p];
      const glm::dvec3 x = parts.shootingPoint[p];
      if (!parts.partlyHidden[p]) {
        EXPECT_EQ(x, patch.centroid) << "patch " << p;
        continue;
      }
      ++partly;
      EXPECT_NEAR(patch.centroid.y, 0.0, 1e-12) << "only floor patches are partly hidden";
      EXPECT_NEAR(x.y, 0.0, 1e-12);
      bool wholeElement = false;
      for (uint32_t k = 0; k < patch.elementCount; ++k) wholeElement = wholeElement || parts.cells[patch.firstElement + k] == 0;
      const double outside = std::max({a - x.x, x.x - b, a - x.z, x.z - b});
      EXPECT_GT(outside, wholeElement ? 1.0 / 32 - 1e-9 : 0.0) << "patch " << p << " shoots from (" << x.x << ", " << x.z << ")";
      double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
      for (uint32_t k = 0; k < patch.cornerCount; ++k)
        for (int c = 0; c < 2; ++c)
          lo[c] = std::min(lo[c], patch.corner[k][2 * c]), hi[c] = std::max(hi[c], patch.corner[k][2 * c]);
      EXPECT_TRUE(x.x > lo[0] && x.x < hi[0] && x.z > lo[1] && x.z < hi[1]) << "a point of the patch itself";
      if (patchSize == 0.5 && patch.centroid.x < 0.5 && patch.centroid.z < 0.5) {
        const double expected = (0.25 * 0.25 - 0.04 * 0.4) / 0.21;
        EXPECT_NEAR(x.x, expected, 1.0 / 128) << "the lit centroid kept";
        EXPECT_NEAR(x.z, expected, 1.0 / 128);
      }
    }
    EXPECT_EQ(partly, 4) << "patch size " << patchSize;
  }
}
