// `radiosity bake --lightmap` from the command, read back as a viewer would: baked_lightmap.glb
// by tinygltf and a structural check written here (buffer views inside the buffer, accessors
// inside their views, indices and TEXCOORD_1 in range, the atlas embedded as a PNG), and the
// atlas sampled bilinearly at points over every triangle, area-weighted per surface name, against
// surfaces.csv. Where node and the Khronos glTF validator (npm gltf-validator) are installed,
// the validator checks the file too.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "output/output.h"

#include "app/run_radiosity.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using apptest::readFile;
using apptest::runRadiosity;

struct TempDir : apptest::TempDir {
  explicit TempDir(const std::string& name) : apptest::TempDir("lightmap_" + name) {}
};

// The closed room of mesh_export_test (apptest::roomWithBall): an inward box (a primitive: six charts) with a sphere
// (a chart per facet) and a polygon light. The sphere is finer here: at 12 x 6 facets the
// adaptive display itself (baked.glb) is 2.2% darker on it than surfaces.csv (its direct light
// evaluated at facet corners), at 48 x 24 0.1%.
const std::string kRoom = apptest::roomWithBall(48);

fs::path bake(const TempDir& dir, const std::string& scene, const std::string& flags) {
  const fs::path out = dir.path / "out";
  std::string log;
  EXPECT_EQ(runRadiosity("bake " + scene + " --quiet --out " + out.string() + " " + flags, &log), 0) << log;
  return out;
}

// surfaces.csv: name -> B (radiosity).
std::map<std::string, glm::dvec3> surfaceB(const fs::path& csv) {
  std::map<std::string, glm::dvec3> out;
  const auto rows = apptest::readCsv(csv);
  for (size_t r = 1; r < rows.size(); ++r) out[rows[r][0]] = {std::stod(rows[r][2]), std::stod(rows[r][3]), std::stod(rows[r][4])};
  return out;
}

// The accessor's elements as doubles, after checking it lies inside its view and buffer.
std::vector<double> readFloats(const tinygltf::Model& m, int index, int components) {
  const tinygltf::Accessor& a = m.accessors.at(size_t(index));
  EXPECT_EQ(tinygltf::GetNumComponentsInType(uint32_t(a.type)), components);
  const tinygltf::BufferView& v = m.bufferViews.at(size_t(a.bufferView));
  const tinygltf::Buffer& b = m.buffers.at(size_t(v.buffer));
  const size_t size = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType))) * size_t(components);
  const size_t stride = v.byteStride ? v.byteStride : size;
  EXPECT_LE(v.byteOffset + v.byteLength, b.data.size());
  EXPECT_LE(a.byteOffset + (a.count ? (a.count - 1) * stride + size : 0), v.byteLength);
  EXPECT_EQ(v.byteOffset % 4, 0u);
  std::vector<double> out;
  if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
    for (size_t i = 0; i < a.count; ++i)
      for (int c = 0; c < components; ++c) {
        float f;
        std::memcpy(&f, b.data.data() + v.byteOffset + a.byteOffset + i * stride + size_t(c) * 4, 4);
        out.push_back(f);
      }
  } else {
    EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    for (size_t i = 0; i < a.count; ++i) {
      uint32_t u;
      std::memcpy(&u, b.data.data() + v.byteOffset + a.byteOffset + i * stride, 4);
      out.push_back(u);
    }
  }
  if (!a.minValues.empty())
    for (size_t i = 0; i < out.size(); ++i) {
      EXPECT_GE(out[i], a.minValues[i % size_t(components)] - 1e-6);
      EXPECT_LE(out[i], a.maxValues[i % size_t(components)] + 1e-6);
    }
  return out;
}

