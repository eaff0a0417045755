// The patch draw (raster/patch_draw.h, solver.hemicube_patch_draw): planar grid patches drawn as
// 2 triangles, the element found per fragment by inverting the patch's bilinear map. Which
// patches qualify is checked on the CPU; the item buffers against those of the element
// triangles on lavapipe, pixel for pixel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <glm/common.hpp>

#include "hemicube_source.h"
#include "mesh/geometry.h"
#include "patch_draw.h"
#include "scene/scene.h"

#include "raster/item_buffers.h"
#include "raster/raster_device.h"
#include "test_support.h"

using namespace rad;
using testing_support::scenePath;

namespace {

// One planar quad far from a parallelogram (a trapezoid with a slanted side), cut into
// `cells` x `cells` elements of one patch, seen from above by a small emitter facing it.
const char* kSkewQuad = R"({"materials": {"m": {"reflectance": [0.5, 0.5, 0.5]},
      "lamp": {"reflectance": [0, 0, 0], "emission": [1, 1, 1]}},
    "surfaces": [
      {"name": "skew", "material": "m", "polygon": [[0,0,0],[0.5,0,3],[3,0,2],[4,0,0]]},
      {"name": "lamp", "material": "lamp", "polygon": [[1.5,1,1],[2,1,1],[2,1,1.5],[1.5,1,1.5]]}],
    "solver": {"patch_size": 10, "element_size": 0.5}})";

// The same quad two-sided (its reversed copy lists its elements column by column), lit from
// above and below.
std::string twoSidedSkewQuad() {
  std::string s = kSkewQuad;
  s.replace(s.find("\"polygon\": [[0,0,0]"), 0, "\"two_sided\": true, ");
  s.replace(s.find("]}],"), 4, R"(]}, {"name": "lamp2", "material": "lamp",
      "polygon": [[1.5,-1,1],[1.5,-1,1.5],[2,-1,1.5],[2,-1,1]]}],)");
  return s;
}

std::map<std::string, std::pair<size_t, size_t>> drawablePerSurface(const Scene& scene, const Geometry& geo) {
  std::map<std::string, std::pair<size_t, size_t>> out;  // name -> (drawn whole, patches)
  for (uint32_t p = 0; p < geo.patches.size(); ++p) {
    auto& c = out[scene.surfaces[geo.patches[p].surface].name];
    c.first += planarGrid(geo, p).has_value();
    ++c.second;
  }
  return out;
}

}  // namespace

TEST(PatchDraw, PlanarGridPatchesAreDrawnWholeAndTwistedCurvedOrTriangularOnesAreNot) {
  // Cornell box: every patch of the flat walls, the light and the blocks is a planar grid of
  // 4 x 4 elements; the left wall is twisted (its corners are 1.5e-3 of its size off a plane).
  Scene cornell = loadScene(scenePath("cornell_box.json"));
  Geometry geo = buildGeometry(cornell);
  for (const auto& [name, c] : drawablePerSurface(cornell, geo)) {
    std::printf("%-12s %zu of %zu patches drawn whole\n", name.c_str(), c.first, c.second);
    EXPECT_EQ(c.first, name == "left_wall" ? 0 : c.second) << name;
  }
  for (uint32_t p = 0; p < geo.patches.size(); ++p)
    if (auto g = planarGrid(geo, p)) {
      EXPECT_EQ(g->nu * g->nv, geo.patches[p].elementCount);
      EXPECT_EQ(geo.elements[geo.patches[p].firstElement].vertex[0], g->corner[0]);
      EXPECT_EQ(geo.elements[geo.patches[p].firstElement + g->nu - 1].vertex[1], g->corner[1]);
    }
  // The whole list: 2 triangles per drawn patch, the others' element triangles, each once.
  DrawTriangles list = drawTriangles(geo, true), plain = drawTriangles(geo, false);
  EXPECT_EQ(plain.corners, geo.triangles);
  EXPECT_EQ(plain.tag, geo.triangleElement);
  size_t whole = 0, elementTriangles = 0;
  for (uint32_t p = 0; p < geo.patches.size(); ++p)
    if (planarGrid(geo, p)) {
      ++whole;
    } else {
      elementTriangles += 2 * geo.patches[p].elementCount;
    }
  EXPECT_EQ(list.patches.size(), whole);
  EXPECT_EQ(list.count(), 2 * whole + elementTriangles);

  // The sphere and torus primitives are faceted: their quad facets (lat-long trapezoids) are
  // planar and drawn whole, the sphere's 2 x 32 triangles at the poles are not; nor is any
  // triangle patch.
  Scene curved = loadScene(scenePath("thesis_sphere_torus.json"));
  Geometry cg = buildGeometry(curved);
  for (const auto& [name, c] : drawablePerSurface(curved, cg)) {
    std::printf("%-12s %zu of %zu patches drawn whole\n", name.c_str(), c.first, c.second);
    if (name == "sphere") EXPECT_EQ(c.first, c.second - 64) << name;
    if (name == "torus") EXPECT_EQ(c.first, c.second) << name;
  }
  Scene tri = parseScene(R"({"materials": {"m": {"reflectance": [0.5, 0.5, 0.5]}},
      "surfaces": [{"name": "t", "material": "m", "polygon": [[0,0,0],[1,0,0],[0,0,1]]}],
      "solver": {"patch_size": 0.5, "element_size": 0.25}})", "tri.json");
  Geometry tg = buildGeometry(tri);
  for (uint32_t p = 0; p < tg.patches.size(); ++p) EXPECT_FALSE(planarGrid(tg, p)) << p;
  // Both sides of a two-sided quad, the back one transposed.
  Geometry two = buildGeometry(parseScene(twoSidedSkewQuad(), "skew2.json"));
  size_t transposed = 0, whole2 = 0;
  for (uint32_t p = 0; p < two.patches.size(); ++p)
    if (auto g = planarGrid(two, p)) {
      ++whole2;
      transposed += g->transposed;
    }
  EXPECT_EQ(whole2, 2u);  // the skew quad's two sides; the lamps are one element each
  EXPECT_EQ(transposed, 1u);
  // A grid point moved off the plane by 1e-4 of the patch: not drawn whole.
  Scene skew = parseScene(kSkewQuad, "skew.json");
  Geometry sg = buildGeometry(skew);
  ASSERT_TRUE(planarGrid(sg, 0));
  sg.vertices[sg.elements[10].vertex[2]].y += 1e-4 * 5;
  EXPECT_FALSE(planarGrid(sg, 0));
}

