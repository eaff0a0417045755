#include "output/mesh_export.h"

#include <cerrno>

#include "base/version.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>

#include <tiny_gltf.h>

#include "base/error.h"

namespace rad {
namespace {

// The surfaces of each name (in order of first appearance), as glTF nodes and surfaces.csv
// rows group them.
std::vector<std::vector<uint32_t>> surfacesByName(const Scene& scene) {
  std::vector<std::vector<uint32_t>> groups;
  std::map<std::string, size_t> index;
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    auto [it, inserted] = index.try_emplace(scene.surfaces[s].name, groups.size());
    if (inserted) groups.emplace_back();
    groups[it->second].push_back(s);
  }
  return groups;
}

template <class T>
void append(std::vector<unsigned char>& bytes, const std::vector<T>& values) {
  const size_t at = bytes.size();
  bytes.resize(at + values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(bytes.data() + at, values.data(), values.size() * sizeof(T));
}

// Appends values to buffer 0 as a tightly packed buffer view; returns the view's index.
template <class T>
int addView(tinygltf::Model& m, const std::vector<T>& values, int target) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = m.buffers[0].data.size();
  view.byteLength = values.size() * sizeof(T);
  view.target = target;
  append(m.buffers[0].data, values);
  m.bufferViews.push_back(view);
  return int(m.bufferViews.size() - 1);
}

// A tightly packed buffer view and its accessor (float VEC2 or VEC3); returns the accessor's index.
int addAccessor(tinygltf::Model& m, const std::vector<float>& data, int type, int target, bool minMax) {
  tinygltf::Accessor a;
  a.bufferView = addView(m, data, target);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = type;
  const size_t n = type == TINYGLTF_TYPE_VEC2 ? 2 : 3;
  a.count = data.size() / n;
  if (minMax) {  // required for POSITION
    a.minValues.assign(n, INFINITY);
    a.maxValues.assign(n, -INFINITY);
    for (size_t i = 0; i < data.size(); ++i) {
      a.minValues[i % n] = std::min(a.minValues[i % n], double(data[i]));
      a.maxValues[i % n] = std::max(a.maxValues[i % n], double(data[i]));
    }
  }
  m.accessors.push_back(a);
  return int(m.accessors.size() - 1);
}

int addIndices(tinygltf::Model& m, const std::vector<uint32_t>& indices, uint32_t maxIndex) {
  tinygltf::Accessor a;
  a.bufferView = addView(m, indices, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  a.type = TINYGLTF_TYPE_SCALAR;
  a.count = indices.size();
  a.minValues = {0.0};
  a.maxValues = {double(maxIndex)};
  m.accessors.push_back(a);
  return int(m.accessors.size() - 1);
}

void push3(std::vector<float>& out, const glm::dvec3& v) {
  out.insert(out.end(), {float(v.x), float(v.y), float(v.z)});
}

tinygltf::Material unlitMaterial() {
  tinygltf::Material material;
  material.name = "baked";
  material.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 1.0;
  material.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object{});
  return material;
}

// The atlas image, embedded as the last buffer view (after every accessor's, so their
// alignment holds), as the material's base colour through TEXCOORD_1.
void embedAtlas(tinygltf::Model& m, const GlbAtlas& atlas) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = m.buffers[0].data.size();
  view.byteLength = atlas.png.size();
  m.buffers[0].data.insert(m.buffers[0].data.end(), atlas.png.begin(), atlas.png.end());
  m.bufferViews.push_back(view);
  tinygltf::Image image;
  image.name = "lightmap";
  image.bufferView = int(m.bufferViews.size() - 1);
  image.mimeType = "image/png";
  m.images.push_back(image);
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  m.samplers.push_back(sampler);
  tinygltf::Texture texture;
  texture.source = 0;
  texture.sampler = 0;
  m.textures.push_back(texture);
  m.materials[0].pbrMetallicRoughness.baseColorTexture.index = 0;
  m.materials[0].pbrMetallicRoughness.baseColorTexture.texCoord = 1;
}

}  // namespace

ToneMap toneMapForVertices(const std::vector<glm::dvec3>& vertexRadiance, const DisplayOptions& display) {
  ImageRGB row;
  row.width = int(vertexRadiance.size());
  row.height = 1;
  for (const glm::dvec3& v : vertexRadiance) row.rgb.insert(row.rgb.end(), {float(v.x), float(v.y), float(v.z)});
  return chooseToneMap(row, display);
}