glm::dvec3 bilinear(const rad::ImageRGB& im, glm::dvec2 uv, bool& black) {
  const double x = uv.x * im.width - 0.5, y = uv.y * im.height - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  glm::dvec3 out(0.0);
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const int cx = std::clamp(x0 + dx, 0, im.width - 1), cy = std::clamp(y0 + dy, 0, im.height - 1);
      const float* t = &im.rgb[3 * (size_t(cy) * im.width + cx)];
      black = black || (t[0] == 0.0f && t[1] == 0.0f && t[2] == 0.0f);
      const double w = (dx ? x - x0 : 1 - (x - x0)) * (dy ? y - y0 : 1 - (y - y0));
      out += w * glm::dvec3(t[0], t[1], t[2]);
    }
  return out;
}

// Per surface name: the area mean of the atlas as a viewer samples it, and of the display's own
// per-vertex radiance (_RADIANCE, linear over each triangle).
struct Means {
  glm::dvec3 atlas{0.0}, display{0.0};
};

// Structural checks of baked_lightmap.glb, then per node (surface name) the area mean of the
// atlas sampled at 28 symmetric barycentric points of every triangle (their mean is the
// triangle's mean for a linear field). With `noBlack`, checks that no lookup on a triangle whose
// corners are all lit reads a black texel (an unset one bleeding in); not for adaptive bakes,
// whose atlas is black, as the solution, on elements nothing can light.
std::map<std::string, Means> atlasMeans(const fs::path& out, bool noBlack) {
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  EXPECT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, (out / "baked_lightmap.glb").string())) << err;
  const rad::ImageRGB atlas = rad::readExr((out / "lightmap.exr").string());
  EXPECT_EQ(m.images.size(), 1u);
  EXPECT_EQ(m.textures.size(), 1u);
  if (m.images.size() != 1 || m.materials.size() != 1) return {};
  const tinygltf::Image& image = m.images[0];
  EXPECT_GE(image.bufferView, 0);
  EXPECT_EQ(image.mimeType, "image/png");
  EXPECT_TRUE(image.uri.empty());
  EXPECT_EQ(image.width, atlas.width);
  EXPECT_EQ(image.height, atlas.height);
  const tinygltf::BufferView& iv = m.bufferViews.at(size_t(image.bufferView));
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(m.buffers[0].data.data() + iv.byteOffset), 4), "\x89PNG");
  EXPECT_EQ(readFile(out / "lightmap.png").size(), iv.byteLength);
  EXPECT_EQ(m.materials[0].pbrMetallicRoughness.baseColorTexture.index, 0);
  EXPECT_EQ(m.materials[0].pbrMetallicRoughness.baseColorTexture.texCoord, 1);
  std::map<std::string, Means> means;
  size_t blackLookups = 0;
  for (const tinygltf::Node& node : m.nodes) {
    const tinygltf::Primitive& prim = m.meshes.at(size_t(node.mesh)).primitives.at(0);
    EXPECT_EQ(prim.attributes.count("COLOR_0"), 0u);
    EXPECT_EQ(prim.attributes.count("TEXCOORD_1"), 1u);
    EXPECT_EQ(prim.attributes.count("TEXCOORD_0"), 1u);  // glTF: set 1 needs set 0
    const std::vector<double> pos = readFloats(m, prim.attributes.at("POSITION"), 3);
    const std::vector<double> uv = readFloats(m, prim.attributes.at("TEXCOORD_1"), 2);
    const std::vector<double> L = readFloats(m, prim.attributes.at("_RADIANCE"), 3);
    const std::vector<double> idx = readFloats(m, prim.indices, 1);
    EXPECT_EQ(uv.size() / 2, pos.size() / 3);
    for (double c : uv) EXPECT_TRUE(c >= 0.0 && c <= 1.0) << c;
    glm::dvec3 sum(0.0), display(0.0);
    double area = 0.0;
    for (size_t t = 0; t + 2 < idx.size(); t += 3) {
      glm::dvec3 p[3], corner(0.0);
      glm::dvec2 q[3];
      bool lit = true;
      for (int k = 0; k < 3; ++k) {
        const size_t v = size_t(idx[t + k]);
        EXPECT_LT(v, pos.size() / 3);
        p[k] = {pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]}, q[k] = {uv[2 * v], uv[2 * v + 1]};
        corner += glm::dvec3(L[3 * v], L[3 * v + 1], L[3 * v + 2]) / 3.0;
        lit = lit && L[3 * v] + L[3 * v + 1] + L[3 * v + 2] > 0.0;
      }
      const double A = 0.5 * glm::length(glm::cross(p[1] - p[0], p[2] - p[0]));
      glm::dvec3 mean(0.0);
      int n = 0;
      for (int i = 0; i <= 6; ++i)
        for (int j = 0; i + j <= 6; ++j, ++n) {
          bool black = false;
          mean += bilinear(atlas, (double(6 - i - j) * q[0] + double(i) * q[1] + double(j) * q[2]) / 6.0, black);
          blackLookups += black && lit;
        }
      sum += A * mean / double(n), display += A * corner, area += A;
    }
    means[node.name] = {sum / area, display / area};
  }
  if (noBlack) {
    EXPECT_EQ(blackLookups, 0u) << "bilinear lookups on triangles that read a black texel";
  }
  return means;
}

