// Per-face cluster culling (compute/cull_kernel.h, HemicubeSource's `cull`): each hemicube face
// draws only the triangle clusters whose boxes reach into its frustum. It must change nothing
// but the work: the item buffers are bitwise those of drawing every triangle in every face,
// on scenes where the eye sits inside cluster boxes (a shooter's own surface, curved meshes),
// at shared walls and contacts (skirts are culled too), and at small and large R.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "closed_solids.h"
#include "cull_kernel.h"
#include "base/error.h"
#include "mesh/geometry.h"
#include "hemicube_source.h"
#include "occluders.h"
#include "scene/scene.h"

#include "test_support.h"
#include "raster/item_buffers.h"
#include "raster/raster_device.h"

using namespace rad;
using testing_support::scenePath;

TEST(Clusters, CoverEveryTriangleOnceInOrderCutAtGroupsWithBoxesHoldingTheirVertices) {
  // 10 triangles in groups 0 0 0 1 1 1 1 1 2 2, at most 3 per cluster:
  // [0,3) [3,6) [6,8) [8,10).
  std::vector<glm::vec3> pos;
  for (int t = 0; t < 10; ++t)
    for (int k = 0; k < 3; ++k) pos.push_back({float(t), float(k * t), -float(k)});
  std::vector<uint32_t> group = {0, 0, 0, 1, 1, 1, 1, 1, 2, 2};
  auto c = vk::makeClusters(pos, group, 3);
  ASSERT_EQ(c.size(), 4u);
  const uint32_t first[] = {0, 3, 6, 8}, count[] = {3, 3, 2, 2};
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(c[i].firstVertex, 3 * first[i]) << i;
    EXPECT_EQ(c[i].vertexCount, 3 * count[i]) << i;
    for (uint32_t v = c[i].firstVertex; v < c[i].firstVertex + c[i].vertexCount; ++v)
      for (int a = 0; a < 3; ++a) {
        EXPECT_LE(c[i].boxMin[a], pos[v][a]);
        EXPECT_GE(c[i].boxMax[a], pos[v][a]);
      }
  }
  EXPECT_EQ(c[1].boxMin.x, 3.0f);
  EXPECT_EQ(c[1].boxMax.y, 10.0f);  // triangle 5, vertex 2: y = 2 * 5
  EXPECT_THROW(vk::makeClusters(pos, std::vector<uint32_t>(9, 0), 3), RuntimeError);
}

namespace {

// Clusters of 1 to 3 triangles whose boxes lie in front of an eye at the origin looking along
// +z ('i'), behind it ('o'), or in front but reaching sideways far out of the frustum ('a':
// lavapipe may clip it, so it is drawn alone). Seen looking along -z, 'o' is in front instead.
std::vector<gpu::CullCluster> stateClusters(const std::string& states) {
  std::vector<gpu::CullCluster> out;
  uint32_t vertex = 0;
  for (size_t k = 0; k < states.size(); ++k) {
    gpu::CullCluster c{};
    const float z = states[k] == 'o' ? -5.0f : 4.0f, x1 = states[k] == 'a' ? 20.0f : 0.5f;
    c.boxMin = {-0.5f, -0.5f, z, 0.0f};
    c.boxMax = {x1, 0.5f, z + 1.0f, 0.0f};
    c.cone.w = float(CULL_NO_CONE);
    c.firstVertex = vertex;
    c.vertexCount = 3 * uint32_t(1 + k % 3);
    vertex += c.vertexCount;
    out.push_back(c);
  }
  return out;
}

// What the kernel must write for a view that keeps the clusters whose state is in `kept`:
// one command per run of consecutive kept clusters, a clipped one ('a') a command of its own.
std::vector<uint32_t> mergedRuns(const std::string& states, const std::vector<gpu::CullCluster>& c,
                                 const std::string& kept, uint32_t view, bool indexed) {
  std::vector<uint32_t> words;
  bool open = false;
  for (size_t k = 0; k < states.size(); ++k) {
    const bool keep = kept.find(states[k]) != std::string::npos, alone = states[k] == 'a';
    if (keep && open && !alone && states[k - 1] != 'a') {
      words[words.size() - (indexed ? 5 : 4)] += c[k].vertexCount;
      continue;
    }
    open = keep;
    if (!keep) continue;
    words.insert(words.end(), {c[k].vertexCount, 1u, c[k].firstVertex});
    if (indexed) words.push_back(0u);
    words.push_back(view);
  }
  return words;
}

}  // namespace

