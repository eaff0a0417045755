// The saved solution a bake leaves for `radiosity render` (render.bin): the display mesh the
// bake showed with its per-vertex radiance, the materials, the local light sources and the
// camera, so a render with another camera or technique needs no solve. Binary, little-endian
// as written (the byte-order mark rejects a foreign machine's file), with a magic number, a
// version and an FNV-1a checksum of the payload: a corrupt, truncated or foreign file is
// refused with a message naming it, never half-read.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mesh/geometry.h"
#include "output/output.h"
#include "scene/scene.h"

namespace rad {

inline constexpr char kRenderDataMagic[8] = {'R', 'A', 'D', 'R', 'E', 'N', 'D', 'R'};
inline constexpr uint32_t kRenderDataVersion = 1;

// An emitting surface as a local light: its centroid, its area-weighted normal and the power it
// emits (emission x area), a point-like source with a cosine lobe.
struct EmitterLight {
  glm::dvec3 centroid{0.0};
  glm::dvec3 normal{0.0, 0.0, 1.0};
  glm::dvec3 power{0.0};  // W per channel
};

struct RenderData {
  std::optional<Camera> camera;
  double diagonal = 0.0;            // the scene's size (the camera view's near plane)
  glm::dvec3 ambient{0.0};          // the solution's mean reflected radiance, (B - E) / pi, area-weighted
  std::vector<glm::dvec3> vertices;  // the display mesh the bake showed
  std::vector<glm::dvec3> normals;   // per vertex, unit
  std::vector<glm::dvec3> radiance;  // per vertex, L = B / pi (what radiance.exr shows)
  std::vector<uint32_t> triangles;   // three vertex indices each
  std::vector<uint32_t> triangleMaterial;  // per triangle, index into materials
  std::vector<Material> materials;   // names are not kept
  std::vector<Light> lights;         // Scene::lights
  std::vector<EmitterLight> emitters;  // one per surface whose material emits
};

// What render needs from a bake: `display` is the mesh the images show, `vertexL` its radiance,
// elementB the solution per element of `geo` (for the ambient), the emitters from `geo`.
RenderData makeRenderData(const Scene& scene, const Geometry& geo, const Geometry& display,
                          const std::vector<glm::dvec3>& vertexL, const std::vector<glm::dvec3>& elementB);

void writeRenderData(AtomicFile& file, const RenderData& data);  // throws RuntimeError
// Throws InputError naming `path` and what is wrong (not a render.bin, another version, corrupt).
RenderData readRenderData(const std::string& path);

// A Geometry holding only what the camera view draws (vertices, triangles, diagonal).
Geometry viewGeometry(const RenderData& data);

}  // namespace rad
