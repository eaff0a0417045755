// The scene parser: a valid scene comes back with its values and defaults; every kind of bad
// input is an InputError naming the file and the exact JSON path of the offending value.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "scene/scene.h"

namespace rad {
namespace {

const char* kFile = "scenes/x.json";

// The example of docs/scene-format.md: every key given.
const char* kFull = R"({
  "version": 1,
  "materials": { "white": { "reflectance": [0.725, 0.71, 0.68] },
                 "light": { "reflectance": [0.78, 0.78, 0.78], "emission": [53.4, 37.7, 12.6] } },
  "surfaces": [ { "name": "floor", "material": "white",
                  "polygon": [[552.8,0,0],[0,0,0],[0,0,559.2],[549.6,0,559.2]] },
                { "name": "light", "material": "light",
                  "polygon": [[343,548.7,227],[343,548.7,332],[213,548.7,332],[213,548.7,227]] } ],
  "camera": { "position": [278,273,-800], "look_at": [278,273,0], "up": [0,1,0],
              "fov_y_deg": 39.3077, "width": 512, "height": 256 },
  "solver": { "form_factors": "hemicube", "hemicube_resolution": 256, "patch_size": 60,
              "element_size": 15, "tolerance": 0.002, "max_shots": 1000, "matrix_budget_mb": 64,
              "seed": 7, "batch": 32 } })";

// Only what is required: one material, one unit square facing +z.
const char* kMinimal = R"({
  "materials": { "white": { "reflectance": [0.5, 0.5, 0.5] } },
  "surfaces": [ { "name": "square", "material": "white",
                  "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]] } ] })";

nlohmann::json minimal() { return nlohmann::json::parse(kMinimal); }

std::string withPolygon(const std::string& polygon) {
  return R"({ "materials": { "white": { "reflectance": [0.5, 0.5, 0.5] } },
              "surfaces": [ { "name": "s", "material": "white", "polygon": )" + polygon + "} ] }";
}