TEST(Culling, RunsOfKeptClustersAreOneDrawCommandAndClustersThatMayBeClippedStayAlone) {
  ASSERT_TRUE(device().indirectCulling) << device().deviceName << " lacks indirect draw counts: culling untested";
  // 700 clusters, random states, then runs that cross what were the kernel's chunk boundaries
  // (128 clusters a step), end or begin at them, and a clipped cluster at a chunk's last lane.
  std::mt19937 rng(7);
  std::string states;
  for (int k = 0; k < 600; ++k) states += "iiiiiooooa"[rng() % 10];
  states.replace(120, 20, "iiiiiiiiiiiiiiiiiiii");
  states[255] = 'a';
  states[256] = 'i';
  states.replace(380, 8, "iiiioooo");
  states.replace(508, 8, "ooooiiii");
  states += std::string(100, 'i');  // to the end, across the last chunk boundary
  const std::vector<gpu::CullCluster> clusters = stateClusters(states);
  vk::Buffer views = vk::createBuffer(device(), 2 * sizeof(FaceProjection), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                      vk::Memory::Upload);
  auto* v = static_cast<FaceProjection*>(views.mapped);
  v[0] = {{0, 0, 0, 0.01f}, {1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  v[1] = {{0, 0, 0, 0.01f}, {-1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, -1, 0}};
  // Both kernels (a workgroup per view, an invocation per view) write the same words.
  using Kernel = vk::ClusterCuller::Kernel;
  for (Kernel kernel : {Kernel::WorkgroupPerView, Kernel::InvocationPerView}) {
    for (bool indexed : {false, true}) {
      vk::ClusterCuller culler(device(), {clusters}, 2, views, {indexed}, kernel);
      vk::Submission s = vk::createSubmission(device());
      vk::begin(device(), s);
      culler.record(s.cmd, 2);
      vk::submitAndWait(device(), s);
      const std::vector<uint32_t> front = culler.commandWords(0, 0), back = culler.commandWords(0, 1);
      const int k = int(kernel);
      EXPECT_EQ(front, mergedRuns(states, clusters, "ia", 0, indexed)) << "indexed " << indexed << " kernel " << k;
      EXPECT_EQ(back, mergedRuns(states, clusters, "o", 1, indexed)) << "indexed " << indexed << " kernel " << k;
      const size_t words = indexed ? 5 : 4, commands = (front.size() + back.size()) / words;
      EXPECT_EQ(culler.commandsWritten(0), commands);
      std::printf("%zu clusters, indexed %d: %zu draw commands for 2 views\n", states.size(), int(indexed), commands);
    }
  }
}

TEST(Culling, BothKernelsDropClustersWhollyInAnOccludersShadowAndKeepThoseThatReachOut) {
  ASSERT_TRUE(device().indirectCulling) << device().deviceName << " lacks indirect draw counts: culling untested";
  // An eye at the origin looking along -z at a 1 x 1 square at z = -1 facing it; clusters
  // behind it well inside its shadow ('h', dropped), behind it but reaching past its shadow by
  // 8% ('e'), in front of it ('f') and reaching up to its plane ('p'): all but 'h' kept.
  const std::string states = "hefphhphfe";
  std::vector<gpu::CullCluster> clusters;
  uint32_t vertex = 0;
  for (char s : states) {
    gpu::CullCluster c{};
    c.boxMin = s == 'h' ? glm::vec4(-0.5f, -0.5f, -3, 0) : s == 'e' ? glm::vec4(0.5f, -0.5f, -3, 0)
             : s == 'f' ? glm::vec4(-0.1f, -0.1f, -0.9f, 0) : glm::vec4(-0.3f, -0.3f, -2, 0);
    c.boxMax = s == 'h' ? glm::vec4(0.5f, 0.5f, -2.5f, 0) : s == 'e' ? glm::vec4(1.35f, 0.5f, -2.5f, 0)
             : s == 'f' ? glm::vec4(0.1f, 0.1f, -0.8f, 0) : glm::vec4(0.3f, 0.3f, -1, 0);
    c.cone.w = float(CULL_NO_CONE);
    // Its triangles face the eye, in the plane through the box's centre (none seen edge-on).
    c.planes = {0, 0, 1, 1};
    c.planeSpan = {0, 0, 0, glm::length(glm::vec3(c.boxMax - c.boxMin))};
    c.firstVertex = vertex;
    c.vertexCount = 3;
    vertex += 3;
    clusters.push_back(c);
  }
  vk::Buffer views = vk::createBuffer(device(), sizeof(FaceProjection), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                      vk::Memory::Upload);
  auto* v = static_cast<FaceProjection*>(views.mapped);
  v[0] = {{0, 0, 0, 0.01f}, {-1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, -1, 0}};
  Occluder square;
  square.corners = {{-0.5f, -0.5f, -1}, {0.5f, -0.5f, -1}, {0.5f, 0.5f, -1}, {-0.5f, 0.5f, -1}};
  square.normal = {0, 0, 1};
  square.offset = -1;
  vk::Buffer sets = vk::createBuffer(device(), sizeof(gpu::CullOccluderSet), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                     vk::Memory::Upload);
  *static_cast<gpu::CullOccluderSet*>(sets.mapped) = pickOccluders({&square, 1}, v[0], 0.5f / 64);
  ASSERT_EQ(static_cast<gpu::CullOccluderSet*>(sets.mapped)->count, 1u);
  using Kernel = vk::ClusterCuller::Kernel;
  for (Kernel kernel : {Kernel::WorkgroupPerView, Kernel::InvocationPerView}) {
    vk::ClusterCuller culler(device(), {clusters}, 1, views, {false}, kernel, &sets, 1);
    vk::Submission s = vk::createSubmission(device());
    vk::begin(device(), s);
    culler.record(s.cmd, 1);
    vk::submitAndWait(device(), s);
    EXPECT_EQ(culler.commandWords(0, 0), mergedRuns(states, clusters, "efp", 0, false)) << int(kernel);
    EXPECT_EQ(culler.clustersOccluded(0), 4u) << int(kernel);
  }
}

namespace {

using Items = RenderedItems;

Items render(const Geometry& geo, uint32_t R, bool cull, const std::vector<ShooterRequest>& req,
             uint64_t cullCommandBytes = HemicubeOptions{}.cullCommandBytes, uint32_t* clusters = nullptr,
             bool backfaceCull = true, bool indexed = true) {
  HemicubeOptions ho;
  ho.indexed = indexed;
  ho.resolution = R;
  ho.cull = cull;
  ho.backfaceCull = backfaceCull;
  ho.cullCommandBytes = cullCommandBytes;
  Items out = renderItems(geo, ho, req);
  if (clusters) *clusters = out.clusters;
  return out;
}

}  // namespace

TEST(Culling, FacesDrawFewerTrianglesAndTheItemBuffersAreBitwiseThoseOfDrawingEverything) {
  ASSERT_TRUE(device().indirectCulling) << device().deviceName << " lacks indirect draw counts: culling untested";
  struct Case {
    const char* file;
    std::vector<Override> overrides;
    uint32_t R;
    double maxDrawn;  // triangles drawn / triangles in every face, at most
  };
  // Measured on lavapipe: 30.5%, 30.5%, 38.5%, 39.0%, 27.3%, 29.6% drawn (22% on the shipped
  // Cornell mesh; the sphere and torus 47.2% before their back faces were culled too); the
  // limits leave about a quarter of margin. Cornell box, rooms sharing a zero-thickness wall
  // and boxes in contact (skirts in play), the sphere and torus (curved meshes, eyes inside
  // cluster boxes, closed solids), a tiny lamp over a huge floor.
  const std::vector<Case> cases = {
      {"cornell_box.json", {{"solver.patch_size", 120}, {"solver.element_size", 30}}, 64, 0.4},
      {"cornell_box.json", {{"solver.patch_size", 120}, {"solver.element_size", 30}}, 256, 0.4},
      {"hard/two_rooms_shared_wall.json", {}, 64, 0.5},
      {"hard/contact.json", {}, 64, 0.5},
      {"thesis_sphere_torus.json", {{"solver.patch_size", 100}, {"solver.element_size", 50}}, 32, 0.6},
      {"hard/tiny_lamp_huge_floor.json", {}, 64, 0.4},
  };
  for (const Case& c : cases) {
    Scene scene = loadScene(scenePath(c.file), c.overrides);
    Geometry geo = buildGeometry(scene);
    std::vector<ShooterRequest> req;
    const uint32_t step = std::max<uint32_t>(1, uint32_t(geo.patches.size() / 24));
    for (uint32_t p = 0; p < geo.patches.size(); p += step) req.push_back({p, 1000 + p});
    Items all = render(geo, c.R, false, req), culled = render(geo, c.R, true, req);
    ASSERT_FALSE(all.culled);
    ASSERT_TRUE(culled.culled) << c.file;
    ASSERT_EQ(all.items.size(), size_t(5) * req.size() * c.R * c.R);
    size_t differ = 0;
    for (size_t i = 0; i < all.items.size(); ++i) differ += all.items[i] != culled.items[i];
    const double drawn = double(culled.counters["triangles_drawn"]) / double(culled.counters["triangles_unculled"]);
    std::printf("%-32s R %4u: %zu hemicubes, %zu triangles, %.1f%% of them drawn per face, %zu pixels differ\n",
                c.file, c.R, req.size(), geo.triangleCount(), 100 * drawn, differ);
    EXPECT_EQ(differ, 0u) << c.file << " R " << c.R;
    EXPECT_EQ(all.counters["triangles_drawn"], all.counters["triangles_unculled"]);
    EXPECT_EQ(culled.counters["triangles_unculled"], all.counters["triangles_unculled"]);
    EXPECT_LE(drawn, c.maxDrawn) << c.file;
    EXPECT_GT(culled.counters["triangles_drawn"], 0u);
    for (size_t k = 0; k < req.size(); ++k) {
      EXPECT_EQ(all.rows[k].element, culled.rows[k].element) << c.file << " row " << k;
      EXPECT_EQ(all.rows[k].factor, culled.rows[k].factor) << c.file << " row " << k;
    }
  }
}

TEST(Culling, IndexedTrianglesSharingVerticesGiveTheItemBuffersOfTheTriangleList) {
  // Same triangles, same corners in the same order, the element id from the first corner: the
  // item buffers are bitwise those of the plain list, culled or not. Quads (Cornell box, a
  // box in contact) and triangle grids and curved meshes (sphere, torus), where a grid point
  // is the first corner of several elements.
  const std::vector<std::pair<const char*, std::vector<Override>>> scenes = {
      {"cornell_box.json", {{"solver.patch_size", 120}, {"solver.element_size", 30}}},
      {"hard/contact.json", {}},
      {"thesis_sphere_torus.json", {{"solver.patch_size", 100}, {"solver.element_size", 50}}},
  };
  for (const auto& [file, overrides] : scenes) {
    Geometry geo = buildGeometry(loadScene(scenePath(file), overrides));
    std::vector<ShooterRequest> req;
    const uint32_t step = std::max<uint32_t>(1, uint32_t(geo.patches.size() / 16));
    for (uint32_t p = 0; p < geo.patches.size(); p += step) req.push_back({p, 500 + p});
    const uint64_t budget = HemicubeOptions{}.cullCommandBytes;
    for (bool cull : {false, true}) {
      Items plain = render(geo, 64, cull, req, budget, nullptr, true, false);
      Items indexed = render(geo, 64, cull, req, budget, nullptr, true, true);
      size_t differ = 0;
      for (size_t i = 0; i < plain.items.size(); ++i) differ += plain.items[i] != indexed.items[i];
      EXPECT_EQ(differ, 0u) << file << " cull " << cull;
      EXPECT_EQ(plain.items.size(), size_t(5) * req.size() * 64 * 64);
      EXPECT_EQ(plain.counters["triangles_drawn"], indexed.counters["triangles_drawn"]) << file;
    }
  }
}

TEST(Culling, ClustersGrowToFitTheCommandBudgetAndTooSmallABudgetDrawsEverything) {
  // Meshes of millions of triangles would need more draw commands per batch than the budget
  // (cullCommandBytes) allows; the clusters then grow (64, 128, 256 ... triangles) until they
  // fit, and where not even one cluster per surface fits, every face draws everything. Here
  // the budget is cut to a third of the clusters the Cornell box needs, then to less than its
  // surfaces: item buffers bitwise those of drawing everything in both cases.
  Scene scene = loadScene(scenePath("cornell_box.json"), {{"solver.patch_size", 120}, {"solver.element_size", 30}});
  Geometry geo = buildGeometry(scene);
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < geo.patches.size(); p += 8) req.push_back({p, 500 + p});
  const uint64_t perCluster = uint64_t(5) * req.size() * sizeof(VkDrawIndexedIndirectCommand);  // indexed triangles
  uint32_t full = 0, grown = 0, none = 0;
  Items all = render(geo, 64, false, req);
  Items fine = render(geo, 64, true, req, HemicubeOptions{}.cullCommandBytes, &full);
  ASSERT_GT(full, 30u);
  const uint64_t fit = full / 3;
  Items coarse = render(geo, 64, true, req, fit * perCluster, &grown);
  Items off = render(geo, 64, true, req, 2 * perCluster, &none);  // 2 clusters: fewer than the surfaces
  auto drawn = [](const Items& i) {
    return double(i.counters.at("triangles_drawn")) / double(i.counters.at("triangles_unculled"));
  };
  std::printf("cornell 5056 triangles: %u clusters draw %.1f%%; budget for %llu: %u clusters draw %.1f%%; "
              "budget for 2: culling %s\n",
              full, 100 * drawn(fine), (unsigned long long)fit, grown, 100 * drawn(coarse), off.culled ? "on" : "off");
  ASSERT_TRUE(coarse.culled);
  EXPECT_LE(grown, fit);
  EXPECT_GT(grown, 0u);
  EXPECT_GT(drawn(coarse), drawn(fine)) << "larger clusters cull less";
  EXPECT_LT(drawn(coarse), 1.0);
  EXPECT_FALSE(off.culled);
  EXPECT_EQ(none, 0u);
  EXPECT_EQ(coarse.items, all.items);
  EXPECT_EQ(off.items, all.items);
  EXPECT_EQ(fine.items, all.items);
}

namespace {

// A room (an inward box: closed, but facing in) with furniture: a box on its floor with a
// sphere resting on it, a turned table top with a torus sunk a little into it, a two-sided box,
// a free-standing one-sided panel and a ceiling lamp; 28% of the triangles belong to closed
// solids.
Scene furnishedRoom() {
  return parseScene(R"({"materials": {"w": {"reflectance": [0.6, 0.6, 0.6]},
                                      "e": {"reflectance": [0, 0, 0], "emission": [5, 5, 5]}},
    "surfaces": [
      {"name": "room", "material": "w", "box": {"size": [4, 2.8, 5], "inward": true},
       "transform": {"translate": [0, 1.4, 0]}},
      {"name": "crate", "material": "w", "box": {"size": [1, 0.5, 1]}, "transform": {"translate": [0.8, 0.25, 0.5]}},
      {"name": "ball", "material": "w", "sphere": {"radius": 0.2}, "transform": {"translate": [0.8, 0.7, 0.5]}},
      {"name": "table", "material": "w", "box": {"size": [1.2, 0.05, 0.8]},
       "transform": {"rotate": {"axis": [0, 1, 0], "deg": 20}, "translate": [-0.8, 0.7, -0.5]}},
      {"name": "ring", "material": "w", "torus": {"major_radius": 0.3, "minor_radius": 0.08},
       "transform": {"translate": [-0.8, 0.8, -0.5]}},
      {"name": "glass", "material": "w", "box": {"size": [0.4, 0.4, 0.4]}, "two_sided": true,
       "transform": {"translate": [-1.2, 0.2, 1.5]}},
      {"name": "panel", "material": "w", "polygon": [[1.5, 0, -2], [1.5, 0, -1], [1.5, 1.5, -1], [1.5, 1.5, -2]]},
      {"name": "lamp", "material": "e", "polygon": [[-0.3, 2.79, -0.3], [0.3, 2.79, -0.3], [0.3, 2.79, 0.3], [-0.3, 2.79, 0.3]]}],
    "solver": {"patch_size": 0.5, "element_size": 0.25}})",
                    "furnished_room.json");
}

