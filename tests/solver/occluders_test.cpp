// Occluder culling of shadow rays (formfactor/occluders.h): which pieces of the mesh are
// occluders, that a receiver found hidden has every shadow ray to the shooter blocked (Embree,
// brute force), and that rows and direct light are bitwise those of casting every ray.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include <glm/geometric.hpp>

#include "formfactor/direct_light.h"
#include "formfactor/embree_scene.h"
#include "formfactor/occluders.h"
#include "formfactor/raycast_source.h"
#include "mesh/geometry.h"
#include "scene/scene.h"

using namespace rad;
using glm::dvec3;

namespace {

std::string quad(dvec3 a, dvec3 b, dvec3 c, dvec3 d) {
  auto p = [](dvec3 v) { return "[" + std::to_string(v.x) + "," + std::to_string(v.y) + "," + std::to_string(v.z) + "]"; };
  return "[" + p(a) + "," + p(b) + "," + p(c) + "," + p(d) + "]";
}

// Two rooms, 2 x 2.5 x 2 m each along x, joined by a doorway (0.8 x 1.8 m) in a 0.1 m thick wall:
// the wall is three pieces on each side; a light panel on room A's ceiling, a box in room B.
std::string twoRooms() {
  const double H = 2.5, Z = 2.0, W0 = 2.0, W1 = 2.1, X = 4.1, z0 = 0.6, z1 = 1.4, h = 1.8;
  std::string s = R"({"materials": {"white": {"reflectance": [0.7, 0.7, 0.7]},
    "light": {"reflectance": [0.5, 0.5, 0.5], "emission": [20, 20, 20]}}, "surfaces": [)";
  auto add = [&](const std::string& name, const std::string& mat, const std::string& poly) {
    s += R"({"name": ")" + name + R"(", "material": ")" + mat + R"(", "polygon": )" + poly + "},";
  };
  add("floor", "white", quad({0, 0, 0}, {0, 0, Z}, {X, 0, Z}, {X, 0, 0}));
  add("ceiling", "white", quad({0, H, 0}, {X, H, 0}, {X, H, Z}, {0, H, Z}));
  add("front", "white", quad({0, 0, 0}, {X, 0, 0}, {X, H, 0}, {0, H, 0}));
  add("back", "white", quad({0, 0, Z}, {0, H, Z}, {X, H, Z}, {X, 0, Z}));
  add("left", "white", quad({0, 0, 0}, {0, H, 0}, {0, H, Z}, {0, 0, Z}));
  add("right", "white", quad({X, 0, 0}, {X, 0, Z}, {X, H, Z}, {X, H, 0}));
  for (double x : {W0, W1}) {  // room A's side faces -x, room B's +x
    const bool a = x == W0;
    auto wall = [&](double za, double zb, double ya, double yb) {
      return a ? quad({x, ya, za}, {x, ya, zb}, {x, yb, zb}, {x, yb, za}) : quad({x, ya, za}, {x, yb, za}, {x, yb, zb}, {x, ya, zb});
    };
    const std::string side = a ? "a_" : "b_";
    add(side + "wall_0", "white", wall(0, z0, 0, H));
    add(side + "wall_1", "white", wall(z1, Z, 0, H));
    add(side + "lintel", "white", wall(z0, z1, h, H));
  }
  add("light", "light", quad({0.7, H - 0.01, 0.7}, {1.3, H - 0.01, 0.7}, {1.3, H - 0.01, 1.3}, {0.7, H - 0.01, 1.3}));
  s += R"({"name": "box", "material": "white", "box": {"size": [0.6, 0.8, 0.5]},
    "transform": {"translate": [3.2, 0.4, 1.2]}}],
    "solver": {"patch_size": 0.3, "element_size": 0.1}})";
  return s;
}

std::vector<dvec3> elementPoints(const Geometry& g, const Element& e, double off) {
  std::vector<dvec3> p;
  for (uint32_t k = 0; k < e.vertexCount; ++k) p.push_back(g.vertices[e.vertex[k]] + off * e.normal);
  return p;
}

// A point of the convex hull of `pts` from random barycentric weights.
dvec3 pointIn(const std::vector<dvec3>& pts, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  dvec3 x(0.0);
  double sum = 0.0;
  for (const dvec3& p : pts) {
    const double w = -std::log(std::max(u(rng), 1e-300));
    x += w * p, sum += w;
  }
  return x / sum;
}

}  // namespace