std::string errorOf(const std::string& text, const std::vector<Override>& overrides = {}) {
  try {
    parseScene(text, kFile, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// The message locates the error at `path` of kFile and contains `what`.
#define EXPECT_INPUT_ERROR(text, path, what, ...)                                           \
  do {                                                                                       \
    std::string message = errorOf(text __VA_OPT__(, ) __VA_ARGS__);                          \
    EXPECT_TRUE(message.starts_with(std::string(kFile) + ": " + (path) + ": ")) << message; \
    EXPECT_NE(message.find(what), std::string::npos) << message;                             \
  } while (0)

TEST(Scene, FullSceneParsesWithItsValues) {
  Scene s = parseScene(kFull, kFile);
  EXPECT_EQ(s.file, kFile);
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "white");  // in file order
  EXPECT_EQ(s.materials[0].reflectance, glm::dvec3(0.725, 0.71, 0.68));
  EXPECT_EQ(s.materials[0].emission, glm::dvec3(0.0));
  EXPECT_EQ(s.materials[1].name, "light");
  EXPECT_EQ(s.materials[1].emission, glm::dvec3(53.4, 37.7, 12.6));
  ASSERT_EQ(s.surfaces.size(), 2u);
  EXPECT_EQ(s.surfaces[0].name, "floor");
  EXPECT_EQ(s.surfaces[0].material, 0u);
  EXPECT_EQ(s.surfaces[0].jsonPath, "/surfaces/0");
  ASSERT_EQ(s.surfaces[0].polygon.size(), 4u);
  EXPECT_EQ(s.surfaces[0].polygon[3], glm::dvec3(549.6, 0, 559.2));
  EXPECT_EQ(s.surfaces[1].material, 1u);
  EXPECT_EQ(s.surfaces[1].jsonPath, "/surfaces/1");
  ASSERT_TRUE(s.camera);
  EXPECT_EQ(s.camera->position, glm::dvec3(278, 273, -800));
  EXPECT_EQ(s.camera->look_at, glm::dvec3(278, 273, 0));
  EXPECT_EQ(s.camera->up, glm::dvec3(0, 1, 0));
  EXPECT_DOUBLE_EQ(s.camera->fov_y_deg, 39.3077);
  EXPECT_EQ(s.camera->width, 512);
  EXPECT_EQ(s.camera->height, 256);
  EXPECT_EQ(s.solver.form_factors, rad::FormFactorMethod::Hemicube);
  EXPECT_EQ(s.solver.hemicube_resolution, 256);
  EXPECT_EQ(s.solver.patch_size, 60.0);
  EXPECT_EQ(s.solver.element_size, 15.0);
  EXPECT_EQ(s.solver.tolerance, 0.002);
  EXPECT_EQ(s.solver.max_shots, 1000);
  EXPECT_EQ(s.solver.matrix_budget_mb, 64.0);
  EXPECT_EQ(s.solver.seed, 7u);
  EXPECT_EQ(s.solver.batch, 32);
  EXPECT_TRUE(s.patchSizeGiven);
  EXPECT_TRUE(s.elementSizeGiven);
}

TEST(Scene, MinimalSceneGetsDefaults) {
  Scene s = parseScene(kMinimal, kFile);
  EXPECT_FALSE(s.camera);
  SolverSettings defaults;
  EXPECT_EQ(s.solver.form_factors, defaults.form_factors);
  EXPECT_EQ(s.solver.hemicube_resolution, defaults.hemicube_resolution);
  EXPECT_EQ(s.solver.tolerance, defaults.tolerance);
  EXPECT_EQ(s.solver.max_shots, defaults.max_shots);
  EXPECT_EQ(s.solver.seed, defaults.seed);
  EXPECT_EQ(s.solver.batch, defaults.batch);
  // The unit square's bounding box has diagonal sqrt(2): patches a twentieth of it, elements
  // a quarter of a patch.
  EXPECT_DOUBLE_EQ(s.solver.patch_size, std::sqrt(2.0) / 20);
  EXPECT_DOUBLE_EQ(s.solver.element_size, std::sqrt(2.0) / 80);
  EXPECT_FALSE(s.patchSizeGiven);
  EXPECT_FALSE(s.elementSizeGiven);
}

TEST(Scene, OneSizeGivenDerivesTheOther) {
  nlohmann::json j = minimal();
  j["solver"]["patch_size"] = 0.2;
  Scene s = parseScene(j.dump(), kFile);
  EXPECT_EQ(s.solver.patch_size, 0.2);
  EXPECT_DOUBLE_EQ(s.solver.element_size, 0.05);
  EXPECT_TRUE(s.patchSizeGiven);
  EXPECT_FALSE(s.elementSizeGiven);

  j = minimal();
  j["solver"]["element_size"] = 0.01;  // below the derived patch size sqrt(2)/20
  s = parseScene(j.dump(), kFile);
  EXPECT_DOUBLE_EQ(s.solver.patch_size, std::sqrt(2.0) / 20);
  EXPECT_EQ(s.solver.element_size, 0.01);

  j["solver"]["element_size"] = 0.5;  // above it: patches grow to one element
  s = parseScene(j.dump(), kFile);
  EXPECT_EQ(s.solver.patch_size, 0.5);
  EXPECT_FALSE(s.patchSizeGiven);
  EXPECT_TRUE(s.elementSizeGiven);
}

TEST(Scene, CameraKeysDefaultIndividually) {
  nlohmann::json j = minimal();
  j["camera"] = {{"position", {0, 0, -5}}, {"width", 64}};
  Scene s = parseScene(j.dump(), kFile);
  ASSERT_TRUE(s.camera);
  Camera defaults;
  EXPECT_EQ(s.camera->position, glm::dvec3(0, 0, -5));
  EXPECT_EQ(s.camera->look_at, defaults.look_at);
  EXPECT_EQ(s.camera->fov_y_deg, defaults.fov_y_deg);
  EXPECT_EQ(s.camera->width, 64);
  EXPECT_EQ(s.camera->height, defaults.height);
}

TEST(Scene, MalformedJsonNamesLineAndColumn) {
  const char* text = R"({
  "materials": {
    "white": { "reflectance": [0.5, 0.5, 0.5], }
  }
})";
  std::string message = errorOf(text);
  EXPECT_TRUE(message.starts_with("scenes/x.json: line 3, column 48: ")) << message;
  EXPECT_NE(message.find("syntax error"), std::string::npos) << message;
  EXPECT_EQ(message.find("json.exception"), std::string::npos) << message;

  message = errorOf("");
  EXPECT_TRUE(message.starts_with("scenes/x.json: line 1, column 1: ")) << message;
}

// JSON has no NaN or infinity; nlohmann refuses a number that overflows a double.
TEST(Scene, OverflowingNumberIsAParseErrorWithItsLine) {
  const char* text = R"({
  "materials": { "white": { "reflectance": [0.5, 0.5, 0.5],
                            "emission": [1e400, 0, 0] } },
  "surfaces": [] })";
  std::string message = errorOf(text);
  EXPECT_TRUE(message.starts_with("scenes/x.json: line 3, column ")) << message;
  EXPECT_NE(message.find("number overflow parsing '1e400'"), std::string::npos) << message;
}

TEST(Scene, DuplicateKeyIsAnError) {
  const char* text = R"({ "materials": { "white": { "reflectance": [0.5, 0.5, 0.5] },
                                         "white": { "reflectance": [0.1, 0.1, 0.1] } },
                          "surfaces": [] })";
  EXPECT_INPUT_ERROR(text, "/materials/white", "duplicate key");
  EXPECT_INPUT_ERROR(withPolygon(R"([[0,0,0],[1,0,0],[0,1,0]], "name": "t")"), "/surfaces/0/name",
                     "duplicate key");
}

