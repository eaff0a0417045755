// The lightmap atlas (`radiosity bake --lightmap`): the baked radiance as a texture.
//
// Charts: the triangles of a surface connected through shared vertices whose normals are within
// 2 degrees of the chart's first triangle's form a chart: a polygon surface is one chart (also
// one not quite planar, as the Cornell box's left wall), a mesh or primitive one per flat group
// of facets (a box face, a flat OBJ floor, each facet of a sphere). A chart is projected onto
// the plane of its first triangle (u along its first edge, v = n x u): isometric for a flat
// chart (every texel covers texel^2 of its surface, so a texel mean is an area mean), within
// 1 - cos 2deg = 0.06% for the others.
//
// Texels hold the display's own interpolation (per-vertex radiance, linear over each
// triangle), sampled at the texel centres: texels are `texel` across, finer than elements
// (element_size / 2^adaptive.max_depth by default, the display's finest cell). A texel whose
// centre lies within 0.75 texel outside its chart's triangles takes the value of the nearest
// point of them, so bilinear sampling anywhere on a triangle reads no unset texel; then
// `gutter` rings of texels around each chart are dilated (the mean of their set neighbours),
// so filtering and mipmapping do not bleed black into chart borders. Charts are packed on
// shelves, tallest first, each in its own rectangle with the gutter inside: charts never overlap.
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mesh/geometry.h"
#include "output/output.h"
#include "scene/scene.h"

namespace rad {

struct LightmapOptions {
  double texel = 0.0;   // texel edge in scene units (> 0)
  int gutter = 2;       // dilated texels around each chart
  int maxSize = 8192;   // the atlas's largest side: `texel` grows until the atlas fits
};

struct LightmapChart {
  uint32_t surface = 0;  // Geometry element surface
  int x = 0, y = 0, width = 0, height = 0;  // its rectangle in the atlas, gutter included
  glm::dvec3 origin{0.0}, u{0.0}, v{0.0};   // plane frame: texel coordinates (p-origin).u / texel
};

// Per texel: what set it.
enum class TexelKind : uint8_t { Empty, Covered, Edge, Dilated };

struct Lightmap {
  ImageRGB image;  // linear radiance L = B / pi, row 0 at the top (v = 0 in glTF)
  double texel = 0.0;
  int gutter = 0;
  std::vector<LightmapChart> charts;
  std::vector<uint32_t> triangleChart;  // per triangle of the geometry
  std::vector<int32_t> texelChart;      // per texel: the chart whose rectangle holds it, -1 none
  std::vector<TexelKind> texelKind;     // per texel
};

// vertexL: radiance per vertex of g. flat (empty, or one per triangle of g): a triangle with a
// value is filled with it instead of its vertices' interpolation (the bake passes the solution's
// value for display triangles on elements nothing can light, such as a floor under a block:
// the display interpolates light into them from their lit neighbours, which no view shows but
// an atlas would). Throws RuntimeError when the options are not usable.
Lightmap buildLightmap(const Geometry& g, const std::vector<glm::dvec3>& vertexL, const LightmapOptions& options,
                       const std::vector<std::optional<glm::dvec3>>& flat = {});

// A point of chart `chart` in atlas pixel coordinates (x right, y down; texel (i, j) spans
// [i, i + 1) x [j, j + 1)).
glm::dvec2 atlasPoint(const Lightmap& map, uint32_t chart, const glm::dvec3& p);

// The geometry with each vertex split per chart it belongs to (a vertex where two charts meet
// has one atlas coordinate in each), every triangle its own element: for baked_lightmap.glb.
struct ChartedMesh {
  Geometry geometry;
  std::vector<glm::dvec3> vertexL;  // radiance per vertex of geometry
  std::vector<glm::dvec2> uv;       // atlas coordinates in [0, 1], glTF's convention (v down)
};
ChartedMesh chartedMesh(const Geometry& g, const std::vector<glm::dvec3>& vertexL, const Lightmap& map);

// The lightmap outputs of a bake: lightmap.exr (linear radiance, float RGB), lightmap.png (the
// atlas through `toneMap`, the camera view's, to sRGB) and baked_lightmap.glb (the charted
// mesh showing lightmap.png through TEXCOORD_1, output/mesh_export.h). Returns the atlas.
struct LightmapFiles {
  AtomicFile &exr, &png, &glb;
};
Lightmap writeLightmapFiles(const LightmapFiles& files, const Scene& scene, const Geometry& g,
                            const std::vector<glm::dvec3>& vertexL, const ToneMap& toneMap,
                            const LightmapOptions& options, const std::vector<std::optional<glm::dvec3>>& flat = {});

}  // namespace rad