TEST(Occluders, PiecesTheMeshTilesWholeAndConvex) {
  // Every polygon surface is one occluder of its own area; the box gives its six faces.
  Scene scene = parseScene(twoRooms(), "two_rooms.json");
  Geometry g = buildGeometry(scene);
  std::vector<ConvexOccluder> occ = findMeshOccluders(g, 0.0);
  EXPECT_EQ(occ.size(), 6u + 6u + 1u + 6u);
  double floorArea = 0.0;
  for (const ConvexOccluder& o : occ) {
    EXPECT_NEAR(glm::length(o.normal), 1.0, 1e-12);
    for (const dvec3& x : o.polygon) EXPECT_NEAR(glm::dot(o.normal, x), o.offset, 1e-9);
    if (o.normal.y > 0.99 && std::abs(o.offset) < 1e-9) floorArea = o.area;  // the floor, facing up
  }
  EXPECT_NEAR(floorArea, 4.1 * 2.0, 1e-9);
  // A sphere's facets are not occluders (too many planes); the room still is.
  std::string withSphere = twoRooms();
  withSphere.insert(withSphere.rfind("]"), R"(, {"name": "ball", "material": "white", "sphere": {"radius": 0.3},
    "transform": {"translate": [1.0, 0.3, 1.0]}})");
  Geometry gs = buildGeometry(parseScene(withSphere, "sphere.json"));
  EXPECT_EQ(findMeshOccluders(gs, 0.0).size(), occ.size());
}

TEST(Occluders, AReceiverFoundHiddenHasEveryShadowRayBlocked) {
  // From each patch as the shooter, each receiving element that ShooterUmbra calls hidden: 64
  // segments between random points of the two hulls (the receiver's pushed off by Embree's
  // offset, as the rays start) are all blocked. Many are hidden (room B from room A's ceiling).
  Scene scene = parseScene(twoRooms(), "two_rooms.json");
  Geometry g = buildGeometry(scene);
  EmbreeScene embree(g);
  std::vector<ConvexOccluder> occ = findMeshOccluders(g, 0.0);
  std::mt19937_64 rng(7);
  size_t hidden = 0, pairs = 0, open = 0;
  for (uint32_t p = 0; p < g.patches.size(); p += 3) {
    const Patch& sp = g.patches[p];
    std::vector<dvec3> shooter(sp.corner, sp.corner + sp.cornerCount);
    ShooterUmbra umbra(occ, shooter, g.diagonal, 16);
    for (uint32_t j = 0; j < g.elements.size(); j += 5) {
      const Element& e = g.elements[j];
      if (glm::dot(sp.normal, e.centroid - sp.centroid) <= 0.0) continue;
      ++pairs;
      std::vector<dvec3> rp = elementPoints(g, e, embree.offset());
      if (!umbra.hides(rp)) continue;
      ++hidden;
      std::vector<WorldRay> rays;
      for (int k = 0; k < 64; ++k) {
        const dvec3 x = pointIn(rp, rng), y = pointIn(shooter, rng), d = y - x;
        const double len = glm::length(d);
        rays.push_back({x, d / len, len - embree.offset()});
      }
      std::vector<uint8_t> blocked(rays.size());
      embree.occluded(rays, blocked);
      for (uint8_t b : blocked) open += b ? 0 : 1;
    }
  }
  std::printf("occluders: %zu of %zu shooter-receiver pairs hidden, %zu rays of theirs open\n", hidden, pairs, open);
  EXPECT_EQ(open, 0u);
  EXPECT_GT(hidden, pairs / 5);
  EXPECT_LT(hidden, pairs);
}

TEST(Occluders, RowsAndDirectLightAreBitwiseThoseOfCastingEveryRay) {
  Scene scene = parseScene(twoRooms(), "two_rooms.json");
  Geometry g = buildGeometry(scene);
  RaycastOptions on, off;
  off.occluderCulling = false;
  RaycastSource a(g, on), b(g, off);
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < g.patches.size(); p += 4) req.push_back({p, 100 + p});
  std::vector<SparseRow> ra(req.size()), rb(req.size());
  a.computeRows(req, ra);
  b.computeRows(req, rb);
  for (size_t s = 0; s < req.size(); ++s) {
    EXPECT_EQ(ra[s].element, rb[s].element) << "shooter " << req[s].patch;
    EXPECT_EQ(ra[s].factor, rb[s].factor) << "shooter " << req[s].patch;
  }
  EXPECT_GT(a.receiversCulled(), 1000u);
  EXPECT_EQ(b.receiversCulled(), 0u);

  DirectLightOptions don, doff;
  doff.occluderCulling = false;
  DirectLight la(scene, g, a.embree(), don), lb(scene, g, b.embree(), doff);
  uint64_t raysOn = 0, raysOff = 0;
  for (const Element& e : g.elements) {
    const dvec3 ha = la.irradiance(e.centroid, e.normal, e.surface, &raysOn);
    const dvec3 hb = lb.irradiance(e.centroid, e.normal, e.surface, &raysOff);
    ASSERT_EQ(ha, hb) << "element at " << e.centroid.x << " " << e.centroid.y << " " << e.centroid.z;
  }
  std::printf("occluders: direct light %llu rays against %llu\n", (unsigned long long)raysOn, (unsigned long long)raysOff);
  EXPECT_LT(raysOn, raysOff * 9 / 10);
}