std::vector<glm::vec3> drawnPositions(const Geometry& geo) {
  std::vector<glm::vec3> pos;
  for (uint32_t v : geo.triangles) pos.push_back(glm::vec3(geo.vertices[v]));
  return pos;
}

std::vector<uint32_t> triangleSurfaces(const Geometry& geo) {
  std::vector<uint32_t> surface;
  for (uint32_t e : geo.triangleElement) surface.push_back(geo.elements[e].surface);
  return surface;
}

}  // namespace

TEST(ClosedSolids, AreTheOutwardWatertightPiecesBoxesSpheresToriAndTheFrontOfATwoSidedBox) {
  Scene scene = furnishedRoom();
  Geometry geo = buildGeometry(scene);
  const vk::ClusterSolids solids = closedSolids(drawnPositions(geo), triangleSurfaces(geo));
  ASSERT_EQ(solids.solid.size(), geo.triangleCount());
  // Per surface: does every triangle belong to a solid, does none?
  std::vector<size_t> in(scene.surfaces.size(), 0), all(scene.surfaces.size(), 0);
  std::vector<std::vector<uint32_t>> ids(scene.surfaces.size());
  for (size_t t = 0; t < geo.triangleCount(); ++t) {
    const uint32_t s = geo.elements[geo.triangleElement[t]].surface;
    ++all[s];
    if (solids.solid[t] != vk::ClusterSolids::kNoSolid) {
      ++in[s];
      ids[s].push_back(solids.solid[t]);
    }
  }
  for (size_t s = 0; s < scene.surfaces.size(); ++s)
    std::printf("%-6s %4zu triangles, %4zu in solids\n", scene.surfaces[s].name.c_str(), all[s], in[s]);
  auto named = [&](const std::string& n) {
    for (size_t s = 0; s < scene.surfaces.size(); ++s)
      if (scene.surfaces[s].name == n) return s;
    ADD_FAILURE() << n;
    return size_t(0);
  };
  for (const char* closed : {"crate", "ball", "table", "ring"}) EXPECT_EQ(in[named(closed)], all[named(closed)]) << closed;
  for (const char* open : {"room", "panel", "lamp"}) EXPECT_EQ(in[named(open)], 0u) << open;
  // The two-sided box: its outer copy is a solid, the reversed inner copy (facing in) is not.
  EXPECT_EQ(2 * in[named("glass")], all[named("glass")]);
  EXPECT_EQ(solids.boxMin.size(), 5u);
  for (size_t t = 0; t < geo.triangleCount(); ++t) {
    if (solids.solid[t] == vk::ClusterSolids::kNoSolid) continue;
    for (uint32_t k = 0; k < 3; ++k) {
      const glm::vec3 p(geo.vertices[geo.triangles[3 * t + k]]);
      for (int a = 0; a < 3; ++a) {
        EXPECT_LE(solids.boxMin[solids.solid[t]][a], p[a]);
        EXPECT_GE(solids.boxMax[solids.solid[t]][a], p[a]);
      }
    }
  }
  // Opened (one triangle gone), the ball is no solid.
  std::vector<glm::vec3> pos = drawnPositions(geo);
  size_t first = 0;
  while (geo.elements[geo.triangleElement[first]].surface != named("ball")) ++first;
  pos.erase(pos.begin() + 3 * first, pos.begin() + 3 * first + 3);
  std::vector<uint32_t> surface = triangleSurfaces(geo);
  surface.erase(surface.begin() + first);
  const vk::ClusterSolids opened = closedSolids(pos, surface);
  EXPECT_EQ(opened.boxMin.size(), 4u);
  EXPECT_EQ(opened.solid[first], vk::ClusterSolids::kNoSolid);
}

