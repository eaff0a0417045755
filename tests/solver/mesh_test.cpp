// Surfaces beside polygons: primitives (box, sphere, torus), transforms, OBJ meshes, crease
// splitting, two-sided surfaces. Geometry is checked against closed forms (areas, outward
// normals) and topology (vertex sharing, watertight triangle meshes); bad OBJ files must be
// InputErrors naming the scene's mesh/file key, never a crash.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "mesh/geometry.h"
#include "scene/obj_import.h"
#include "scene/scene.h"

namespace rad {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kPi = std::numbers::pi;
const char* kFile = "scenes/x.json";

json sceneWith(json surface, json solver = json::object()) {
  surface["name"] = "s";
  surface["material"] = "white";
  json j = {{"materials", {{"white", {{"reflectance", {0.5, 0.5, 0.5}}}}}}, {"surfaces", json::array({surface})}};
  if (!solver.empty()) j["solver"] = solver;
  return j;
}

Scene parse(const json& j) { return parseScene(j.dump(), kFile); }

std::string errorOf(const json& j) {
  try {
    parse(j);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

#define EXPECT_INPUT_ERROR(j, path, what)                                                    \
  do {                                                                                       \
    std::string message = errorOf(j);                                                        \
    EXPECT_TRUE(message.starts_with(std::string(kFile) + ": " + (path) + ": ")) << message; \
    EXPECT_NE(message.find(what), std::string::npos) << message;                             \
  } while (0)

double facetArea(const Surface& s) {
  double a = 0.0;
  for (const Facet& f : s.facets)
    for (size_t i = 1; i + 1 < f.polygon.size(); ++i)
      a += 0.5 * glm::length(glm::cross(f.polygon[i] - f.polygon[0], f.polygon[i + 1] - f.polygon[0]));
  return a;
}

// How many vertices of g lie exactly at p.
int copiesAt(const Geometry& g, const glm::dvec3& p) {
  int n = 0;
  for (const glm::dvec3& v : g.vertices) n += glm::distance(v, p) < 1e-12;
  return n;
}

// Every triangle edge, by vertex index, is used by exactly two triangles of one surface: a
// closed mesh with shared vertices, so no T-vertex and no crack.
void expectClosedByIndex(const Geometry& g) {
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (size_t t = 0; t < g.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = g.triangles[3 * t + k], b = g.triangles[3 * t + (k + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  size_t open = 0;
  for (const auto& [edge, n] : uses) open += n != 2;
  EXPECT_EQ(open, 0u) << "of " << uses.size() << " edges";
}

TEST(Mesh, SphereAreaAndOutwardNormalsAtTheDerivedTessellation) {
  // Radius 1: the scene diagonal is 2 sqrt 3, patches a twentieth of it (0.17): about 37 x 19
  // facets. An inscribed polyhedron that fine has 1 - O(1/n^2) of the sphere's area: within 2%.
  Scene scene = parse(sceneWith({{"sphere", {{"radius", 1.0}}}}));
  ASSERT_EQ(scene.surfaces[0].type, "sphere");
  const double area = facetArea(scene.surfaces[0]);
  EXPECT_NEAR(area / (4 * kPi), 1.0, 0.02);
  EXPECT_LT(area, 4 * kPi);  // inscribed
  Geometry g = buildGeometry(scene);
  EXPECT_NEAR(g.totalArea, area, 1e-9 * area);
  for (const Element& e : g.elements) ASSERT_GT(glm::dot(e.normal, glm::normalize(e.centroid)), 0.9);
  expectClosedByIndex(g);
}

TEST(Mesh, TorusAreaAndOutwardNormals) {
  // Area 4 pi^2 R r; 48 x 24 segments are within 1%.
  const double R = 2.0, r = 0.5;
  Scene scene = parse(sceneWith({{"torus", {{"major_radius", R}, {"minor_radius", r}, {"segments", {48, 24}}}}}));
  EXPECT_NEAR(facetArea(scene.surfaces[0]) / (4 * kPi * kPi * R * r), 1.0, 0.01);
  Geometry g = buildGeometry(scene);
  for (const Element& e : g.elements) {
    const glm::dvec3 c = e.centroid, axis = R * glm::normalize(glm::dvec3(c.x, 0, c.z));
    ASSERT_GT(glm::dot(e.normal, glm::normalize(c - axis)), 0.9);
  }
  expectClosedByIndex(g);
}

TEST(Mesh, BoxIsSixOutwardFacesOrInwardForARoom) {
  Scene out = parse(sceneWith({{"box", {{"size", {1.0, 2.0, 3.0}}}}}));
  ASSERT_EQ(out.surfaces[0].facets.size(), 6u);
  EXPECT_NEAR(facetArea(out.surfaces[0]), 2 * (1 * 2 + 2 * 3 + 3 * 1), 1e-12);
  Geometry g = buildGeometry(out);
  for (const Element& e : g.elements) EXPECT_GT(glm::dot(e.normal, e.centroid), 0);
  Scene in = parse(sceneWith({{"box", {{"size", {1.0, 2.0, 3.0}}, {"inward", true}}}}));
  for (const Element& e : buildGeometry(in).elements) EXPECT_LT(glm::dot(e.normal, e.centroid), 0);
}

TEST(Mesh, TransformIsScaleThenRotateThenTranslate) {
  // A unit cube stretched to 2 along x, turned 90 degrees about z (x goes to y), moved to x = 10.
  json t = {{"scale", {2.0, 1.0, 1.0}}, {"rotate", {{"axis", {0, 0, 1}}, {"deg", 90}}}, {"translate", {10, 0, 0}}};
  Scene scene = parse(sceneWith({{"box", json::object()}, {"transform", t}}));
  glm::dvec3 lo(1e9), hi(-1e9);
  for (const Facet& f : scene.surfaces[0].facets)
    for (const glm::dvec3& v : f.polygon) lo = glm::min(lo, v), hi = glm::max(hi, v);
  EXPECT_NEAR(lo.x, 9.5, 1e-12);
  EXPECT_NEAR(hi.x, 10.5, 1e-12);
  EXPECT_NEAR(lo.y, -1.0, 1e-12);
  EXPECT_NEAR(hi.y, 1.0, 1e-12);
  // The same as a row-major matrix.
  json m = {{"matrix", {{0, -1, 0, 10}, {2, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}};
  Scene same = parse(sceneWith({{"box", json::object()}, {"transform", m}}));
  for (size_t f = 0; f < 6; ++f)
    for (size_t k = 0; k < 4; ++k)
      EXPECT_NEAR(glm::distance(same.surfaces[0].facets[f].polygon[k], scene.surfaces[0].facets[f].polygon[k]), 0, 1e-12);
  // A list of rotations applies in order: 90 about x takes (0, 1, 0) to (0, 0, 1), then 90 about y to (1, 0, 0).
  json two = {{"rotate", {{{"axis", {1, 0, 0}}, {"deg", 90}}, {{"axis", {0, 1, 0}}, {"deg", 90}}}}};
  Scene turned = parse(sceneWith({{"polygon", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}, {"transform", two}}));
  EXPECT_NEAR(glm::distance(turned.surfaces[0].polygon[2], glm::dvec3(1, 0, 0)), 0, 1e-12);
  // A mirror keeps fronts outward: the winding is reversed.
  Scene mirrored = parse(sceneWith({{"sphere", {{"segments", {12, 6}}}}, {"transform", {{"scale", {-1, 1, 1}}}}}));
  for (const Element& e : buildGeometry(mirrored).elements) EXPECT_GT(glm::dot(e.normal, e.centroid), 0);
}

TEST(Mesh, CreasesSplitVerticesOnlyWhereFacetsMeetSharply) {
  // A box's corner is three vertices (faces at 90 degrees), a sphere's grid point one.
  Geometry box = buildGeometry(parse(sceneWith({{"box", json::object()}})));
  EXPECT_EQ(copiesAt(box, {0.5, 0.5, 0.5}), 3);
  EXPECT_EQ(copiesAt(box, {0.5, 0.5, 0.0}), 2);  // the middle of an edge, once the grid reaches it
  Scene sphere = parse(sceneWith({{"sphere", {{"segments", {16, 8}}}}}));
  Geometry g = buildGeometry(sphere);
  const glm::dvec3 corner = sphere.surfaces[0].facets[20].polygon[0];
  EXPECT_EQ(copiesAt(g, corner), 1);
  EXPECT_EQ(copiesAt(g, {0, 1, 0}), 1);  // the pole, shared by 16 triangles
  // A crease angle of 0 splits every facet of the sphere from its neighbours.
  sphere.solver.crease_angle_deg = 0;
  EXPECT_EQ(copiesAt(buildGeometry(sphere), corner), 4);
  EXPECT_INPUT_ERROR(sceneWith({{"box", json::object()}}, {{"crease_angle_deg", 190}}), "/solver/crease_angle_deg",
                     "expected a number of degrees in [0, 180]");
}

TEST(Mesh, BoxEdgesMatchAcrossFacesSoThereAreNoCracks) {
  // Faces of different sizes cut their shared edges alike: every triangle edge, by position,
  // is shared by exactly two triangles.
  Scene scene = parse(sceneWith({{"box", {{"size", {1.0, 0.3, 0.7}}}}}, {{"patch_size", 0.25}, {"element_size", 0.1}}));
  Geometry g = buildGeometry(scene);
  std::map<std::array<double, 6>, int> uses;
  for (size_t t = 0; t < g.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      glm::dvec3 a = g.vertices[g.triangles[3 * t + k]], b = g.vertices[g.triangles[3 * t + (k + 1) % 3]];
      if (std::tie(a.x, a.y, a.z) > std::tie(b.x, b.y, b.z)) std::swap(a, b);
      ++uses[{a.x, a.y, a.z, b.x, b.y, b.z}];
    }
  size_t open = 0;
  for (const auto& [edge, n] : uses) open += n != 2;
  EXPECT_EQ(open, 0u);
}

TEST(Mesh, TwoSidedSurfacesAreMeshedTwiceBackToBack) {
  json square = {{"polygon", {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}}};
  Geometry one = buildGeometry(parse(sceneWith(square)));
  square["two_sided"] = true;
  Scene scene = parse(sceneWith(square));
  Geometry two = buildGeometry(scene);
  ASSERT_EQ(two.elements.size(), 2 * one.elements.size());
  ASSERT_EQ(two.patches.size(), 2 * one.patches.size());
  EXPECT_EQ(countMesh(scene).elements, two.elements.size());
  const double offset = kTwoSidedOffset * std::sqrt(2.0);  // the diagonal of the unit square
  for (size_t i = 0; i < one.elements.size(); ++i) {
    const Element &front = two.elements[i], &back = two.elements[one.elements.size() + i];
    EXPECT_EQ(front.normal, glm::dvec3(0, 0, 1));
    EXPECT_NEAR(glm::distance(back.normal, glm::dvec3(0, 0, -1)), 0, 1e-12);
    EXPECT_NEAR(back.centroid.z, -offset, 1e-15);
    EXPECT_NEAR(back.area, front.area, 1e-15);
  }
  EXPECT_NEAR(two.totalArea, 2.0, 1e-12);
  EXPECT_INPUT_ERROR(sceneWith({{"box", json::object()}, {"two_sided", 1}}), "/surfaces/0/two_sided",
                     "expected true or false");
}

TEST(Mesh, CountsAndEstimatesMatchTheMesh) {
  for (json s : {json{{"sphere", {{"radius", 0.7}}}}, json{{"torus", {{"segments", {10, 7}}}}},
                 json{{"box", {{"size", {1, 2, 3}}}}, {"two_sided", true}}}) {
    Scene scene = parse(sceneWith(s));
    Geometry g = buildGeometry(scene);
    EXPECT_EQ(countMesh(scene).elements, g.elements.size()) << s.dump();
    EXPECT_EQ(countMesh(scene).patches, g.patches.size()) << s.dump();
    EXPECT_EQ(estimateElements(scene.surfaces[0], scene.solver.patch_size, scene.solver.element_size),
              double(g.elements.size()))
        << s.dump();
  }
}

TEST(Mesh, ShapeKeysAreChecked) {
  EXPECT_INPUT_ERROR(sceneWith({{"sphere", {{"radius", 1}, {"radios", 2}}}}), "/surfaces/0/sphere/radios",
                     "unknown key 'radios'");
  EXPECT_INPUT_ERROR(sceneWith({{"sphere", {{"radius", -1}}}}), "/surfaces/0/sphere/radius", "expected a finite number > 0");
  EXPECT_INPUT_ERROR(sceneWith({{"sphere", {{"segments", {2, 8}}}}}), "/surfaces/0/sphere/segments/0",
                     "expected an integer in [3, 4096]");
  EXPECT_INPUT_ERROR(sceneWith({{"torus", {{"major_radius", 1}, {"minor_radius", 1}}}}), "/surfaces/0/torus",
                     "must be below major_radius");
  EXPECT_INPUT_ERROR(sceneWith({{"box", {{"size", {1, 0, 1}}}}}), "/surfaces/0/box/size/1", "expected a finite number > 0");
  EXPECT_INPUT_ERROR(sceneWith({{"box", json::object()}, {"sphere", json::object()}}), "/surfaces/0/sphere",
                     "a surface has one shape, but this one has both 'box' and 'sphere'");
  json none = sceneWith({{"box", json::object()}});
  none["surfaces"][0].erase("box");
  EXPECT_INPUT_ERROR(none, "/surfaces/0", "missing the surface's shape");
  EXPECT_INPUT_ERROR(sceneWith({{"box", json::object()}, {"transform", {{"spin", 1}}}}), "/surfaces/0/transform/spin",
                     "unknown key 'spin'");
  EXPECT_INPUT_ERROR(sceneWith({{"box", json::object()}, {"transform", {{"scale", 0}}}}), "/surfaces/0/transform/scale",
                     "non-zero");
  EXPECT_INPUT_ERROR(sceneWith({{"box", json::object()}, {"transform", {{"rotate", {{"axis", {0, 0, 0}}, {"deg", 3}}}}}}),
                     "/surfaces/0/transform/rotate/axis", "must not be [0, 0, 0]");
  json notAffine = {{"matrix", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 1, 1}}}};
  EXPECT_INPUT_ERROR(sceneWith({{"box", json::object()}, {"transform", notAffine}}), "/surfaces/0/transform/matrix/3",
                     "the last row must be [0, 0, 0, 1]");
  json singular = {{"matrix", {{1, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}};
  EXPECT_INPUT_ERROR(sceneWith({{"box", json::object()}, {"transform", singular}}), "/surfaces/0/transform/matrix",
                     "singular");
  EXPECT_INPUT_ERROR(sceneWith({{"box", json::object()}, {"transform", {{"matrix", json::array()}, {"scale", 2}}}}),
                     "/surfaces/0/transform/scale", "cannot be combined with 'matrix'");
}

// ---- OBJ meshes ---------------------------------------------------------------------------

struct ObjScene {
  fs::path dir;
  explicit ObjScene(const std::string& name) : dir(fs::temp_directory_path() / ("mesh_test_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir / "models");
  }
  ~ObjScene() { fs::remove_all(dir); }
  // A scene file in dir whose surface reads models/<file> with `obj` as its text.
  Scene load(const std::string& obj, json mesh = json::object(), const std::string& file = "m.obj") {
    if (!obj.empty()) std::ofstream(dir / "models" / file) << obj;
    mesh["file"] = "models/" + file;
    json j = sceneWith({{"mesh", mesh}});
    j["materials"]["red"] = {{"reflectance", {0.6, 0.1, 0.1}}};
    std::ofstream(dir / "scene.json") << j.dump();
    return loadScene((dir / "scene.json").string());
  }
  std::string errorOf(const std::string& obj, json mesh = json::object(), const std::string& file = "m.obj") {
    try {
      load(obj, mesh, file);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no InputError)";
  }
  std::string file() const { return (dir / "scene.json").string(); }
};

// A unit square (z = 0, facing +z), a square folded down from its edge x = 1 at a right angle,
// and a triangle in the first square's plane on its edge y = 1, by relative indices.
const char* kFolded = R"(# a test mesh
mtllib unused.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 1 0 -1
v 1 1 -1
v 0.5 2 0
usemtl paint
f 1 2 3 4
usemtl other
f 2/1 5/1 6/1 3/1
f -4 -5 -1
)";

TEST(MeshObj, AGoodFileBecomesFacetsWithItsMaterials) {
  ObjScene t("good");
  Scene s = t.load(kFolded, {{"materials", {{"paint", "red"}}}});
  ASSERT_EQ(s.surfaces[0].type, "mesh");
  const auto& facets = s.surfaces[0].facets;
  ASSERT_EQ(facets.size(), 3u);
  EXPECT_EQ(s.materials[facets[0].material].name, "red");    // usemtl paint, mapped
  EXPECT_EQ(s.materials[facets[1].material].name, "white");  // usemtl other: the surface's material
  EXPECT_EQ(facets[0].polygon[2], glm::dvec3(1, 1, 0));
  for (const Facet& f : facets) EXPECT_EQ(f.planLength, facets[0].planLength);
  // The fold is a crease: the shared edge's vertices are split, both ends; the triangle joins
  // the first square smoothly (coplanar), so at (1, 1, 0) it adds no vertex.
  Geometry g = buildGeometry(s);
  EXPECT_EQ(copiesAt(g, {1, 0, 0}), 2);
  EXPECT_EQ(copiesAt(g, {1, 1, 0}), 2);
  EXPECT_EQ(copiesAt(g, {0, 1, 0}), 1);
  // The one warning: usemtl 'other' has no mapping (issue 12: it took the surface's material silently).
  const std::vector<std::string> unmapped = {"/surfaces/0/mesh/file: 'models/m.obj': 2 faces use the OBJ material "
                                             "'other' (usemtl), which neither mesh.materials maps nor a .mtl "
                                             "defines: they take the surface's material"};
  EXPECT_EQ(g.warnings, unmapped);
  EXPECT_EQ(s.warnings, unmapped);
}

TEST(MeshObj, MissingOrEmptyFilesAreNamedAtTheMeshFileKey) {
  ObjScene t("bad");
  auto at = [&](const std::string& what) { return t.file() + ": /surfaces/0/mesh/file: " + what; };
  EXPECT_EQ(t.errorOf("", {}, "missing.obj"), at("cannot read 'models/missing.obj': No such file or directory"));
  EXPECT_EQ(t.errorOf("# nothing\nv 0 0 0\n"), at("'models/m.obj' has no faces"));
  EXPECT_EQ(t.errorOf("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"),
            at("'models/m.obj' has no faces with an area (all 1 are degenerate)"));
}

TEST(MeshObj, BadNumbersAndIndicesAreInputErrors) {
  ObjScene t("numbers");
  auto expectError = [&](const std::string& obj, const std::string& what) {
    std::string message = t.errorOf(obj);
    EXPECT_TRUE(message.starts_with(t.file() + ": /surfaces/0/mesh/file: 'models/m.obj' ")) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  };
  expectError("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "line 2: vertex 2 is not finite ('nan')");
  expectError("v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n", "line 3: vertex 3 is not finite ('inf')");
  expectError("v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n", "vertex 2 is out of range ('1e39'");  // beyond float
  expectError("v 0 0\n", "line 1: vertex 1 has 2 coordinates, expected 3");
  expectError("v 0 0 x\n", "'x' is not a number");
  expectError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "line 4: face vertex 4 is past the last vertex (the file has 3)");
  expectError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "line 4: face vertex '0' is not a vertex index");
  expectError("v 0 0 0\nf -2 -1 1\n", "face vertex -2 refers to a vertex before the first");
  expectError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 abc\n", "face vertex 'abc' is not a vertex index");
  expectError("v 1 2 3\nf 1//\n", "cannot be read: Failed parse `f' line(e.g. zero value for face index. line 2.)");  // tinyobjloader's
  // A mapping to an unknown scene material is the scene's error, at its key.
  std::string message = t.errorOf(kFolded, {{"materials", {{"paint", "blue"}}}});
  EXPECT_NE(message.find("/surfaces/0/mesh/materials/paint: unknown material 'blue'"), std::string::npos) << message;
}

TEST(MeshObj, DegenerateNonPlanarAndNonManifoldFacesAreWarnings) {
  ObjScene t("warn");
  const std::string obj = R"(v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 1 1 0.5
v 0.5 0.5 -1
f 1 2 3 4
f 1 1 2
f 1 2
f 1 2 5 4
f 2 1 6
f 1 2 6
)";
  Scene s = t.load(obj, {{"materials", {{"unused", "red"}}}});
  std::string all;
  for (const std::string& w : s.warnings) all += w + "\n";
  EXPECT_NE(all.find("/surfaces/0/mesh/file: 'models/m.obj': 1 faces of fewer than 3 vertices skipped"), std::string::npos) << all;
  EXPECT_NE(all.find("1 degenerate faces (zero area or repeated vertices) skipped, the first face 2 (line 8)"),
            std::string::npos) << all;
  EXPECT_NE(all.find("1 non-planar or non-convex faces split into triangles"), std::string::npos) << all;
  EXPECT_NE(all.find("no face uses the OBJ material 'unused'"), std::string::npos) << all;
  EXPECT_EQ(s.surfaces[0].facets.size(), 1u + 2u + 2u);
  // Edge 1-2 is used by four faces: non-manifold, and two of them are wound against the others.
  Geometry g = buildGeometry(s);
  std::string geo;
  for (const std::string& w : g.warnings) geo += w + "\n";
  EXPECT_NE(geo.find("/surfaces/0: 1 edges are shared by more than two faces (non-manifold)"), std::string::npos) << geo;
}

TEST(MeshObj, MalformedTextNeverCrashes) {
  // Whatever the text, the import either succeeds or throws InputError.
  ObjScene t("fuzz");
  const std::string cases[] = {
      "f 1 2 3\n", "v 1 2 3\nf 1//\n", "v\nv 1\nf\n", "f 1/2/3 4/5/6 7/8/9\n", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1 2/2/2 3/3/3\n",
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 1 2 3\n", "usemtl\nusemtl a b\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
      std::string("v 0 0 0\0 junk\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 38), "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n",
      "v 1e-320 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "f 99999999999 1 2\n", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 3 2 4\n",
      "o a\ng b c\ns 1\nvn 0 0 1\nvt 0 0\nl 1 2\np 1\n", "\n\n\n", "v 0 0 0 1 1 1\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"};
  for (const std::string& obj : cases) {
    try {
      Scene s = t.load(obj);
      Geometry g = buildGeometry(s);
      EXPECT_GT(g.elements.size(), 0u);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("/surfaces/0/mesh/file"), std::string::npos) << e.what();
    }
  }
}

TEST(MeshObj, ImportIsRelativeToTheSceneFileAndTransformed) {
  ObjScene t("relative");
  std::ofstream(t.dir / "models" / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  json j = sceneWith({{"mesh", {{"file", "models/tri.obj"}}}, {"transform", {{"translate", {0, 0, 5}}}}});
  std::ofstream(t.dir / "scene.json") << j.dump();
  // Loaded by a relative path from the directory above, the OBJ path still resolves against
  // the scene file's directory, not the working directory.
  const fs::path cwd = fs::current_path();
  fs::current_path(t.dir.parent_path());
  Scene s;
  std::string error;
  try {
    s = loadScene((t.dir.filename() / "scene.json").string());
  } catch (const InputError& e) {
    error = e.what();
  }
  fs::current_path(cwd);
  ASSERT_EQ(error, "");
  ASSERT_EQ(s.surfaces[0].facets.size(), 1u);
  EXPECT_EQ(s.surfaces[0].facets[0].polygon[1], glm::dvec3(1, 0, 5));
}

}  // namespace
}  // namespace rad
