// Materials that do not come from the scene's "materials" alone: an OBJ's .mtl (Kd as
// reflectance, Ke as emission, for usemtl names the scene does not map: the JSON mapping wins),
// and a box's per-face "materials".
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "base/error.h"
#include "scene/scene.h"

namespace rad {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("radiosity_materials_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Two quads, one per usemtl name; the .mtl defines both (and a comment, and keys we ignore).
const char* kObj = R"(mtllib two.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
usemtl red
f 1 2 3 4
usemtl lamp
f 5 6 7 8
)";
const char* kMtl = R"(# two materials
newmtl red
Ns 10
Kd 0.8 0.1 0.1
Ks 0.5 0.5 0.5
newmtl lamp
Kd 0.2 0.2 0.2
Ke 4 3 2
)";

Scene loadWith(const fs::path& dir, const std::string& meshMaterials) {
  std::ofstream(dir / "two.obj") << kObj;
  std::ofstream(dir / "two.mtl") << kMtl;
  std::ofstream(dir / "scene.json") << R"({"materials": {"grey": {"reflectance": [0.5, 0.5, 0.5]},
      "blue": {"reflectance": [0.1, 0.1, 0.7]}},
    "surfaces": [{"name": "m", "material": "grey", "mesh": {"file": "two.obj")" +
                                           meshMaterials + R"(}}]})";
  return loadScene((dir / "scene.json").string());
}

TEST(ObjMtl, KdIsTheReflectanceAndKeTheEmissionOfNamesTheSceneDoesNotMap) {
  const fs::path dir = scratch("mtl");
  const Scene scene = loadWith(dir, "");
  const Surface& s = scene.surfaces.at(0);
  ASSERT_EQ(s.facets.size(), 2u);
  const Material& red = scene.materials.at(s.facets[0].material);
  const Material& lamp = scene.materials.at(s.facets[1].material);
  // Exactly the file's numbers: they are parsed, not computed.
  EXPECT_EQ(red.reflectance, glm::dvec3(0.8, 0.1, 0.1));
  EXPECT_EQ(red.emission, glm::dvec3(0.0));
  EXPECT_EQ(lamp.reflectance, glm::dvec3(0.2, 0.2, 0.2));
  EXPECT_EQ(lamp.emission, glm::dvec3(4, 3, 2));
  EXPECT_EQ(red.name, "two.obj:red");
  // The .mtl is an input of the bake (an output may not overwrite it; run.json lists it).
  EXPECT_NE(std::find(scene.inputFiles.begin(), scene.inputFiles.end(), (dir / "two.mtl").string()),
            scene.inputFiles.end());
  fs::remove_all(dir);
}

TEST(ObjMtl, TheJsonMappingWinsOverTheMtl) {
  const fs::path dir = scratch("wins");
  const Scene scene = loadWith(dir, R"(, "materials": {"red": "blue"})");
  const Surface& s = scene.surfaces.at(0);
  ASSERT_EQ(s.facets.size(), 2u);
  EXPECT_EQ(scene.materials.at(s.facets[0].material).name, "blue");
  EXPECT_EQ(scene.materials.at(s.facets[0].material).reflectance, glm::dvec3(0.1, 0.1, 0.7));
  EXPECT_EQ(scene.materials.at(s.facets[1].material).emission, glm::dvec3(4, 3, 2));  // unmapped: the .mtl's
  fs::remove_all(dir);
}

TEST(ObjMtl, ABadKdNamesTheMtlAndItsLine) {
  const fs::path dir = scratch("bad");
  std::ofstream(dir / "two.obj") << kObj;
  std::ofstream(dir / "two.mtl") << "newmtl red\nKd 0.5 nan 0.5\n";
  std::ofstream(dir / "scene.json") << R"({"materials": {"grey": {"reflectance": [0.5, 0.5, 0.5]}},
    "surfaces": [{"name": "m", "material": "grey", "mesh": {"file": "two.obj"}}]})";
  try {
    loadScene((dir / "scene.json").string());
    FAIL() << "a Kd of nan was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/surfaces/0/mesh/file"), std::string::npos) << what;
    EXPECT_NE(what.find("mtllib 'two.mtl' line 2: Kd"), std::string::npos) << what;
  }
  fs::remove_all(dir);
}

const char* kBoxScene = R"({"materials": {"white": {"reflectance": [0.5, 0.5, 0.5]},
    "red": {"reflectance": [0.6, 0.1, 0.1]}, "light": {"reflectance": [0, 0, 0], "emission": [1, 1, 1]}},
  "surfaces": [{"name": "room", "material": "white",
                "box": {"size": [2, 1, 1], "inward": true, "materials": BOX}}]})";

Scene boxScene(const std::string& materials) {
  std::string text = kBoxScene;
  text.replace(text.find("BOX"), 3, materials);
  return parseScene(text, "box.json");
}

TEST(BoxMaterials, EachNamedFaceTakesItsMaterialAndTheOthersTheSurfaces) {
  const Scene scene = boxScene(R"({"-x": "red", "+y": "light"})");
  const Surface& s = scene.surfaces.at(0);
  ASSERT_EQ(s.facets.size(), 6u);
  for (const Facet& f : s.facets) {
    // The face is known by where it lies: its centroid's largest coordinate.
    glm::dvec3 c(0.0);
    for (const glm::dvec3& p : f.polygon) c += p / double(f.polygon.size());
    const std::string& name = scene.materials.at(f.material).name;
    if (c.x < -0.9) EXPECT_EQ(name, "red");
    else if (c.y > 0.4) EXPECT_EQ(name, "light");
    else EXPECT_EQ(name, "white") << c.x << " " << c.y << " " << c.z;
  }
}

TEST(BoxMaterials, AnUnknownFaceOrMaterialIsRefusedWithItsPath) {
  auto message = [](const std::string& materials) {
    try {
      boxScene(materials);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(R"({"top": "red"})").find("box.json: /surfaces/0/box/materials"), std::string::npos)
      << message(R"({"top": "red"})");
  EXPECT_NE(message(R"({"+z": "gold"})").find("box.json: /surfaces/0/box/materials/+z: unknown material"),
            std::string::npos)
      << message(R"({"+z": "gold"})");
}

}  // namespace
}  // namespace rad