TEST(Culling, BackFacesOfClosedSolidsAreSkippedWithItemBuffersBitwiseThoseOfDrawingEverything) {
  // Back-face culling of closed solids on top of the frustum test: the furnished room (eyes on
  // the floor under and beside a box, on the box under a ball, on a table under a torus sunk
  // into it, inside cluster boxes and outside) and the thesis's sphere and torus. Measured on
  // lavapipe: back-face culling cuts the triangles drawn by 3.7% and 42.7% there (the room's
  // walls are most of the first; frustum alone: 38.5% and 47.8% of every face drawing
  // everything); the test asks for 2% and 30%. On the Cornell box (open blocks, no closed
  // solid) it changes nothing.
  struct Case {
    Scene scene;
    uint32_t R;
    double minCut;  // 1 - drawn with back-face culling / drawn with the frustum test alone, at least
  };
  std::vector<Case> cases;
  cases.push_back({furnishedRoom(), 64, 0.02});
  cases.push_back({loadScene(scenePath("thesis_sphere_torus.json"), {{"solver.patch_size", 100}, {"solver.element_size", 50}}),
                   48, 0.30});
  cases.push_back({loadScene(scenePath("cornell_box.json"), {{"solver.patch_size", 120}, {"solver.element_size", 30}}),
                   64, 0.0});
  for (const Case& c : cases) {
    Geometry geo = buildGeometry(c.scene);
    std::vector<ShooterRequest> req;
    const uint32_t step = std::max<uint32_t>(1, uint32_t(geo.patches.size() / 40));
    for (uint32_t p = 0; p < geo.patches.size(); p += step) req.push_back({p, 7000 + p});
    const uint64_t bytes = HemicubeOptions{}.cullCommandBytes;
    Items all = render(geo, c.R, false, req), frustum = render(geo, c.R, true, req, bytes, nullptr, false),
          backs = render(geo, c.R, true, req, bytes, nullptr, true);
    ASSERT_TRUE(backs.culled);
    size_t differ = 0;
    for (size_t i = 0; i < all.items.size(); ++i) differ += all.items[i] != backs.items[i];
    const double unculled = double(all.counters["triangles_unculled"]);
    const double f = frustum.counters["triangles_drawn"] / unculled, b = backs.counters["triangles_drawn"] / unculled;
    const std::string name = c.scene.file.substr(c.scene.file.find_last_of('/') + 1);
    std::printf("%-24s R %u: %zu hemicubes, %zu triangles: frustum %.1f%%, + back faces %.1f%% drawn (cut %.1f%%), "
                "%zu pixels differ\n",
                name.c_str(), c.R, req.size(), geo.triangleCount(), 100 * f, 100 * b, 100 * (1 - b / f), differ);
    EXPECT_EQ(differ, 0u) << c.scene.file;
    EXPECT_EQ(frustum.items, all.items) << c.scene.file;
    if (c.minCut > 0)
      EXPECT_LE(b, (1 - c.minCut) * f) << c.scene.file;
    else
      EXPECT_EQ(b, f) << c.scene.file << ": no closed solid, nothing more culled";
    for (size_t k = 0; k < req.size(); ++k) {
      EXPECT_EQ(all.rows[k].element, backs.rows[k].element) << c.scene.file << " row " << k;
      EXPECT_EQ(all.rows[k].factor, backs.rows[k].factor) << c.scene.file << " row " << k;
    }
  }
}

