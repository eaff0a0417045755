// Baked meshes a person can open: the geometry's vertices (split per surface and across
// creases, geometry.h) and triangles, with per-vertex radiance.
//
// baked.glb, glTF 2.0 binary (tinygltf): one node and mesh per surface name, each one
// triangle primitive with
//   POSITION, NORMAL   float vec3 (normals: area-weighted element normals),
//   COLOR_0            float vec3, the display colour: radiance tone-mapped as preview.png is
//                      (same exposure), kept linear, as glTF vertex colours are,
//   _RADIANCE          float vec3, linear radiance L = B / pi, the data,
// and one material, "baked": KHR_materials_unlit with a white base colour, so that a viewer
// shows COLOR_0 as it is, unlit. asset.extras records the exposure and white point.
//
// baked.ply, binary little-endian PLY: vertices with float x y z nx ny nz red green blue,
// where red green blue is the linear radiance L = B / pi (not tone-mapped, may exceed 1);
// faces as lists of 3 vertex indices (uchar count, int indices).
#pragma once
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mesh/geometry.h"
#include "output/output.h"
#include "scene/scene.h"

namespace rad {

// A lightmap atlas for writeGlb (baked_lightmap.glb, output/lightmap.h): TEXCOORD_1 (and
// TEXCOORD_0, the same accessor: glTF wants set 0 before set 1) per vertex of the mesh, and the tone-mapped atlas (lightmap.png's bytes), embedded in the binary chunk as
// the unlit material's base colour texture (linear filtering, clamped); COLOR_0 is left out.
struct GlbAtlas {
  const std::vector<glm::dvec2>& uv;
  std::vector<unsigned char> png;
};

// vertexRadiance: L per vertex of g. Throws RuntimeError naming the file when it cannot write.
void writeGlb(AtomicFile& file, const Scene& scene, const Geometry& g, const std::vector<glm::dvec3>& vertexRadiance,
              const ToneMap& toneMap, const GlbAtlas* atlas = nullptr);
void writePly(AtomicFile& file, const Geometry& g, const std::vector<glm::dvec3>& vertexRadiance);

// The tone map for the meshes when there is no camera image: chosen from the vertex colours.
ToneMap toneMapForVertices(const std::vector<glm::dvec3>& vertexRadiance, const DisplayOptions& display = {});

}  // namespace rad