TEST(Scene, WrongTypesSayWhatWasExpectedAndFound) {
  EXPECT_INPUT_ERROR("[1, 2]", "/", "expected an object, got an array");
  nlohmann::json j = minimal();
  j["materials"]["white"]["reflectance"] = "red";
  EXPECT_INPUT_ERROR(j.dump(), "/materials/white/reflectance", "expected an array of 3 numbers, got a string");
  j = minimal();
  j["materials"]["white"]["reflectance"] = {0.5, 0.5};
  EXPECT_INPUT_ERROR(j.dump(), "/materials/white/reflectance", "got an array of 2");
  j = minimal();
  j["surfaces"][0]["name"] = 5;
  EXPECT_INPUT_ERROR(j.dump(), "/surfaces/0/name", "expected a string, got a number");
  j = minimal();
  j["surfaces"] = nlohmann::json::object();
  EXPECT_INPUT_ERROR(j.dump(), "/surfaces", "expected an array of surfaces, got an object");
  j = minimal();
  j["solver"]["tolerance"] = "0.1";
  EXPECT_INPUT_ERROR(j.dump(), "/solver/tolerance", "expected a number in (0, 1), got a string");
  j = minimal();
  j["camera"] = nullptr;
  EXPECT_INPUT_ERROR(j.dump(), "/camera", "expected an object, got null");
}

TEST(Scene, UnknownKeysAreErrors) {
  nlohmann::json j = minimal();
  j["colour"] = 1;
  EXPECT_INPUT_ERROR(j.dump(), "/colour", "unknown key 'colour' (expected one of: version, materials");
  j = minimal();
  j["materials"]["white"]["colour"] = 1;
  EXPECT_INPUT_ERROR(j.dump(), "/materials/white/colour", "unknown key 'colour'");
  j = minimal();
  j["surfaces"][0]["normal"] = {0, 0, 1};
  EXPECT_INPUT_ERROR(j.dump(), "/surfaces/0/normal", "unknown key 'normal'");
  j = minimal();
  j["solver"]["hemicube_res"] = 64;
  EXPECT_INPUT_ERROR(j.dump(), "/solver/hemicube_res", "unknown key 'hemicube_res'");
  j = minimal();
  j["camera"]["fov"] = 40;
  EXPECT_INPUT_ERROR(j.dump(), "/camera/fov", "unknown key 'fov'");
}

TEST(Scene, MissingAndEmptyRequiredParts) {
  nlohmann::json j = minimal();
  j.erase("surfaces");
  EXPECT_INPUT_ERROR(j.dump(), "/", "missing required key 'surfaces'");
  j = minimal();
  j["surfaces"] = nlohmann::json::array();
  EXPECT_INPUT_ERROR(j.dump(), "/surfaces", "expected at least one surface");
  j = minimal();
  j["materials"] = nlohmann::json::object();
  EXPECT_INPUT_ERROR(j.dump(), "/materials", "expected at least one material");
  j = minimal();
  j["materials"]["white"].erase("reflectance");
  EXPECT_INPUT_ERROR(j.dump(), "/materials/white", "missing required key 'reflectance'");
  j = minimal();
  j["surfaces"][0].erase("material");
  EXPECT_INPUT_ERROR(j.dump(), "/surfaces/0", "missing required key 'material'");
  j = minimal();
  j["surfaces"][0]["name"] = "";
  EXPECT_INPUT_ERROR(j.dump(), "/surfaces/0/name", "expected a non-empty string");
  j = minimal();
  j["materials"][""] = {{"reflectance", {0.5, 0.5, 0.5}}};
  EXPECT_INPUT_ERROR(j.dump(), "/materials/", "material names must not be empty");
}

TEST(Scene, VersionMustBeOne) {
  nlohmann::json j = minimal();
  j["version"] = 1;
  EXPECT_NO_THROW(parseScene(j.dump(), kFile));
  j["version"] = 2;
  EXPECT_INPUT_ERROR(j.dump(), "/version", "unsupported scene format version 2 (expected 1)");
}

TEST(Scene, UnknownMaterialIsNamed) {
  nlohmann::json j = minimal();
  j["surfaces"][0]["material"] = "whte";
  EXPECT_INPUT_ERROR(j.dump(), "/surfaces/0/material", "unknown material 'whte' (the materials are 'white')");
}