TEST(Culling, WhereTheSolidsClustersCannotFitTheBudgetTheFrustumTestAloneStays) {
  // Cones cut a solid's runs where its surface turns, so with solids the fewest clusters are
  // more than one per surface. A budget for exactly one per surface keeps frustum culling (no
  // back-face culling) instead of turning culling off; item buffers bitwise as ever.
  Scene scene = loadScene(scenePath("thesis_sphere_torus.json"), {{"solver.patch_size", 100}, {"solver.element_size", 50}});
  Geometry geo = buildGeometry(scene);
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < geo.patches.size(); p += 6) req.push_back({p, 300 + p});
  const std::vector<uint32_t> surface = triangleSurfaces(geo);
  const uint64_t surfaces = vk::makeClusters(drawnPositions(geo), surface, 1u << 30).size();
  const uint64_t perCluster = uint64_t(5) * req.size() * sizeof(VkDrawIndexedIndirectCommand);  // indexed triangles
  uint32_t clusters = 0;
  Items all = render(geo, 48, false, req);
  Items tight = render(geo, 48, true, req, surfaces * perCluster, &clusters);
  Items frustum = render(geo, 48, true, req, surfaces * perCluster, nullptr, false);
  ASSERT_TRUE(tight.culled);
  EXPECT_EQ(clusters, surfaces);
  EXPECT_EQ(tight.counters["triangles_drawn"], frustum.counters["triangles_drawn"]);
  EXPECT_LT(tight.counters["triangles_drawn"], all.counters["triangles_drawn"]);
  EXPECT_EQ(tight.items, all.items);
}

