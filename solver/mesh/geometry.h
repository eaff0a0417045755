// Meshing: each surface is cut into patches (the shooters) and each patch into elements (the
// receivers). Elements of a surface share the vertices of one grid, so per-vertex radiosity
// interpolates without T-vertex cracks inside a surface; surfaces never share vertices, so
// walls do not bleed into each other at corners.
//
// Surfaces made of facets (meshes, primitives) mesh each facet as a polygon, with one grid
// count along every shared edge (Facet::planLength). Facets meeting at an edge share its
// vertices when the angle between their normals is at most solver.crease_angle_deg; across a
// sharper edge (a box's), an edge shared by more than two facets (non-manifold) or one whose
// facets face opposite ways, each side has its own vertices. A corner's vertex is shared by
// the facets around it that are joined through smooth edges.
//
// A two-sided surface is meshed twice: the second copy has every element reversed and sits
// kTwoSidedOffset x the scene diagonal behind the first, along the vertex normals, far enough
// for reverse-Z float depth to tell the two apart; each side shoots and receives on its own.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "scene/scene.h"

namespace rad {

constexpr double kTwoSidedOffset = 1e-4;

struct Element {
  uint32_t surface = 0;
  uint32_t patch = 0;
  uint32_t material = 0;
  double area = 0.0;
  glm::dvec3 centroid{0.0};
  glm::dvec3 normal{0.0};
  uint32_t vertex[4] = {0, 0, 0, 0};  // indices into Geometry::vertices, counter-clockwise
  uint32_t vertexCount = 0;           // 3 or 4
};

struct Patch {
  uint32_t surface = 0;
  uint32_t firstElement = 0;  // a patch's elements are contiguous
  uint32_t elementCount = 0;
  double area = 0.0;
  glm::dvec3 centroid{0.0};
  glm::dvec3 normal{0.0};
  glm::dvec3 corner[4];  // counter-clockwise
  uint32_t cornerCount = 0;
};

struct Geometry {
  std::vector<Patch> patches;
  std::vector<Element> elements;
  std::vector<glm::dvec3> vertices;     // grid vertices, shared within a surface
  std::vector<uint32_t> vertexSurface;  // the surface each vertex belongs to
  // Triangles for rasterization and ray casting: three vertex indices each, and the element
  // each belongs to (an element is one or two triangles).
  std::vector<uint32_t> triangles;
  std::vector<uint32_t> triangleElement;
  glm::dvec3 boundsMin{0.0}, boundsMax{0.0};
  double diagonal = 0.0;  // length of the bounding box diagonal: the scene's size
  double totalArea = 0.0;
  std::vector<std::string> warnings;

  size_t triangleCount() const { return triangleElement.size(); }
};

// Patch and element sizes come from scene.solver. Throws InputError when the element count
// would exceed maxElements (the message says how many it would have been), before allocating.
Geometry buildGeometry(const Scene& scene, uint64_t maxElements = 50'000'000);
// That refusal, for a count of `elements`; nothing when it is within maxElements.
void checkElementCount(const Scene& scene, uint64_t elements, uint64_t maxElements);

// How many patches and elements buildGeometry would make, without making them.
struct MeshCounts {
  uint64_t patches = 0, elements = 0;
};
MeshCounts countMesh(const Scene& scene);
// The elements one surface would make, in double so that absurd sizes cannot overflow.
double estimateElements(const Surface& surface, double patchSize, double elementSize);

// Area-weighted average of the per-element values around each vertex (same surface only).
std::vector<glm::dvec3> vertexAverage(const Geometry& g, const std::vector<glm::dvec3>& perElement);
// Area-weighted average of the normals of the elements around each vertex, unit length.
std::vector<glm::dvec3> vertexNormals(const Geometry& g);
// Per element, the largest distance from its centroid to a corner (its bounding sphere).
std::vector<double> elementRadii(const Geometry& g);

}  // namespace rad