TEST(Scene, ReflectanceMustBeBelowOneAndNonNegative) {
  nlohmann::json j = minimal();
  j["materials"]["white"]["reflectance"] = {1.0, 0.5, 0.5};  // would never converge
  EXPECT_INPUT_ERROR(j.dump(), "/materials/white/reflectance/0", "expected a number in [0, 1), got 1.0");
  j["materials"]["white"]["reflectance"] = {0.5, -0.1, 0.5};
  EXPECT_INPUT_ERROR(j.dump(), "/materials/white/reflectance/1", "expected a number in [0, 1), got -0.1");
  j["materials"]["white"]["reflectance"] = {0.0, 0.0, 0.999};
  EXPECT_NO_THROW(parseScene(j.dump(), kFile));
  j["materials"]["white"]["emission"] = {1, 2, -3};
  EXPECT_INPUT_ERROR(j.dump(), "/materials/white/emission/2", "expected a finite number >= 0, got -3");
}

TEST(Scene, PolygonNeedsThreePointsOfThreeNumbers) {
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[1,0,0]]"), "/surfaces/0/polygon",
                     "expected an array of at least 3 points, got 2");
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[1,0],[0,1,0]]"), "/surfaces/0/polygon/1",
                     "expected an array of 3 numbers, got an array of 2");
  EXPECT_INPUT_ERROR(withPolygon(R"([[0,0,0],[1,0,0],[0,"1",0]])"), "/surfaces/0/polygon/2/1",
                     "got a string");
}

TEST(Scene, NonConvexPolygonIsRefusedAtItsReflexVertex) {
  // An L, counter-clockwise about +z: the inner corner (1,1) is vertex 3.
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[2,0,0],[2,1,0],[1,1,0],[1,2,0],[0,2,0]]"),
                     "/surfaces/0/polygon/3", "polygon is not convex");
  // An arrowhead whose notch is vertex 3.
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[2,1,0],[0,2,0],[1,1,0]]"), "/surfaces/0/polygon/3",
                     "polygon is not convex");
  // A spike that doubles back along its own edge at vertex 1.
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[2,0,0],[1,0,0],[1,1,0]]"), "/surfaces/0/polygon/1",
                     "polygon is not convex");
}

TEST(Scene, FoldedPolygonsAreRefused) {
  // A lopsided bow-tie: its larger lobe is clockwise about +z, so the normal is -z and the
  // smaller lobe turns the other way from vertex 0.
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[2,2,0],[2,0,0],[0,1,0]]"), "/surfaces/0/polygon/0",
                     "is folded");
  // A symmetric bow-tie: its lobes cancel, leaving no area.
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[1,1,0],[1,0,0],[0,1,0]]"), "/surfaces/0/polygon",
                     "zero area");
  // A pentagram turns the same way at every vertex but goes around twice.
  std::string star = "[";
  for (int k = 0; k < 5; ++k) {
    double a = M_PI / 2 + k * 4 * M_PI / 5;
    star += (k ? "," : "") + ("[" + std::to_string(std::cos(a)) + "," + std::to_string(std::sin(a)) + ",0]");
  }
  EXPECT_INPUT_ERROR(withPolygon(star + "]"), "/surfaces/0/polygon", "winds around more than once");
}

TEST(Scene, ZeroAreaPolygonIsRefused) {
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[1,0,0],[2,0,0]]"), "/surfaces/0/polygon", "zero area");
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[1,1,1],[3,3,3],[2,2,2]]"), "/surfaces/0/polygon", "zero area");
}

TEST(Scene, RepeatedVertexIsNamed) {
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[1,0,0],[1,0,0],[0,1,0]]"), "/surfaces/0/polygon/2",
                     "vertex 2 repeats vertex 1");
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[1,0,0],[1,1,0],[0,1,0],[0,0,0]]"), "/surfaces/0/polygon/4",
                     "the last vertex repeats vertex 0");
}

TEST(Scene, NormalComesFromTheFirstThreeVertices) {
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[1,0,0],[2,0,0],[2,1,0],[0,1,0]]"), "/surfaces/0/polygon/1",
                     "vertices 0, 1 and 2 are collinear");
  // The same polygon started at a corner is fine.
  EXPECT_NO_THROW(parseScene(withPolygon("[[2,0,0],[2,1,0],[0,1,0],[0,0,0],[1,0,0]]"), kFile));
}

TEST(Scene, PlanarityToleranceIsTwoPercentOfTheSize) {
  // One corner of a 1 x 1 square lifted by 0.5: each vertex is 0.125 off the mean plane, far
  // beyond 2% of the diagonal (0.028).
  EXPECT_INPUT_ERROR(withPolygon("[[0,0,0],[1,0,0],[1,1,0.5],[0,1,0]]"), "/surfaces/0/polygon/0",
                     "polygon is not planar");
  // The measured Cornell box's walls are out of plane by up to 3.2 mm in 550 mm: accepted.
  EXPECT_NO_THROW(parseScene(withPolygon("[[0,0,0],[550,0,0],[550,550,3.2],[0,550,0]]"), kFile));
}