namespace {

using Items = RenderedItems;

Items render(const Geometry& geo, uint32_t R, bool patchDraw, const std::vector<ShooterRequest>& req,
             bool cull = true, bool indexed = true) {
  HemicubeOptions ho;
  ho.resolution = R;
  ho.patchDraw = patchDraw;
  ho.cull = cull;
  ho.indexed = indexed;
  Items out = renderItems(geo, ho, req);
  EXPECT_EQ(out.counters["patches_drawn_whole"], out.patchDraws);
  return out;
}

// Element boxes, and whether two of them touch (within 1e-6 of the scene): where a pixel centre
// lies within rounding of a shared edge, either side may take it.
struct Boxes {
  std::vector<glm::dvec3> lo, hi;
  double eps = 0.0;
  explicit Boxes(const Geometry& geo) : eps(1e-6 * geo.diagonal) {
    for (const Element& e : geo.elements) {
      glm::dvec3 a(1e300), b(-1e300);
      for (uint32_t k = 0; k < e.vertexCount; ++k) {
        a = glm::min(a, geo.vertices[e.vertex[k]]);
        b = glm::max(b, geo.vertices[e.vertex[k]]);
      }
      lo.push_back(a);
      hi.push_back(b);
    }
  }
  bool touch(uint32_t a, uint32_t b) const {
    for (int k = 0; k < 3; ++k)
      if (lo[a][k] > hi[b][k] + eps || lo[b][k] > hi[a][k] + eps) return false;
    return true;
  }
};

}  // namespace