TEST(RasterFlush, DrawsHandedToTheRasterizerEveryFewHemicubesGiveBitwiseTheSameItemBuffers) {
  // HemicubeOptions::flushEvery: a batch's draws go in runs of k hemicubes, each flushed to the
  // rasterizer before the next is drawn. Each layer gets the same draws in the same order, so
  // the item buffers and rows must be those of one unflushed render pass, pixel for pixel, with
  // runs that divide the batch and runs that do not (11 hemicubes: k = 1, 4), on the Cornell
  // box drawn as the bake draws it (whole patches, culled) and boxes in contact (skirts).
  ASSERT_TRUE(device().timestamps) << device().deviceName << " has no timestamps: the flush is untested";
  const std::vector<std::pair<const char*, bool>> scenes = {{"cornell_box.json", true}, {"hard/contact.json", false}};
  for (const auto& [file, patchDraw] : scenes) {
    Geometry geo = buildGeometry(loadScene(scenePath(file)));
    std::vector<ShooterRequest> req;
    const uint32_t step = std::max<uint32_t>(1, uint32_t(geo.patches.size() / 11));
    for (uint32_t p = 0; p < geo.patches.size() && req.size() < 11; p += step) req.push_back({p, 700 + p});
    ASSERT_EQ(req.size(), 11u) << file;
    std::vector<uint32_t> reference;
    std::vector<SparseRow> referenceRows;
    for (uint32_t k : {0u, 1u, 4u}) {
      HemicubeOptions ho;
      ho.patchDraw = patchDraw;
      ho.keepItems = true;
      ho.batch = uint32_t(req.size());
      ho.flushEvery = k;
      HemicubeSource source(device(), geo, ho);
      std::vector<SparseRow> rows(req.size());
      source.computeRows(req, rows);
      // A flush after every run of a submission but its last (the first submission probes 2).
      if (k == 0) EXPECT_EQ(source.rasterFlushes(), 0u) << file;
      if (k == 1) EXPECT_EQ(source.rasterFlushes(), req.size() - source.submissions()) << file;
      if (k == 4) EXPECT_GE(source.rasterFlushes(), 1u) << file;
      if (k == 0) {
        reference = source.lastItems();
        referenceRows = rows;
        continue;
      }
      ASSERT_EQ(source.lastItems().size(), reference.size());
      size_t differ = 0;
      for (size_t i = 0; i < reference.size(); ++i) differ += source.lastItems()[i] != reference[i];
      EXPECT_EQ(differ, 0u) << file << " k " << k;
      for (size_t r = 0; r < rows.size(); ++r) {
        EXPECT_EQ(rows[r].element, referenceRows[r].element) << file << " k " << k << " row " << r;
        EXPECT_EQ(rows[r].factor, referenceRows[r].factor) << file << " k " << k << " row " << r;
      }
    }
  }
}

namespace {

// A unit square at z = 0 facing +z as two triangles, plus what a test adds.
std::vector<glm::vec3> square(float x0, float x1) {
  return {{x0, 0, 0}, {x1, 0, 0}, {x1, 1, 0}, {x0, 0, 0}, {x1, 1, 0}, {x0, 1, 0}};
}

}  // namespace