TEST(Scene, CameraIsChecked) {
  nlohmann::json j = minimal();
  j["camera"] = {{"position", {1, 2, 3}}, {"look_at", {1, 2, 3}}};
  EXPECT_INPUT_ERROR(j.dump(), "/camera/look_at", "must differ from position");
  j["camera"] = {{"position", {0, 0, 0}}, {"look_at", {0, 5, 0}}};  // up defaults to +y
  EXPECT_INPUT_ERROR(j.dump(), "/camera", "up [0.0, 1.0, 0.0] (the default) is parallel to the view direction");
  j["camera"]["up"] = {0, -2, 0};
  EXPECT_INPUT_ERROR(j.dump(), "/camera/up", "is parallel to the view direction");
  j["camera"] = {{"fov_y_deg", 180}};
  EXPECT_INPUT_ERROR(j.dump(), "/camera/fov_y_deg",
                     "expected a number of degrees in (0, 180), got 180 (not below 180)");
  j["camera"] = {{"width", 0}};
  EXPECT_INPUT_ERROR(j.dump(), "/camera/width", "expected an integer in [1, 16384], got 0");
  j["camera"] = {{"height", 1.5}};
  EXPECT_INPUT_ERROR(j.dump(), "/camera/height", "got 1.5");
}

TEST(Scene, HemicubeResolutionIsAnEvenIntegerInRange) {
  auto withResolution = [](nlohmann::json value) {
    nlohmann::json j = minimal();
    j["solver"]["hemicube_resolution"] = value;
    return j.dump();
  };
  const char* path = "/solver/hemicube_resolution";
  EXPECT_INPUT_ERROR(withResolution(0), path, "expected an integer in [2, 8192], got 0");
  EXPECT_INPUT_ERROR(withResolution(127), path, "expected an even integer");
  EXPECT_INPUT_ERROR(withResolution(8194), path, "got 8194");
  EXPECT_INPUT_ERROR(withResolution(1.5), path, "got 1.5");
  EXPECT_INPUT_ERROR(withResolution("3"), path, "got a string");
  EXPECT_INPUT_ERROR(withResolution(true), path, "got a boolean");
  EXPECT_EQ(parseScene(withResolution(512.0), kFile).solver.hemicube_resolution, 512);  // 512.0 is 512
}

TEST(Scene, SolverSettingsAreChecked) {
  auto with = [](const char* key, nlohmann::json value) {
    nlohmann::json j = minimal();
    j["solver"][key] = value;
    return j.dump();
  };
  EXPECT_INPUT_ERROR(with("element_size", 0), "/solver/element_size", "expected a finite number > 0, got 0");
  EXPECT_INPUT_ERROR(with("patch_size", -1), "/solver/patch_size", "expected a finite number > 0, got -1");
  EXPECT_INPUT_ERROR(with("form_factors", "pathtrace"), "/solver/form_factors",
                     "expected one of 'hemicube', 'raycast', 'hybrid', got 'pathtrace'");
  EXPECT_INPUT_ERROR(with("accumulation", "gpu"), "/solver/accumulation",
                     "expected one of 'device', 'cpu', 'device_float', got 'gpu'");
  EXPECT_INPUT_ERROR(with("hemicube_samples", 0), "/solver/hemicube_samples", "got 0");
  EXPECT_INPUT_ERROR(with("raycast", nlohmann::json{{"rays", 4}}), "/solver/raycast/rays", "unknown key 'rays'");
  EXPECT_INPUT_ERROR(with("tolerance", 1), "/solver/tolerance", "expected a number in (0, 1), got 1");
  EXPECT_INPUT_ERROR(with("max_shots", 0), "/solver/max_shots",
                     "expected an integer in [1, 9007199254740992], got 0 (below the minimum 1)");
  EXPECT_INPUT_ERROR(with("matrix_budget_mb", 0), "/solver/matrix_budget_mb", "got 0");
  EXPECT_INPUT_ERROR(with("seed", -1), "/solver/seed",
                     "expected an integer in [0, 18446744073709551615], got -1 (below the minimum 0)");
  EXPECT_INPUT_ERROR(with("batch", 4097), "/solver/batch", "expected an integer in [0, 4096], got 4097");
  EXPECT_EQ(parseScene(with("seed", UINT64_MAX), kFile).solver.seed, UINT64_MAX);

  nlohmann::json j = minimal();
  j["solver"] = {{"patch_size", 0.1}, {"element_size", 0.2}};
  EXPECT_INPUT_ERROR(j.dump(), "/solver/element_size", "element_size 0.2 must not exceed patch_size 0.1");
}

