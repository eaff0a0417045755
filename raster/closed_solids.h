// Closed solids of a triangle list, for back-face cluster culling (compute/'s ClusterSolids):
// the connected pieces of the mesh, as the vertex buffer holds it, in which every edge is shared
// by exactly two triangles wound opposite ways (watertight in float, with no T-vertex), that
// enclose a positive volume (fronts outward, so an eye outside sees only their fronts first).
// A box, sphere or torus primitive, or a closed OBJ part, is one, and so is the outer copy of a
// two-sided one; its reversed inner copy (facing in) is not, nor a room's walls (separate
// surfaces, or an inward box), an open block or a polygon.
// Assumed, not tested: a solid does not pass through itself inside out (no region of negative
// winding), which no primitive and no well-formed mesh does.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "cull_kernel.h"

namespace rad {

// positions: 3 per triangle, as drawn; surface: one per triangle. A solid is a piece of one
// surface, and a flat surface (all its triangles facing one way: a polygon) has none, so
// the Cornell box's walls and blocks cost next to nothing here.
vk::ClusterSolids closedSolids(std::span<const glm::vec3> positions, std::span<const uint32_t> surface);

// Ids by surface and exact float position (bitwise-equal vertices are rasterized identically;
// +0 and -0 are one point), numbered in sorted order, for the positions of the triangles
// `tris`; positions of other triangles get ClusterSolids::kNoSolid.
std::vector<uint32_t> vertexIds(std::span<const glm::vec3> positions, std::span<const uint32_t> surface,
                                const std::vector<uint32_t>& tris);

}  // namespace rad