TEST(Occluders, AreConvexPlanarPiecesTiledWatertightThatCanHideSomething) {
  const glm::dvec3 lo(-1, -1, -1), hi(2, 2, 1);  // the scene's box reaches behind z = 0
  // Two squares side by side, one surface: one convex piece of 4 corners (the middle edge's
  // ends run straight through).
  std::vector<glm::vec3> p = square(0, 1), q = square(1, 2);
  p.insert(p.end(), q.begin(), q.end());
  std::vector<Occluder> o = findOccluders(p, std::vector<uint32_t>(4, 0), lo, hi, 1e-6);
  ASSERT_EQ(o.size(), 1u);
  EXPECT_EQ(o[0].corners.size(), 4u);
  EXPECT_NEAR(o[0].normal.z, 1.0, 1e-12);
  // Two surfaces: two pieces.
  EXPECT_EQ(findOccluders(p, std::vector<uint32_t>{0, 0, 1, 1}, lo, hi, 1e-6).size(), 2u);
  // The scene's box wholly in front: it hides nothing.
  EXPECT_TRUE(findOccluders(p, std::vector<uint32_t>(4, 0), glm::dvec3(-1, -1, 0), hi, 1e-6).empty());
  // A T-vertex where a piece meets itself around it: a 3 x 3 grid of squares whose middle one
  // has a vertex at (1.5, 1) on the edge it shares with the one below, which does not. Its
  // three unpaired edges make a second loop: the piece could crack there, so it is none. Without
  // the T-vertex the grid is one square of 4 corners.
  for (bool split : {false, true}) {
    std::vector<glm::vec3> g;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        const float x = float(i), y = float(j);
        if (split && i == 1 && j == 1) {
          for (glm::vec3 v : std::vector<glm::vec3>{{1, 1, 0}, {1.5f, 1, 0}, {1, 2, 0}, {1.5f, 1, 0}, {2, 1, 0},
                                                    {2, 2, 0}, {1.5f, 1, 0}, {2, 2, 0}, {1, 2, 0}})
            g.push_back(v);
          continue;
        }
        for (glm::vec3 v : std::vector<glm::vec3>{{x, y, 0}, {x + 1, y, 0}, {x + 1, y + 1, 0}, {x, y, 0},
                                                  {x + 1, y + 1, 0}, {x, y + 1, 0}})
          g.push_back(v);
      }
    const std::vector<Occluder> grid =
        findOccluders(g, std::vector<uint32_t>(g.size() / 3, 0), lo, glm::dvec3(4, 4, 1), 1e-6);
    EXPECT_EQ(grid.size(), split ? 0u : 1u) << split;
    if (!split && !grid.empty()) EXPECT_EQ(grid[0].corners.size(), 4u);
  }
  // An L of three squares: not convex.
  std::vector<glm::vec3> l = square(0, 1), l2 = square(1, 2), l3 = square(0, 1);
  for (glm::vec3& v : l3) v.y += 1;
  l.insert(l.end(), l2.begin(), l2.end());
  l.insert(l.end(), l3.begin(), l3.end());
  EXPECT_TRUE(findOccluders(l, std::vector<uint32_t>(6, 0), lo, hi, 1e-6).empty());
  // Bent out of its plane by more than the planarity (its triangles still within the
  // coplanarity that joins them): the right square's corner (2, 1) raised by 1e-5.
  std::vector<glm::vec3> b = p;
  b[8].z = b[10].z = 1e-5f;
  EXPECT_TRUE(findOccluders(b, std::vector<uint32_t>(4, 0), lo, hi, 1e-6).empty());
  // Picked where the eye is in front by more than twice the near distance and the polygon
  // reaches into the view's frustum; the edge planes hold the polygon's inside.
  auto view = [](glm::vec3 eye, float forward) {  // looking along z = forward, near 0.01
    return FaceProjection{{eye, 0.01f}, {1, 0, 0, 0}, {0, -forward, 0, 0}, {0, 0, forward, 0}};
  };
  const gpu::CullOccluderSet in = pickOccluders(o, view({1, 0.5f, 2}, -1), 0.0f);
  ASSERT_EQ(in.count, 1u);
  EXPECT_GT(in.occluders[0].plane.w, 1.99f);
  for (uint32_t j = 0; j < in.occluders[0].edges; ++j)
    EXPECT_LT(glm::dot(glm::vec3(in.occluders[0].edge[j]), glm::vec3(0, 0, -1)), 0.0f) << j;
  EXPECT_EQ(pickOccluders(o, view({1, 0.5f, 0.015f}, -1), 0.0f).count, 0u);  // too near
  EXPECT_EQ(pickOccluders(o, view({1, 0.5f, -2}, 1), 0.0f).count, 0u);      // behind it
  EXPECT_EQ(pickOccluders(o, view({1, 0.5f, 2}, 1), 0.0f).count, 0u);       // out of the frustum
  EXPECT_EQ(pickOccluders(o, view({9, 0.5f, 2}, -1), 0.0f).count, 0u);      // beside it: out of the frustum
}

namespace {

// Items rendered with culling and occlusion culling on, against drawing everything.
struct OcclusionRun {
  Items all, frustum, occluded;
};

OcclusionRun renderOcclusion(const Geometry& geo, uint32_t R, bool patchDraw, const std::vector<ShooterRequest>& req) {
  HemicubeOptions ho;
  ho.resolution = R;
  ho.patchDraw = patchDraw;
  OcclusionRun r;
  ho.cull = false;
  r.all = renderItems(geo, ho, req);
  ho.cull = true;
  ho.occlusionCull = false;
  r.frustum = renderItems(geo, ho, req);
  ho.occlusionCull = true;
  r.occluded = renderItems(geo, ho, req);
  return r;
}

}  // namespace