// The atlas's mean per surface within 0.5% of surfaces.csv (the solution's area-weighted B / pi)
// and, with `display`, of the display's own (what baked.glb and radiance.exr show). The adaptive
// display interpolates light into elements nothing can light (a floor under a block: 1.3% of
// the Cornell floor's mean), where the atlas holds the solution's value instead, so there the
// two differ (printed, not checked). `tolerance`: the atlas against surfaces.csv.
void expectMeansMatch(const fs::path& out, bool display, double tolerance = 0.005) {
  const auto B = surfaceB(out / "surfaces.csv");
  const auto means = atlasMeans(out, display);
  EXPECT_EQ(means.size(), B.size());
  for (const auto& [name, b] : B) {
    ASSERT_TRUE(means.count(name)) << name;
    const Means& m = means.at(name);
    for (int c = 0; c < 3; ++c) {
      const double want = b[c] / M_PI;  // the atlas holds radiance L = B / pi
      if (display) {
        EXPECT_NEAR(m.atlas[c], m.display[c], 0.005 * m.display[c]) << name << " channel " << c;
      }
      EXPECT_NEAR(m.atlas[c], want, tolerance * want) << name << " channel " << c;
    }
    std::printf("%-12s atlas/display %+.3f%%  atlas/surfaces.csv %+.3f%%  display/surfaces.csv %+.3f%% (green)\n",
                name.c_str(), 100 * (m.atlas[1] / m.display[1] - 1), 100 * (m.atlas[1] * M_PI / b[1] - 1),
                100 * (m.display[1] * M_PI / b[1] - 1));
  }
}

void expectChartsApart(const fs::path& out) {
  const json run = json::parse(readFile(out / "run.json"));
  ASSERT_TRUE(run.contains("lightmap"));
  const json& charts = run["lightmap"]["charts"];
  ASSERT_GT(charts.size(), 0u);
  for (size_t a = 0; a < charts.size(); ++a)
    for (size_t b = 0; b < a; ++b) {
      const json &A = charts[a], &B = charts[b];
      const int ax = A["x"], ay = A["y"], aw = A["width"], ah = A["height"];
      const int bx = B["x"], by = B["y"], bw = B["width"], bh = B["height"];
      EXPECT_TRUE(ax + aw <= bx || bx + bw <= ax || ay + ah <= by || by + bh <= ay) << a << " and " << b << " overlap";
    }
}

TEST(LightmapBake, CornellAtlasMeansMatchSurfacesCsv) {
  TempDir dir("cornell");
  const fs::path out = bake(dir, std::string(RADIOSITY_SCENES_DIR) + "/cornell_box.json", "--lightmap");
  expectChartsApart(out);
  expectMeansMatch(out, false);
}

TEST(LightmapBake, UniformCornellAtlasMeansMatchSurfacesCsv) {
  TempDir dir("uniform");
  const fs::path out =
      bake(dir, std::string(RADIOSITY_SCENES_DIR) + "/cornell_box.json", "--lightmap --set solver.refinement=uniform");
  expectChartsApart(out);
  expectMeansMatch(out, true);
}

