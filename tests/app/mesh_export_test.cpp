// baked.glb and baked.ply from the radiosity command, read back by real readers: tinygltf for
// the glTF binary, and a small PLY reader written here from the format's description (header,
// then little-endian binary). Where Blender is installed, it imports both.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "output/output.h"

#include "app/run_radiosity.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using apptest::runCommand;

struct TempDir : apptest::TempDir {
  explicit TempDir(const std::string& name) : apptest::TempDir("mesh_" + name) {}
};

json roomScene() { return json::parse(apptest::roomWithBall(12)); }

fs::path bake(const TempDir& dir, const json& scene) {
  std::ofstream(dir.path / "scene.json") << scene.dump(2);
  std::string log;
  const fs::path out = dir.path / "out";
  EXPECT_EQ(runCommand(std::string(RADIOSITY_BINARY) + " bake " + (dir.path / "scene.json").string() + " --quiet --out " +
                           out.string(),
                       &log),
            0)
      << log;
  return out;
}

// ---- A PLY reader, independent of the writer -------------------------------------------------

struct Ply {
  std::vector<std::string> properties;  // vertex properties, in order
  std::vector<std::vector<float>> vertices;
  std::vector<std::vector<int32_t>> faces;
  std::string error;
};

Ply readPly(const fs::path& path) {
  Ply ply;
  std::ifstream f(path, std::ios::binary);
  std::string line;
  size_t vertexCount = 0, faceCount = 0;
  std::string element;
  bool binaryLE = false, listOk = false;
  if (!std::getline(f, line) || line != "ply") return ply.error = "no 'ply' magic", ply;
  while (std::getline(f, line) && line != "end_header") {
    std::istringstream s(line);
    std::string word;
    s >> word;
    if (word == "format") {
      std::string format, version;
      s >> format >> version;
      binaryLE = format == "binary_little_endian" && version == "1.0";
    } else if (word == "element") {
      size_t n = 0;
      s >> element >> n;
      (element == "vertex" ? vertexCount : faceCount) = n;
    } else if (word == "property") {
      std::string type, name;
      s >> type;
      if (type == "list") {
        std::string countType, indexType;
        s >> countType >> indexType >> name;
        listOk = element == "face" && countType == "uchar" && indexType == "int" && name == "vertex_indices";
      } else {
        s >> name;
        if (element != "vertex" || type != "float") return ply.error = "unexpected property " + line, ply;
        ply.properties.push_back(name);
      }
    } else if (word != "comment") {
      return ply.error = "unexpected header line " + line, ply;
    }
  }
  if (!binaryLE || !listOk) return ply.error = "not binary little-endian with uchar/int face lists", ply;
  for (size_t v = 0; v < vertexCount; ++v) {
    std::vector<float> row(ply.properties.size());
    f.read(reinterpret_cast<char*>(row.data()), std::streamsize(row.size() * sizeof(float)));
    ply.vertices.push_back(row);
  }
  for (size_t i = 0; i < faceCount; ++i) {
    unsigned char n = 0;
    f.read(reinterpret_cast<char*>(&n), 1);
    std::vector<int32_t> face(n);
    f.read(reinterpret_cast<char*>(face.data()), std::streamsize(n * sizeof(int32_t)));
    ply.faces.push_back(face);
  }
  if (!f) ply.error = "file ends early";
  else if (f.peek() != EOF) ply.error = "bytes after the last face";
  return ply;
}

// The floats of a tightly packed float accessor.
std::vector<float> floats(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors[size_t(accessor)];
  const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
  const size_t n = a.count * (a.type == TINYGLTF_TYPE_VEC3 ? 3 : 1);
  std::vector<float> out(n);
  std::memcpy(out.data(), m.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset, n * sizeof(float));
  return out;
}

}  // namespace