TEST(Culling, ClustersInOccludersShadowsAreSkippedWithItemBuffersBitwiseThoseOfDrawingEverything) {
  ASSERT_TRUE(device().indirectCulling) << device().deviceName << " lacks indirect draw counts: culling untested";
  // One room of the scale family (its furniture's box faces occlude: the bed, the shelf), three
  // rooms joined by doorways (walls between them, door reveals; eyes in the doorways, on the
  // walls beside them and on the walls, floor and ceiling near them, which see the wall pieces
  // at grazing angles), with the patches drawn as elements and whole (patch_draw.h: the
  // occluders are then pieces of 2-triangle patches), and the Cornell box (its outer walls hide
  // nothing; its blocks' faces do). Coarser elements than shipped, for time. Measured on
  // lavapipe: 4.9%, 22.7%, 24.7%, 14.0% and 3.7% fewer triangles drawn; the limits leave
  // about a third of margin.
  struct Case {
    const char* file;
    std::vector<Override> overrides;
    uint32_t R;
    bool patchDraw;
    double minCut;  // 1 - drawn with occlusion / drawn without, at least
  };
  const std::vector<Case> cases = {
      {"scale/scale_100k.json", {{"solver.element_size", 0.1}}, 64, false, 0.03},
      {"scale/scale_300k.json", {{"solver.element_size", 0.2}}, 64, false, 0.15},
      {"scale/scale_300k.json", {{"solver.element_size", 0.2}}, 256, false, 0.15},
      {"scale/scale_300k.json", {{"solver.element_size", 0.2}}, 64, true, 0.09},
      {"cornell_box.json", {{"solver.patch_size", 120}, {"solver.element_size", 30}}, 64, false, 0.02},
  };
  for (const Case& c : cases) {
    Scene scene = loadScene(scenePath(c.file), c.overrides);
    Geometry geo = buildGeometry(scene);
    // Every k-th patch and, in the scale scenes, every fifth patch of a door reveal, within
    // 0.6 of a doorway's middle (x = 4.05 or 8.15, z = 2.5) or within 0.3 of a wall with a door.
    std::vector<ShooterRequest> req;
    const bool scale = std::string(c.file).find("scale") != std::string::npos;
    const uint32_t step = std::max<uint32_t>(1, uint32_t(geo.patches.size() / 24));
    for (uint32_t p = 0; p < geo.patches.size(); ++p) {
      const glm::dvec3 at = geo.patches[p].centroid;
      const double dx = std::min(std::abs(at.x - 4.05), std::abs(at.x - 8.15));
      const bool door = dx < 0.6 && std::abs(at.z - 2.5) < 0.6;
      const bool nearWall = dx < 0.3 && dx > 0.06;
      const bool reveal = scene.surfaces[geo.patches[p].surface].name.find("reveal") != std::string::npos;
      if (p % step == 0 || (scale && (door || reveal || nearWall) && p % 5 == 0)) req.push_back({p, 900 + p});
    }
    const OcclusionRun r = renderOcclusion(geo, c.R, c.patchDraw, req);
    ASSERT_TRUE(r.occluded.culled) << c.file;
    size_t differ = 0;
    for (size_t i = 0; i < r.all.items.size(); ++i) differ += r.all.items[i] != r.occluded.items[i];
    const double f = double(r.frustum.counters.at("triangles_drawn")),
                 o = double(r.occluded.counters.at("triangles_drawn"));
    const double faces = 5.0 * double(req.size());
    std::printf("%-24s R %3u patch draw %d: %zu hemicubes, %zu triangles: a face draws %.0f, with occlusion %.0f (cut %.1f%%, "
                "%llu clusters occluded), %zu pixels differ\n",
                c.file, c.R, int(c.patchDraw), req.size(), geo.triangleCount(), f / faces, o / faces, 100 * (1 - o / f),
                (unsigned long long)r.occluded.counters.at("clusters_occluded"), differ);
    EXPECT_EQ(differ, 0u) << c.file << " R " << c.R;
    EXPECT_EQ(r.frustum.items, r.all.items) << c.file;
    EXPECT_EQ(r.frustum.counters.at("clusters_occluded"), 0u);
    EXPECT_GT(r.occluded.counters.at("clusters_occluded"), 0u) << c.file;
    EXPECT_LE(o, (1 - c.minCut) * f) << c.file;
    for (size_t k = 0; k < req.size(); ++k) {
      EXPECT_EQ(r.all.rows[k].element, r.occluded.rows[k].element) << c.file << " row " << k;
      EXPECT_EQ(r.all.rows[k].factor, r.occluded.rows[k].factor) << c.file << " row " << k;
    }
  }
}

TEST(Culling, AClusterSeenEdgeOnIsDrawnWhereItsSliversDepthMayWinAPixelThroughAWall) {
  ASSERT_TRUE(device().indirectCulling) << device().deviceName << " lacks indirect draw counts: culling untested";
  // Found on the shipped scale_300k (patch draw, R 128): from an eye on room 1's left wall at the
  // height of room 2's shelf top, the shelf top, seen exactly edge-on through two walls, won
  // one pixel of the top face by its sliver's depth rounding; the shelf's cluster lies in the
  // shadow of room 1's right wall. Without the edge-on test (cull_tests.glsl's grazed) occlusion
  // culling dropped it and that pixel changed; the test's other eyes are its batch neighbours.
  Scene scene = loadScene(scenePath("scale/scale_300k.json"));
  Geometry geo = buildGeometry(scene);
  std::vector<ShooterRequest> req;
  for (uint32_t p = 1996; p < 2006; ++p) req.push_back({p, 12345 + p});
  const OcclusionRun r = renderOcclusion(geo, 128, true, req);
  EXPECT_EQ(r.occluded.items, r.all.items);
  EXPECT_GT(r.occluded.counters.at("clusters_occluded"), 0u);
}