TEST(PatchDraw, ItemBuffersAreThoseOfTheElementTrianglesButWithinRoundingOfElementEdges) {
  // The same ids pixel for pixel, except where a pixel centre lies within rounding of an edge
  // between two elements (the rasterizer decides those from snapped, differently split edges,
  // the patch draw from the float inverse map): such pixels take a neighbour's id, one whose
  // element touches the other, or a back face next to it ("no element"). Bounded at 2e-3 of the
  // covered pixels, and those without a touching pair at 1e-5 (measured on lavapipe: 3.9e-4 and
  // 0 at R 128, 8.7e-5 and 1.3e-7 at R 512 on the Cornell box; 1e-5 and 0 on the skew quad,
  // where an affine (u, v), the twist g dropped, gets 60% of the pixels wrong; 2.4e-4 and 4e-7
  // on the faceted sphere and torus; 1.05e-3 and 5.5e-6 on scale_100k, whose small elements put
  // more edges under each pixel).
  struct Case {
    Scene scene;
    uint32_t R;
  };
  std::vector<Case> cases;
  cases.push_back({loadScene(scenePath("cornell_box.json")), 128});
  cases.push_back({loadScene(scenePath("cornell_box.json")), 512});
  cases.push_back({parseScene(kSkewQuad, "skew.json"), 256});
  cases.push_back({parseScene(twoSidedSkewQuad(), "skew2.json"), 256});
  cases.push_back({loadScene(scenePath("thesis_sphere_torus.json")), 192});
  cases.push_back({loadScene(scenePath("scale/scale_100k.json")), 128});
  for (const Case& c : cases) {
    Geometry geo = buildGeometry(c.scene);
    std::vector<ShooterRequest> req;
    const uint32_t step = std::max<uint32_t>(1, uint32_t(geo.patches.size() / 24));
    for (uint32_t p = 0; p < geo.patches.size(); p += step) req.push_back({p, 700 + p});
    Items plain = render(geo, c.R, false, req), whole = render(geo, c.R, true, req);
    ASSERT_EQ(plain.patchDraws, 0u);
    ASSERT_GT(whole.patchDraws, 0u);
    ASSERT_EQ(plain.items.size(), whole.items.size());
    const Boxes boxes(geo);
    size_t covered = 0, differ = 0, apart = 0;
    for (size_t i = 0; i < plain.items.size(); ++i) {
      const uint32_t a = plain.items[i], b = whole.items[i];
      covered += a != RAD_NO_ELEMENT;
      if (a == b) continue;
      ++differ;
      const bool far = a == RAD_NO_ELEMENT || b == RAD_NO_ELEMENT || !boxes.touch(a, b);
      apart += far;
    }
    std::printf("%-10s R %4u: %zu hemicubes, %u patches whole, triangles drawn %llu -> %llu, %zu of %zu covered "
                "pixels differ (%.2e), %zu of them between elements that do not touch or with none\n",
                c.scene.file.c_str(), c.R, req.size(), whole.patchDraws,
                (unsigned long long)plain.counters["triangles_drawn"],
                (unsigned long long)whole.counters["triangles_drawn"], differ, covered, double(differ) / covered, apart);
    EXPECT_GT(covered, plain.items.size() / 10);
    EXPECT_LE(double(differ), 2e-3 * double(covered)) << c.scene.file;
    EXPECT_LE(double(apart), 1e-5 * double(covered)) << c.scene.file;
    EXPECT_LT(whole.counters["triangles_drawn"], plain.counters["triangles_drawn"]);
  }
}

TEST(PatchDraw, CullingOrIndexingTheWholePatchesChangesNoPixel) {
  // Clusters, normal cones and merged runs over the patch draw's list: the item buffers are
  // bitwise those of every face drawing every triangle of it, and those of the plain
  // (non-indexed) list (as culling_test.cpp checks for the element triangles), on the Cornell box (eyes on their own walls, patches reaching out of
  // the frustum, which the culler keeps as draws of their own) and the faceted sphere and torus
  // (closed solids: back-face culled clusters).
  const std::vector<std::pair<const char*, std::vector<Override>>> scenes = {
      {"cornell_box.json", {}},
      {"thesis_sphere_torus.json", {}},
  };
  for (const auto& [file, overrides] : scenes) {
    Geometry geo = buildGeometry(loadScene(scenePath(file), overrides));
    std::vector<ShooterRequest> req;
    const uint32_t step = std::max<uint32_t>(1, uint32_t(geo.patches.size() / 16));
    for (uint32_t p = 0; p < geo.patches.size(); p += step) req.push_back({p, 300 + p});
    Items all = render(geo, 128, true, req, false), culled = render(geo, 128, true, req, true),
          plain = render(geo, 128, true, req, true, false);
    ASSERT_GT(culled.patchDraws, 0u);
    size_t differ = 0, differPlain = 0;
    for (size_t i = 0; i < all.items.size(); ++i) {
      differ += all.items[i] != culled.items[i];
      differPlain += plain.items[i] != culled.items[i];
    }
    EXPECT_EQ(differPlain, 0u) << file;
    std::printf("%s: %llu of %llu triangles drawn with culling, %llu draws, %zu pixels differ\n", file,
                (unsigned long long)culled.counters["triangles_drawn"], (unsigned long long)all.counters["triangles_drawn"],
                (unsigned long long)culled.counters["draw_commands"], differ);
    EXPECT_EQ(differ, 0u) << file;
    EXPECT_LT(culled.counters["triangles_drawn"], all.counters["triangles_drawn"]) << file;
  }
}
