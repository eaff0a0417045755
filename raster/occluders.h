// Occluders for the cluster culler's occlusion test (compute/shaders/cull_tests.glsl's
// `occluded`): the pieces of the drawn triangle list that are convex planar polygons tiled
// watertight by their triangles in the vertex buffer's floats (walls and their door pieces,
// floors, ceilings, polygon blocks' faces, box primitives' faces), found once on the host; and,
// per eye, the few whose shadows are largest. A face then skips a cluster that lies wholly in one
// of their shadows: the polygon's own triangles cover every pixel it could win, nearer.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "shaders/cull_layout.h"

namespace rad {

struct Occluder {
  std::vector<glm::vec3> corners;  // counter-clockwise seen from the front, as drawn (no collinear ones)
  glm::dvec3 normal{0.0};          // unit, towards the front
  double offset = 0.0;     // the least normal.v over its vertices: the plane through its farthest part
  double thickness = 0.0;  // the greatest normal.v less `offset`
  glm::dvec3 centre{0.0};  // of its corners, and the farthest corner from it
  double radius = 0.0;
};

// The pieces of one surface each (positions: 3 per triangle, as drawn; surface: one per
// triangle) that are edge-connected, coplanar triangles facing one way whose directed edges
// pair up inside and whose outline is one convex loop of at most CULL_OCCLUDER_EDGES corners, a
// disk (V - E + F = 1), its vertices within `planarity` of one plane; only those behind which
// some of the scene's box [sceneMin, sceneMax] lies by 1% of its diagonal (a room's outer walls
// hide nothing), of at
// least minArea (a sphere's facets would seldom hide a cluster). A piece with a T-vertex or a
// crack (its edges do not pair up) is none.
std::vector<Occluder> findOccluders(std::span<const glm::vec3> positions, std::span<const uint32_t> surface,
                                    const glm::dvec3& sceneMin, const glm::dvec3& sceneMax, double planarity,
                                    double minArea = 0.0);

// For one view (a hemicube face: its eye in float, as the vertex shader sees it, and its
// frustum), up to CULL_MAX_OCCLUDERS occluders by the solid angle of their part inside the
// frustum: those whose plane has the eye in front of it by at least twice the near distance plus
// their thickness, so that no point of them is clipped by the near plane, and by 1/64 of the
// distance to their part in the frustum (not seen nearly edge-on). edgeSlack:
// CullOccluderSet::edgeSlack.
gpu::CullOccluderSet pickOccluders(std::span<const Occluder> occluders, const FaceProjection& view, float edgeSlack);

}  // namespace rad
