// The patch draw (solver.hemicube_patch_draw): on lavapipe a hemicube face's cost is its
// triangles' setup, not its pixels, so a patch that is a planar quad whose elements are exactly
// an nu x nv grid of its bilinear map is drawn as its 2 triangles instead of 2 nu nv, and the
// fragment shader (hemicube_patch.frag) finds the element: an exact inverse bilinear map of the
// point in the patch's 2D frame, clamped to the grid. The walls and blocks of the measured
// Cornell box are not parallelograms, so interpolating (u, v) affinely would be wrong. Every
// other patch (curved, twisted, triangles, irregular grids) keeps its element triangles.
// Host-side only: the list the hemicube mesh uploads.
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include "mesh/geometry.h"
#include "shaders/raster_layout.h"

namespace rad {

// A patch is drawn whole only where every grid point lies within this fraction of the patch's
// diagonal of its bilinear map and of its plane: far below float precision's reach in the
// item buffer, and below the hemicube's offset off its own surface (1e-5 of the scene), so a
// neighbour drawn flat cannot rise past a shooter's eye. The Cornell box's left wall (twisted by
// 3.2 mm over 559 mm: 1e-4 of a 60 mm patch) is not planar by this measure.
inline constexpr double kPatchDrawTolerance = 1e-6;

// A patch's element grid: its corner vertices (counter-clockwise, Geometry::vertices ids) and
// cell counts, i from corner 0 towards 1, j towards 3; element (i, j) is firstElement + j nu + i,
// or, transposed (the reversed copy of a two-sided surface), firstElement + i nv + j.
struct PatchGrid {
  uint32_t corner[4] = {0, 0, 0, 0};
  uint32_t nu = 0, nv = 0;
  bool transposed = false;
};
// The grid, where the patch is a strictly convex planar quad whose elements are its bilinear
// grid, checked from the elements' vertex ids and positions; nothing otherwise.
std::optional<PatchGrid> planarGrid(const Geometry& geo, uint32_t patch, double tolerance = kPatchDrawTolerance);
// Its frame and grid for the shader.
gpu::PatchDraw patchDraw(const Geometry& geo, const Patch& patch, const PatchGrid& grid);

// The triangles a hemicube face draws, in Geometry's order: its triangles, or with wholePatches
// each drawable patch's element triangles replaced, where its first one was, by its 2
// triangles (corners 0 1 2 and 0 2 3) tagged RAD_PATCH_DRAW | the index of its PatchDraw.
struct DrawTriangles {
  std::vector<uint32_t> corners;  // 3 Geometry::vertices ids per triangle
  std::vector<uint32_t> tag;      // per triangle: its element, or a patch draw
  std::vector<uint32_t> surface;  // per triangle
  std::vector<gpu::PatchDraw> patches;
  size_t count() const { return tag.size(); }
};
DrawTriangles drawTriangles(const Geometry& geo, bool wholePatches);

}  // namespace rad