TEST(LightmapBake, PrimitiveRoomAtlasMeansMatchSurfacesCsv) {
  TempDir dir("room");
  std::ofstream(dir.path / "room.json") << kRoom;
  const fs::path out = bake(dir, (dir.path / "room.json").string(), "--lightmap");
  expectChartsApart(out);
  // 0.75%: at 8 elements a side the room's atlas is 0.55% below the display (texel centres
  // against the display's falloff into the corners), and the display, extrapolated to the
  // faces' borders (solve/adaptive_display.h), 0.13% below the solution's mean (+0.18% before).
  expectMeansMatch(out, false, 0.0075);
  const json run = json::parse(readFile(out / "run.json"));
  EXPECT_GT(run["lightmap"]["charts"].size(), 6u + 1u + 6u);  // six room faces, the light, the sphere's facets
}

TEST(LightmapBake, UniformPrimitiveRoomAtlasMeansMatchSurfacesCsv) {
  TempDir dir("roomu");
  std::ofstream(dir.path / "room.json") << kRoom;
  expectMeansMatch(bake(dir, (dir.path / "room.json").string(), "--lightmap --set solver.refinement=uniform"), true);
}

// Nor an earlier bake's: a bake into the same directory without the flag takes them away, and
// leaves the user's own files.
TEST(LightmapBake, NoLightmapFilesWithoutTheFlag) {
  TempDir dir("none");
  std::ofstream(dir.path / "room.json") << kRoom;
  const fs::path earlier = bake(dir, (dir.path / "room.json").string(), "--lightmap --debug-view shots");
  ASSERT_TRUE(fs::exists(earlier / "lightmap.exr"));
  ASSERT_TRUE(fs::exists(earlier / "debug_shots.csv"));
  std::ofstream(earlier / "notes.txt") << "mine";
  const fs::path out = bake(dir, (dir.path / "room.json").string(), "");
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  EXPECT_TRUE(fs::exists(out / "baked.glb"));
  for (const char* f : {"lightmap.exr", "lightmap.png", "baked_lightmap.glb", "debug_shots.csv", "debug_shots.png"})
    EXPECT_FALSE(fs::exists(out / f)) << f;
  EXPECT_FALSE(json::parse(readFile(out / "run.json")).contains("lightmap"));
}

// The Khronos glTF validator, where it is installed: RADIOSITY_GLTF_VALIDATOR names a directory
// holding node_modules/gltf-validator (npm install gltf-validator there), default /tmp/gltfv.
TEST(LightmapBake, KhronosValidatorFindsNoErrors) {
  const char* env = std::getenv("RADIOSITY_GLTF_VALIDATOR");
  const fs::path dir = env ? env : "/tmp/gltfv";
  if (!fs::exists(dir / "node_modules/gltf-validator") || apptest::runCommand("node --version") != 0)
    GTEST_SKIP() << "node or gltf-validator not installed in " << dir;
  TempDir tmp("validator");
  std::ofstream(tmp.path / "room.json") << kRoom;
  const fs::path out = bake(tmp, (tmp.path / "room.json").string(), "--lightmap");
  std::ofstream(tmp.path / "validate.js") << "const v = require('" << (dir / "node_modules/gltf-validator").string()
                                          << "');\nconst fs = require('fs');\n"
                                             "v.validateBytes(new Uint8Array(fs.readFileSync(process.argv[2])))"
                                             ".then(r => { console.log(JSON.stringify(r.issues)); "
                                             "process.exit(r.issues.numErrors > 0 ? 1 : 0); })"
                                             ".catch(e => { console.log(e); process.exit(2); });\n";
  for (const char* f : {"baked_lightmap.glb", "baked.glb"}) {
    std::string log;
    EXPECT_EQ(apptest::runCommand("node " + (tmp.path / "validate.js").string() + " " + (out / f).string(), &log), 0)
        << f << ": " << log;
  }
}

}  // namespace