std::string withSolver(const std::string& key, const std::string& jsonValue) {
  return R"({ "materials": { "white": { "reflectance": [0.5, 0.5, 0.5] } },
              "surfaces": [ { "name": "s", "material": "white", "polygon": [[0,0,0],[1,0,0],[0,1,0]] } ],
              "solver": { ")" + key + "\": " + jsonValue + " } }";
}

// Issue 12.3: each number is checked in its own units, before anything converts it, and a
// value out of range names the bound it passes. JSON text (not nlohmann values) so that
// numbers beyond 64 bits reach the parser as the user wrote them.
TEST(Scene, IntegerSettingsNameTheBoundTheyPass) {
  EXPECT_INPUT_ERROR(withSolver("max_shots", "1180591620717411303424"), "/solver/max_shots",  // 2^70
                     "expected an integer in [1, 9007199254740992], got 1.1805916207174113e+21 "
                     "(above the maximum 9007199254740992)");
  EXPECT_INPUT_ERROR(withSolver("max_shots", "9007199254740993"), "/solver/max_shots",
                     "got 9007199254740993 (above the maximum 9007199254740992)");
  EXPECT_EQ(parseScene(withSolver("max_shots", "9007199254740992"), kFile).solver.max_shots, int64_t(1) << 53);
  EXPECT_INPUT_ERROR(withSolver("seed", "18446744073709551616"), "/solver/seed",  // 2^64: a double
                     "got 1.8446744073709552e+19 (above the maximum 18446744073709551615)");
  EXPECT_INPUT_ERROR(withSolver("seed", "-1e300"), "/solver/seed", "got -1e+300 (below the minimum 0)");
  EXPECT_EQ(parseScene(withSolver("seed", "1e19"), kFile).solver.seed, 10000000000000000000u);
  EXPECT_INPUT_ERROR(withSolver("hemicube_resolution", "1e30"), "/solver/hemicube_resolution",
                     "got 1e+30 (above the maximum 8192)");
  EXPECT_INPUT_ERROR(withSolver("hemicube_samples", "1025"), "/solver/hemicube_samples",
                     "expected an integer in [1, 1024], got 1025 (above the maximum 1024)");
  EXPECT_INPUT_ERROR(withSolver("batch", "-1"), "/solver/batch",
                     "expected an integer in [0, 4096], got -1 (below the minimum 0)");
  EXPECT_INPUT_ERROR(withSolver("raycast", R"({"shadow_rays": 0})"), "/solver/raycast/shadow_rays",
                     "expected an integer in [1, 65536], got 0 (below the minimum 1)");
  EXPECT_INPUT_ERROR(withSolver("raycast", R"({"shadow_rays": 70000})"), "/solver/raycast/shadow_rays",
                     "got 70000 (above the maximum 65536)");
}

TEST(Scene, RealSettingsNameTheBoundTheyPass) {
  // 2e13 MiB is 2.1e19 bytes, past 2^64: it used to wrap to 0 bytes in bake.cpp.
  EXPECT_INPUT_ERROR(withSolver("matrix_budget_mb", "2e13"), "/solver/matrix_budget_mb",
                     "expected a number of MiB in [1, 1099511627776], got 20000000000000.0 "
                     "(above the maximum 1099511627776)");
  EXPECT_INPUT_ERROR(withSolver("matrix_budget_mb", "1e-9"), "/solver/matrix_budget_mb",
                     "got 1e-09 (below the minimum 1)");
  EXPECT_EQ(parseScene(withSolver("matrix_budget_mb", "1099511627776"), kFile).solver.matrix_budget_mb, 0x1p40);
  EXPECT_EQ(parseScene(withSolver("matrix_budget_mb", "1"), kFile).solver.matrix_budget_mb, 1.0);
  EXPECT_INPUT_ERROR(withSolver("tolerance", "0"), "/solver/tolerance",
                     "expected a number in (0, 1), got 0 (not above 0)");
  EXPECT_INPUT_ERROR(withSolver("tolerance", "1.5"), "/solver/tolerance", "got 1.5 (not below 1)");
  EXPECT_INPUT_ERROR(withSolver("crease_angle_deg", "181"), "/solver/crease_angle_deg",
                     "expected a number of degrees in [0, 180], got 181 (above the maximum 180)");
  EXPECT_INPUT_ERROR(withSolver("hybrid", R"({"near_field": -1})"), "/solver/hybrid/near_field",
                     "expected a finite number of shooter diameters >= 0, got -1 (below the minimum 0)");
  EXPECT_INPUT_ERROR(withSolver("patch_size", "0"), "/solver/patch_size",
                     "expected a finite number > 0, got 0 (not above 0)");
  EXPECT_INPUT_ERROR(withSolver("element_size", "-1e-300"), "/solver/element_size", "got -1e-300 (not above 0)");
}

TEST(Scene, SolverKeysAreCheckedInTheFilesOrder) {
  // Two errors: the first in the file is the one reported, whatever the table's order.
  std::string text = withSolver("tolerance", R"(5, "max_shots": 0)");
  EXPECT_INPUT_ERROR(text, "/solver/tolerance", "expected a number in (0, 1)");
  text = withSolver("max_shots", R"(0, "tolerance": 5)");
  EXPECT_INPUT_ERROR(text, "/solver/max_shots", "expected an integer in [1, ");
  EXPECT_INPUT_ERROR(withSolver("hemicube_res", "64"), "/solver/hemicube_res",
                     "unknown key 'hemicube_res' (expected one of: form_factors, hemicube_resolution, "
                     "hemicube_samples, hemicube_culling, hemicube_occlusion_culling, hemicube_patch_draw, shadow_ray_culling, accumulation, light_method, light_resolution, raycast, hybrid, refinement, adaptive, patch_size, element_size, "
                     "tolerance, max_shots, matrix_budget_mb, seed, batch, crease_angle_deg, effects)");
  EXPECT_INPUT_ERROR(withSolver("hybrid", R"({"far_field": 1})"), "/solver/hybrid/far_field",
                     "unknown key 'far_field' (expected one of: near_field)");
  EXPECT_INPUT_ERROR(withSolver("raycast", "16"), "/solver/raycast", "expected an object, got a number");
  // The table's dotted keys are nested objects in the file, never flat keys with a dot.
  EXPECT_INPUT_ERROR(withSolver("raycast.shadow_rays", "4"), "/solver/raycast.shadow_rays",
                     "unknown key 'raycast.shadow_rays'");
  EXPECT_INPUT_ERROR(withSolver("hemicube_culling", "1"), "/solver/hemicube_culling",
                     "expected true or false, got a number");
  Scene s = parseScene(withSolver("raycast", R"({"shadow_rays": 4}, "hybrid": {"near_field": 2.5},
                                  "accumulation": "cpu", "form_factors": "hybrid", "hemicube_culling": false,
                                  "crease_angle_deg": 45, "hemicube_samples": 3)"),
                       kFile);
  EXPECT_EQ(s.solver.raycast.shadow_rays, 4);
  EXPECT_EQ(s.solver.hybrid.near_field, 2.5);
  EXPECT_EQ(s.solver.accumulation, "cpu");
  EXPECT_EQ(s.solver.form_factors, FormFactorMethod::Hybrid);
  EXPECT_FALSE(s.solver.hemicube_culling);
  EXPECT_EQ(s.solver.crease_angle_deg, 45.0);
  EXPECT_EQ(s.solver.hemicube_samples, 3);
}

// Names reach surfaces.csv and glTF node names: a control character is refused at load, and
// the message shows it escaped, never raw.
TEST(Scene, ControlCharactersInNamesAreRefused) {
  nlohmann::json j = minimal();
  j["surfaces"][0]["name"] = std::string("a\0b", 3);
  EXPECT_INPUT_ERROR(j.dump(), "/surfaces/0/name",
                     "surface name 'a\\u0000b' has a control character (U+0000 at byte 1); names must be printable");
  j["surfaces"][0]["name"] = "tab\there";
  EXPECT_INPUT_ERROR(j.dump(), "/surfaces/0/name", "'tab\\u0009here' has a control character (U+0009 at byte 3)");
  j["surfaces"][0]["name"] = "del\x7f";
  EXPECT_INPUT_ERROR(j.dump(), "/surfaces/0/name", "(U+007F at byte 3)");
  j["surfaces"][0]["name"] = "caf\xc3\xa9 \"north\", wall";  // UTF-8, quotes and commas are fine
  EXPECT_EQ(parseScene(j.dump(), kFile).surfaces[0].name, "caf\xc3\xa9 \"north\", wall");

  j = minimal();
  j["materials"]["w\nx"] = {{"reflectance", {0.5, 0.5, 0.5}}};
  EXPECT_INPUT_ERROR(j.dump(), "/materials", "material name 'w\\u000ax' has a control character (U+000A at byte 1)");
  j = minimal();
  j["surfaces"][0]["material"] = "whi\x1bte";
  EXPECT_INPUT_ERROR(j.dump(), "/surfaces/0/material", "unknown material 'whi\\u001bte'");
}

// run.json's "settings" of the Cornell box, as the bake wrote it before the settings table
// (sorted keys, the same types), plus solver.refinement and solver.adaptive (issue 11): the
// table must not change a key, a value or a type. Issue 13 added solver.effects ("lights"
// appear only in scenes that have some); issue 11 added solver.adaptive.near_field and the
// contact settings.
TEST(Scene, SettingsJsonOfTheCornellBoxIsUnchanged) {
  Scene s = loadScene(std::string(RADIOSITY_SCENES_DIR) + "/cornell_box.json");
  EXPECT_EQ(settingsJson(s).dump(),
            R"({"camera":{"fov_y_deg":39.3077,"height":512,"look_at":[278.0,273.0,0.0],"position":[278.0,273.0,)"
            R"(-800.0],"up":[0.0,1.0,0.0],"width":512},"solver":{"accumulation":"device",)"
            R"("adaptive":{"contact_rays":0,"contact_reach":0.0,"contact_sources":0,"max_depth":2,"near_field":2.0,"penumbra_rays":256,"shadow_rays":16,"tolerance":0.02},"batch":0,)"
            R"("crease_angle_deg":30.0,"effects":"auto","element_size":15.0,"element_size_derived":false,"form_factors":"hemicube",)"
            R"("hemicube_culling":true,"hemicube_occlusion_culling":false,"hemicube_patch_draw":true,"hemicube_resolution":128,"hemicube_samples":1,"hybrid":{"near_field":1.0},)"
            R"("light_method":"raster","light_resolution":512,)"
            R"("matrix_budget_mb":512.0,"max_shots":200000,"patch_size":60.0,"patch_size_derived":false,)"
            R"("raycast":{"shadow_rays":16},"refinement":"adaptive","seed":1,"shadow_ray_culling":true,"tolerance":0.001}})");
}

TEST(Scene, OverridesApplyBeforeValidation) {
  Scene s = parseScene(kMinimal, kFile,
                       {{"solver.hemicube_resolution", 256},
                        {"camera.width", 64},  // creates the camera
                        {"materials.white.reflectance", {0.1, 0.2, 0.3}}});
  EXPECT_EQ(s.solver.hemicube_resolution, 256);
  ASSERT_TRUE(s.camera);
  EXPECT_EQ(s.camera->width, 64);
  EXPECT_EQ(s.materials[0].reflectance, glm::dvec3(0.1, 0.2, 0.3));
  // Overridden values are checked like the file's.
  EXPECT_INPUT_ERROR(kMinimal, "/solver/hemicube_resolution", "expected an even integer",
                     {{"solver.hemicube_resolution", 127}});
  EXPECT_INPUT_ERROR(kMinimal, "/solver/hemicube_res", "unknown key 'hemicube_res'",
                     {{"solver.hemicube_res", 64}});
}

TEST(Scene, BadOverridePathsAreNamed) {
  const std::vector<Override> into{{"solver.hemicube_resolution", 64}, {"solver.hemicube_resolution.x", 1}};
  EXPECT_INPUT_ERROR(kMinimal, "/solver/hemicube_resolution",
                     "override 'solver.hemicube_resolution.x': 'solver.hemicube_resolution' is a number, "
                     "not an object",
                     into);
  EXPECT_INPUT_ERROR(kMinimal, "/surfaces", "override 'surfaces.0.name': 'surfaces' is an array",
                     {{"surfaces.0.name", "x"}});
  EXPECT_INPUT_ERROR(kMinimal, "/", "override '': empty key path", {{"", 1}});
  EXPECT_INPUT_ERROR(kMinimal, "/solver", "override 'solver..x': empty key in the path", {{"solver..x", 1}});
}

TEST(Scene, SettingsJsonHasEverySettingAfterDefaults) {
  nlohmann::json settings = settingsJson(parseScene(kMinimal, kFile));
  const nlohmann::json& solver = settings.at("solver");
  for (const char* key : {"form_factors", "hemicube_resolution", "patch_size", "element_size", "tolerance",
                          "max_shots", "matrix_budget_mb", "seed", "batch"})
    EXPECT_TRUE(solver.contains(key)) << key;
  EXPECT_DOUBLE_EQ(solver.at("patch_size").get<double>(), std::sqrt(2.0) / 20);
  EXPECT_EQ(solver.at("patch_size_derived"), true);
  EXPECT_EQ(solver.at("element_size_derived"), true);
  EXPECT_TRUE(settings.at("camera").is_null());

  settings = settingsJson(parseScene(kFull, kFile));
  EXPECT_EQ(settings.at("solver").at("patch_size_derived"), false);
  EXPECT_EQ(settings.at("solver").at("hemicube_resolution"), 256);
  EXPECT_EQ(settings.at("camera").at("position"), nlohmann::json({278.0, 273.0, -800.0}));
  EXPECT_EQ(settings.at("camera").at("height"), 256);
}

TEST(Scene, LoadSceneReadsAFileAndNamesAMissingOne) {
  std::string message;
  try {
    loadScene("/nonexistent/dir/x.json");
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_EQ(message, "/nonexistent/dir/x.json: cannot read file: No such file or directory");

  std::string path = testing::TempDir() + "scene_test_minimal.json";
  std::ofstream(path) << kMinimal;
  Scene s = loadScene(path, {{"solver.seed", 3}});
  EXPECT_EQ(s.file, path);
  EXPECT_EQ(s.solver.seed, 3u);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace rad
