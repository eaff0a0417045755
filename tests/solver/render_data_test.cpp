// Specular materials (parsed, validated, not seen by the solve) and the saved solution that
// `radiosity render` reads (render.bin): it comes back as written, and a truncated, corrupt,
// foreign or other-version file is refused with a message naming it.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "mesh/geometry.h"
#include "output/render_data.h"
#include "scene/camera_json.h"
#include "scene/scene.h"

namespace rad {
namespace {

namespace fs = std::filesystem;

const char* kFile = "scenes/x.json";

nlohmann::json withMaterial(const nlohmann::json& material) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "materials": { "m": { "reflectance": [0.5, 0.5, 0.5] } },
    "surfaces": [ { "name": "s", "material": "m", "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]] } ] })");
  j["materials"]["m"].update(material);
  return j;
}

std::string errorOf(const nlohmann::json& scene) {
  try {
    parseScene(scene.dump(), kFile);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(Material, SpecularAndShininessAreParsedAndDefaultToNone) {
  Scene plain = parseScene(withMaterial(nlohmann::json::object()).dump(), kFile);
  EXPECT_EQ(plain.materials[0].specular, glm::dvec3(0.0));
  EXPECT_EQ(plain.materials[0].shininess, 0.0);
  Scene shiny = parseScene(withMaterial({{"specular", {0.25, 0.5, 1.0}}, {"shininess", 40}}).dump(), kFile);
  EXPECT_EQ(shiny.materials[0].specular, glm::dvec3(0.25, 0.5, 1.0));
  EXPECT_EQ(shiny.materials[0].shininess, 40.0);
}

TEST(Material, SpecularInZeroOneAndShininessNonNegative) {
  EXPECT_EQ(errorOf(withMaterial({{"specular", {0.5, 1.5, 0.0}}})),
            std::string(kFile) + ": /materials/m/specular/1: expected a number in [0, 1], got 1.5");
  EXPECT_EQ(errorOf(withMaterial({{"shininess", -1}})),
            std::string(kFile) + ": /materials/m/shininess: expected a finite number >= 0, got -1.0");
  EXPECT_NE(errorOf(withMaterial({{"shininess", "high"}})).find("/materials/m/shininess: expected"),
            std::string::npos);
  EXPECT_NE(errorOf(withMaterial({{"glossiness", 1}})).find("unknown key 'glossiness'"), std::string::npos);
}

TEST(CameraJson, ReadsBackWhatItWritesAndLocatesErrors) {
  Camera c;
  c.position = {1, 2, 3}, c.width = 77, c.fov_y_deg = 30;
  Camera back = parseCameraJson(cameraJson(c), "saved", {{"camera.height", 33}});
  EXPECT_EQ(back.position, c.position);
  EXPECT_EQ(back.width, 77);
  EXPECT_EQ(back.height, 33);
  EXPECT_EQ(back.fov_y_deg, 30.0);
  try {
    parseCameraJson(cameraJson(c), "saved", {{"camera.width", -4}});
    FAIL() << "a negative width was accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(std::string(e.what()).starts_with("saved: /camera/width: ")) << e.what();
  }
}

// Two triangles of a unit square, one emitting, one specular; a light; a camera.
RenderData sample() {
  RenderData d;
  Camera cam;
  cam.position = {0.5, 0.5, 2}, cam.look_at = {0.5, 0.5, 0}, cam.width = 16, cam.height = 8;
  d.camera = cam;
  d.diagonal = 1.4142;
  d.ambient = {0.1, 0.2, 0.3};
  d.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  d.normals.assign(4, glm::dvec3(0, 0, 1));
  d.radiance = {{1, 2, 3}, {4, 5, 6}, {0.1, 0.2, 0.3}, {1e-9, 0, 7}};
  d.triangles = {0, 1, 2, 0, 2, 3};
  d.triangleMaterial = {0, 1};
  Material a, b;
  a.reflectance = {0.5, 0.4, 0.3}, a.emission = {10, 10, 10};
  b.reflectance = {0.2, 0.2, 0.2}, b.specular = {0.9, 0.8, 0.7}, b.shininess = 50;
  d.materials = {a, b};
  Light l;
  l.type = LightType::Spot, l.position = {0, 0, 3}, l.power = {100, 100, 100}, l.cone_angle_deg = 30;
  d.lights = {l};
  d.emitters = {{{0.5, 0.5, 0}, {0, 0, 1}, {5, 5, 5}}};
  return d;
}

fs::path written(const RenderData& d, const std::string& name) {
  fs::path p = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".bin");
  AtomicFile f(p.string());
  writeRenderData(f, d);
  f.commit();
  return p;
}

std::string bytesOf(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void overwrite(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

std::string readError(const fs::path& p) {
  try {
    readRenderData(p.string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(RenderData, ComesBackAsWritten) {
  const RenderData d = sample();
  const fs::path p = written(d, "render_roundtrip");
  const RenderData r = readRenderData(p.string());
  ASSERT_TRUE(r.camera);
  EXPECT_EQ(r.camera->position, d.camera->position);
  EXPECT_EQ(r.camera->width, 16);
  EXPECT_EQ(r.diagonal, d.diagonal);
  EXPECT_EQ(r.ambient, d.ambient);
  EXPECT_EQ(r.vertices, d.vertices);
  EXPECT_EQ(r.radiance, d.radiance);  // bit for bit: render R reproduces radiance.exr from these
  EXPECT_EQ(r.triangles, d.triangles);
  EXPECT_EQ(r.triangleMaterial, d.triangleMaterial);
  ASSERT_EQ(r.materials.size(), 2u);
  EXPECT_EQ(r.materials[1].specular, d.materials[1].specular);
  EXPECT_EQ(r.materials[1].shininess, 50.0);
  ASSERT_EQ(r.lights.size(), 1u);
  EXPECT_EQ(r.lights[0].type, LightType::Spot);
  EXPECT_EQ(r.lights[0].cone_angle_deg, 30.0);
  ASSERT_EQ(r.emitters.size(), 1u);
  EXPECT_EQ(r.emitters[0].power, glm::dvec3(5.0));
  fs::remove(p);
}

TEST(RenderData, CorruptTruncatedForeignAndOtherVersionsAreRefused) {
  const fs::path p = written(sample(), "render_corrupt");
  const std::string good = bytesOf(p);
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  overwrite(p, flipped);
  EXPECT_NE(readError(p).find(p.string() + ": corrupt saved solution (the checksum does not match)"),
            std::string::npos)
      << readError(p);
  overwrite(p, good.substr(0, good.size() - 5));
  EXPECT_NE(readError(p).find("corrupt saved solution (the payload is"), std::string::npos) << readError(p);
  overwrite(p, "\x89PNG\r\n\x1a\n and the rest of a picture");
  EXPECT_NE(readError(p).find(p.string() + ": not a saved solution"), std::string::npos) << readError(p);
  std::string v2 = good;
  v2[8] = 2;  // the version follows the 8-byte magic
  overwrite(p, v2);
  EXPECT_NE(readError(p).find("saved solution version 2, this radiosity reads version 1"), std::string::npos)
      << readError(p);
  fs::remove(p);
}

TEST(RenderData, IndicesOutOfRangeAreCorruptEvenWithAGoodChecksum) {
  RenderData d = sample();
  d.triangles[4] = 9;  // a vertex that is not there
  const fs::path p = written(d, "render_index");
  EXPECT_NE(readError(p).find("a triangle names vertex 9 of 4"), std::string::npos) << readError(p);
  fs::remove(p);
}

// The emitter's centroid, normal and power (emission x area) and the ambient, the area-weighted
// mean of (B - E) / pi, from the bake's elements: exact sums, so tolerances are rounding only.
TEST(RenderData, EmittersAndAmbientComeFromTheElements) {
  const Scene scene = parseScene(R"({
    "materials": { "white": { "reflectance": [0.5, 0.5, 0.5] },
                   "lamp": { "reflectance": [0, 0, 0], "emission": [8, 4, 2] } },
    "surfaces": [ { "name": "floor", "material": "white", "polygon": [[0,0,0],[0,0,2],[2,0,2],[2,0,0]] },
                  { "name": "lamp", "material": "lamp", "polygon": [[0.5,1,0.5],[1.5,1,0.5],[1.5,1,1],[0.5,1,1]] } ],
    "solver": { "patch_size": 0.5, "element_size": 0.25 } })", kFile);
  const Geometry geo = buildGeometry(scene);
  std::vector<glm::dvec3> B(geo.elements.size());
  for (size_t i = 0; i < B.size(); ++i) B[i] = geo.elements[i].material == 1 ? glm::dvec3(8, 4, 2) : glm::dvec3(3.0);
  const RenderData d = makeRenderData(scene, geo, geo, vertexAverage(geo, B), B);
  ASSERT_EQ(d.emitters.size(), 1u);
  const EmitterLight& e = d.emitters[0];
  EXPECT_NEAR(glm::distance(e.centroid, glm::dvec3(1, 1, 0.75)), 0.0, 1e-12);
  EXPECT_NEAR(glm::distance(e.normal, glm::dvec3(0, -1, 0)), 0.0, 1e-12);  // the lamp faces down
  EXPECT_NEAR(glm::distance(e.power, 0.5 * glm::dvec3(8, 4, 2)), 0.0, 1e-12);  // area 0.5 m^2
  // The floor (area 4) reflects 3 W/m^2, the lamp (area 0.5) nothing: (4 x 3 / pi) / 4.5.
  EXPECT_NEAR(d.ambient.x, 4.0 * 3.0 / M_PI / 4.5, 1e-12);
  EXPECT_EQ(d.triangleMaterial.size() * 3, d.triangles.size());
  EXPECT_EQ(d.normals.size(), d.vertices.size());
}

}  // namespace
}  // namespace rad
