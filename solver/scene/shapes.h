// Surfaces made of facets, beside polygons: the primitives (box, sphere, torus) and the
// transform every surface may carry. Internal to solver/: the scene loader parses them
// (docs/scene-format.md) and turns them into Facets, which geometry.cpp meshes.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "scene/scene.h"
#include "scene/scene_json.h"

namespace rad {

// "transform": {"scale", "rotate", "translate"} applied in that order (p' = T R_n..R_1 S p),
// or {"matrix": 4 rows of 4}, an affine matrix, row-major.
glm::dmat4 parseTransform(const scene_json::Node& n);
glm::dvec3 applyTransform(const glm::dmat4& m, const glm::dvec3& p);
// A mirroring transform (negative determinant) turns counter-clockwise into clockwise:
// windings are reversed so that each facet keeps its front.
bool mirrors(const glm::dmat4& m);

// A primitive as given; its facets come from tessellate() once the patch size is known.
struct ShapeSpec {
  std::string type;  // "box", "sphere" or "torus"
  uint32_t material = 0;
  glm::dmat4 transform{1.0};
  glm::dvec3 size{1.0};  // box: edge lengths along x, y, z, centred on the origin
  bool inward = false;   // box: faces point into the box (a room)
  // box "materials": face ("-x", "+x", "-y", "+y", "-z", "+z") -> material name, as written;
  // faceMaterials: the scene's index per face in kBoxFaces' order once resolved (empty: all
  // faces take `material`).
  std::map<std::string, std::string> faceMaterialNames;
  std::vector<uint32_t> faceMaterials;
  double radius = 1.0;   // sphere, centred on the origin
  double majorRadius = 1.0, minorRadius = 0.25;  // torus: around the y axis, in the xz-plane
  int segmentsU = 0, segmentsV = 0;              // sphere: around, pole to pole; torus: around
                                                 // the axis, around the tube. 0: derived
};

// A box's faces, in the order tessellate makes them (axis x, y, z; the negative side first).
inline constexpr const char* kBoxFaces[] = {"-x", "+x", "-y", "+y", "-z", "+z"};

// n is the value of the "box", "sphere" or "torus" key.
ShapeSpec parseShape(const scene_json::Node& n, const std::string& type, uint32_t material,
                     const glm::dmat4& transform);

// At least this many segments around every circle, when derived: 22.5 degrees between
// neighbouring facets, under the default crease angle of 30, so a sphere shades smoothly.
constexpr int kMinCircleSegments = 16;

// The facets of a primitive, transformed, outward (CCW from outside). Segments not given make
// facets about `facetSize` across (at least kMinCircleSegments around a circle; 0: the
// minimum).
std::vector<Facet> tessellate(const ShapeSpec& s, double facetSize);

// Sets every facet's planLength to the longest facet edge: one element grid for all facets.
void planUniformly(std::vector<Facet>& facets);

// Newell normal (twice the area times the unit normal, for a planar polygon).
glm::dvec3 newellNormal(const std::vector<glm::dvec3>& p);

}  // namespace rad
