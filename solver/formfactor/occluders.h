// Exact culling of shadow rays by large convex occluders (issue 15: draw and cast less).
//
// In a scene of rooms joined by doorways (scenes/scale/), a ceiling panel's ray-cast row casts
// its shadow rays to every element of every room, and all but the doorways' share of those in
// the other rooms are blocked by the walls: at nine rooms that is most of the bake's ray casting.
// An occluder here is a flat, convex piece of the mesh that its own triangles cover whole (a
// wall, a door's lintel piece, a box's face): where every segment between the receiver's points
// and the shooter's crosses such a piece's interior, every shadow ray between them is blocked,
// and the receiver's factor is 0 without casting one.
//
// Exactness: for a convex occluder O and a point y, the points x whose segment to y crosses O
// form a convex set (the pyramid from y through O, beyond O's plane), and for fixed x the y do
// too; so when each corner of the receiver's hull lies in the pyramid of each corner of the
// shooter's hull, every segment between the two hulls crosses O. Each test keeps a margin: the
// crossing point stays kMargin x the scene's diagonal inside O's edges and off its plane
// (a hundred times float32's rounding of the Embree scene's vertices), so Embree's watertight
// test cannot let a ray through, and a culled factor is the 0.0 the rays would have given.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "mesh/geometry.h"

namespace rad {

struct ConvexOccluder {
  std::vector<glm::dvec3> polygon;  // convex, in its plane, either winding
  glm::dvec3 normal{0.0};           // unit, the plane's
  double offset = 0.0;              // plane: dot(normal, x) = offset
  double area = 0.0;
  glm::dvec3 centroid{0.0};  // of its corners: inside it
};

// The flat convex pieces of g's surfaces: per surface, its elements grouped by plane; a group is
// an occluder when its elements' area equals that of the convex hull of their vertices (they
// tile a convex polygon, with no hole or notch) and it is at least minArea. In the double mesh
// that Embree's scene is made of; raster/occluders.h's findOccluders finds the hemicube's in the
// float vertex buffer as drawn, where its exactness is decided.
std::vector<ConvexOccluder> findMeshOccluders(const Geometry& g, double minArea);

// The occluders that can hide receivers from one shooter: those with every point of the
// shooter's hull on one side of their plane, by a margin, the largest in the shooter's view first.
class ShooterUmbra {
 public:
  static constexpr double kMargin = 1e-5;  // x the scene diagonal
  ShooterUmbra() = default;
  // shooter: points whose convex hull holds every point a shadow ray may start or end at on the
  // shooter; at most maxOccluders are kept.
  ShooterUmbra(std::span<const ConvexOccluder> occluders, std::span<const glm::dvec3> shooter, double diagonal,
               size_t maxOccluders);
  // True when every segment from a point of hull(receiver) to a point of the shooter's hull
  // crosses one kept occluder's interior, with the margin.
  bool hides(std::span<const glm::dvec3> receiver) const;
  size_t size() const { return umbrae_.size(); }

 private:
  struct Plane {
    glm::dvec3 n{0.0};  // unit
    double d = 0.0;     // signed distance of x: dot(n, x) - d
  };
  struct Umbra {
    Plane face;                 // oriented so the shooter lies on its negative side
    std::vector<double> depth;  // per shooter point: its distance in front of the face (> 0)
    // Per shooter point k, per edge e: the plane through the point and the edge, the occluder's
    // inside positive: edges[k * edgeCount + e].
    std::vector<Plane> edges;
    size_t edgeCount = 0;
  };
  std::vector<Umbra> umbrae_;
  size_t points_ = 0;
  double margin_ = 0.0;
};

}  // namespace rad