TEST(MeshExport, GlbAndPlyReadBackWithTheBakesCounts) {
  TempDir dir("roundtrip");
  const fs::path out = bake(dir, roomScene());
  const json run = json::parse(std::ifstream(out / "run.json"));
  // The meshes are what the images show: the adaptive display mesh (the default), or the grid.
  const bool adaptive = run["refinement"]["mode"] == "adaptive";
  const size_t triangles = adaptive ? run["refinement"]["display_triangles"].get<size_t>()
                                    : run["counts"]["triangles"].get<size_t>();

  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, (out / "baked.glb").string())) << err;
  EXPECT_EQ(m.asset.version, "2.0");
  EXPECT_EQ(m.extensionsUsed, std::vector<std::string>{"KHR_materials_unlit"});
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_TRUE(m.materials[0].extensions.count("KHR_materials_unlit"));
  ASSERT_EQ(m.nodes.size(), 3u);
  EXPECT_EQ(m.nodes[0].name, "room");
  EXPECT_EQ(m.nodes[2].name, "ball");
  size_t vertices = 0, indices = 0;
  float brightestColour = 0, brightestLinear = 0;
  for (const tinygltf::Mesh& mesh : m.meshes) {
    ASSERT_EQ(mesh.primitives.size(), 1u);
    const tinygltf::Primitive& p = mesh.primitives[0];
    EXPECT_EQ(p.mode, TINYGLTF_MODE_TRIANGLES);
    for (const char* name : {"POSITION", "NORMAL", "COLOR_0", "_RADIANCE"}) ASSERT_TRUE(p.attributes.count(name)) << name;
    const size_t n = m.accessors[size_t(p.attributes.at("POSITION"))].count;
    for (const char* name : {"NORMAL", "COLOR_0", "_RADIANCE"})
      EXPECT_EQ(m.accessors[size_t(p.attributes.at(name))].count, n) << mesh.name << " " << name;
    std::vector<float> colour = floats(m, p.attributes.at("COLOR_0")), linear = floats(m, p.attributes.at("_RADIANCE"));
    std::vector<float> normal = floats(m, p.attributes.at("NORMAL"));
    for (size_t i = 0; i < colour.size(); ++i) {
      ASSERT_TRUE(std::isfinite(colour[i]) && colour[i] >= 0 && colour[i] <= 1) << colour[i];
      ASSERT_TRUE(std::isfinite(linear[i]) && linear[i] >= 0) << linear[i];
    }
    for (size_t i = 0; i < n; ++i)
      EXPECT_NEAR(std::hypot(normal[3 * i], normal[3 * i + 1], normal[3 * i + 2]), 1.0, 1e-5);
    if (mesh.name == "light") brightestColour = colour[0], brightestLinear = linear[0];
    vertices += n;
    indices += m.accessors[size_t(p.indices)].count;
  }
  EXPECT_EQ(indices, 3 * triangles);
  EXPECT_GT(brightestLinear, 20.0f);  // the light: about E / pi = 32
  EXPECT_GT(brightestColour, 0.9f);   // shown white

  Ply ply = readPly(out / "baked.ply");
  ASSERT_EQ(ply.error, "");
  EXPECT_EQ(ply.properties, (std::vector<std::string>{"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"}));
  EXPECT_EQ(ply.vertices.size(), vertices);
  EXPECT_EQ(ply.vertices.size(), adaptive ? run["refinement"]["display_vertices"].get<size_t>()
                                          : run["counts"]["vertices"].get<size_t>());
  EXPECT_EQ(ply.faces.size(), triangles);
  for (const auto& v : ply.vertices)
    for (size_t k = 0; k < v.size(); ++k) ASSERT_TRUE(std::isfinite(v[k]) && (k < 6 || v[k] >= 0));
  for (const auto& f : ply.faces) {
    ASSERT_EQ(f.size(), 3u);
    for (int32_t i : f) ASSERT_TRUE(i >= 0 && size_t(i) < ply.vertices.size());
  }
}

TEST(MeshExport, TwoSidedSheetIsLitOnTopOnlyAndSeenFromBelow) {
  // A two-sided sheet halfway up a room, under the light: its top sees the light, its bottom
  // only the floor. A camera under it must see the bottom copy: were the two copies too close
  // for reverse-Z float depth to separate, the first drawn (the top, whose back is black
  // there) would win the depth ties.
  json scene = roomScene();
  scene["solver"]["refinement"] = "uniform";  // both copies on the same grid, vertex for vertex
  scene["surfaces"][2] = json::parse(R"({ "name": "sheet", "material": "white", "two_sided": true,
      "polygon": [[-0.5, 1, 0.5], [0.5, 1, 0.5], [0.5, 1, -0.5], [-0.5, 1, -0.5]] })");
  scene["camera"] = json::parse(R"({ "position": [0, 0.3, 0.1], "look_at": [0, 1, 0], "fov_y_deg": 30,
                                      "width": 32, "height": 32 })");
  TempDir dir("sheet");
  const fs::path out = bake(dir, scene);
  Ply ply = readPly(out / "baked.ply");
  ASSERT_EQ(ply.error, "");
  double top = 0, bottom = 0;
  int nTop = 0, nBottom = 0;
  for (const auto& v : ply.vertices) {
    if (std::abs(v[1] - 1.0f) > 0.01f || std::abs(v[0]) > 0.5f) continue;
    if (v[4] > 0.99f) top += v[6], ++nTop;
    if (v[4] < -0.99f) bottom += v[6], ++nBottom;
  }
  ASSERT_GT(nTop, 0);
  ASSERT_EQ(nBottom, nTop);
  top /= nTop, bottom /= nBottom;
  rad::ImageRGB image = rad::readExr((out / "radiance.exr").string());
  double seen = 0;
  for (int y = 12; y < 20; ++y)
    for (int x = 12; x < 20; ++x) seen += image.rgb[3 * (size_t(y) * 32 + x)] / 64.0;
  std::printf("sheet radiance: top %.3f, bottom %.3f; seen from below %.3f\n", top, bottom, seen);
  EXPECT_LT(bottom, 0.3 * top);
  EXPECT_GT(seen, 0.5 * bottom);
  EXPECT_LT(seen, 2.0 * bottom);
}

TEST(MeshExport, BlenderImportsBoth) {
  if (runCommand("command -v blender") != 0) GTEST_SKIP() << "blender is not installed";
  TempDir dir("blender");
  const fs::path out = bake(dir, roomScene());
  const std::string script = "import bpy\n"
                             "bpy.ops.wm.read_factory_settings(use_empty=True)\n"
                             "bpy.ops.import_scene.gltf(filepath='" + (out / "baked.glb").string() + "')\n"
                             "n = sum(len(o.data.vertices) for o in bpy.data.objects if o.type == 'MESH')\n"
                             // Blender 4 imports PLY with wm.ply_import, Blender 3 with import_mesh.ply.
                             "ply = bpy.ops.wm.ply_import if 'ply_import' in dir(bpy.ops.wm) else bpy.ops.import_mesh.ply\n"
                             "ply(filepath='" + (out / "baked.ply").string() + "')\n"
                             "print('RADIOSITY_IMPORTED', n, len(bpy.data.objects))\n";
  std::ofstream(dir.path / "import.py") << script;
  std::string log;
  ASSERT_EQ(runCommand("blender --background --factory-startup --python " + (dir.path / "import.py").string(), &log), 0) << log;
  EXPECT_NE(log.find("RADIOSITY_IMPORTED"), std::string::npos) << log;
  EXPECT_EQ(log.find("Traceback"), std::string::npos) << log;
}