void writeGlb(AtomicFile& file, const Scene& scene, const Geometry& g, const std::vector<glm::dvec3>& radiance,
              const ToneMap& toneMap, const GlbAtlas* atlas) {
  if (radiance.size() != g.vertices.size()) throw RuntimeError(file.path() + ": radiance per vertex does not match the mesh");
  const std::vector<glm::dvec3> normals = vertexNormals(g);
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "radiosity " RADIOSITY_VERSION;
  m.asset.extras = tinygltf::Value(tinygltf::Value::Object{
      {"colour", tinygltf::Value(std::string("COLOR_0: display colour, radiance tone-mapped (exposure, extended "
                                             "Reinhard to white), linear; _RADIANCE: linear radiance B/pi"))},
      {"exposure", tinygltf::Value(toneMap.exposure)},
      {"white", tinygltf::Value(toneMap.white)}});
  m.extensionsUsed = {"KHR_materials_unlit"};
  m.buffers.resize(1);

  m.materials.push_back(unlitMaterial());
  if (atlas && atlas->uv.size() != g.vertices.size())
    throw RuntimeError(file.path() + ": atlas coordinates per vertex do not match the mesh");

  // Triangles per surface, in the geometry's order.
  std::vector<std::vector<uint32_t>> trianglesOf(scene.surfaces.size());
  for (uint32_t t = 0; t < g.triangleCount(); ++t)
    trianglesOf[g.elements[g.triangleElement[t]].surface].push_back(t);
  std::vector<std::vector<uint32_t>> verticesOf(scene.surfaces.size());
  for (uint32_t v = 0; v < g.vertices.size(); ++v) verticesOf[g.vertexSurface[v]].push_back(v);

  tinygltf::Scene gltfScene;
  std::vector<int32_t> local(g.vertices.size(), -1);
  for (const std::vector<uint32_t>& group : surfacesByName(scene)) {
    std::vector<float> position, normal, colour, linear, uv;
    std::vector<uint32_t> indices;
    uint32_t count = 0;
    for (uint32_t s : group)
      for (uint32_t v : verticesOf[s]) {
        local[v] = int32_t(count++);
        push3(position, g.vertices[v]);
        push3(normal, normals[v]);
        push3(linear, radiance[v]);
        if (atlas) uv.insert(uv.end(), {float(atlas->uv[v].x), float(atlas->uv[v].y)});
        const float rgb[3] = {float(radiance[v].x), float(radiance[v].y), float(radiance[v].z)};
        const glm::vec3 display = toneMapLinear(toneMap, rgb);
        colour.insert(colour.end(), {display.r, display.g, display.b});
      }
    for (uint32_t s : group)
      for (uint32_t t : trianglesOf[s])
        for (int k = 0; k < 3; ++k) indices.push_back(uint32_t(local[g.triangles[3 * t + k]]));
    if (indices.empty()) continue;
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = 0;
    prim.attributes["POSITION"] = addAccessor(m, position, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
    prim.attributes["NORMAL"] = addAccessor(m, normal, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    // With an atlas the texture is the colour (COLOR_0 would multiply it). TEXCOORD_1 needs a
    // TEXCOORD_0 (glTF's semantic continuity): both name the one accessor.
    if (atlas)
      prim.attributes["TEXCOORD_0"] = prim.attributes["TEXCOORD_1"] =
          addAccessor(m, uv, TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    else prim.attributes["COLOR_0"] = addAccessor(m, colour, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    prim.attributes["_RADIANCE"] = addAccessor(m, linear, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    prim.indices = addIndices(m, indices, count - 1);
    tinygltf::Mesh mesh;
    mesh.name = scene.surfaces[group[0]].name;
    mesh.primitives.push_back(prim);
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = mesh.name;
    node.mesh = int(m.meshes.size() - 1);
    m.nodes.push_back(node);
    gltfScene.nodes.push_back(int(m.nodes.size() - 1));
  }
  if (atlas) embedAtlas(m, *atlas);
  m.scenes.push_back(gltfScene);
  m.defaultScene = 0;

  std::ofstream out(file.tmpPath(), std::ios::binary);
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, out, false, true) || !(out.flush()))
    throw RuntimeError(file.path() + ": cannot write: " + std::strerror(errno ? errno : EIO));
}

void writePly(AtomicFile& file, const Geometry& g, const std::vector<glm::dvec3>& radiance) {
  static_assert(std::endian::native == std::endian::little, "PLY is written in the machine's byte order");
  if (radiance.size() != g.vertices.size()) throw RuntimeError(file.path() + ": radiance per vertex does not match the mesh");
  const std::vector<glm::dvec3> normals = vertexNormals(g);
  std::ofstream out(file.tmpPath(), std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\n"
         "comment radiosity bake: red green blue are linear radiance L = B/pi per vertex, not tone-mapped\n"
         "element vertex " << g.vertices.size() << "\n"
         "property float x\nproperty float y\nproperty float z\n"
         "property float nx\nproperty float ny\nproperty float nz\n"
         "property float red\nproperty float green\nproperty float blue\n"
         "element face " << g.triangleCount() << "\n"
         "property list uchar int vertex_indices\nend_header\n";
  std::vector<float> row(9);
  for (size_t v = 0; v < g.vertices.size(); ++v) {
    const glm::dvec3 values[3] = {g.vertices[v], normals[v], radiance[v]};
    for (int k = 0; k < 9; ++k) row[k] = float(values[k / 3][k % 3]);
    out.write(reinterpret_cast<const char*>(row.data()), 9 * sizeof(float));
  }
  for (size_t t = 0; t < g.triangleCount(); ++t) {
    char face[13];
    face[0] = 3;
    for (int k = 0; k < 3; ++k) {
      const int32_t index = int32_t(g.triangles[3 * t + k]);
      std::memcpy(face + 1 + 4 * k, &index, 4);
    }
    out.write(face, sizeof face);
  }
  if (!out.flush()) throw RuntimeError(file.path() + ": cannot write: " + std::strerror(errno ? errno : EIO));
}

}  // namespace rad
