// The mesh the images and exported meshes show, refined where the light calls for it.
//
// A bake's elements carry one radiosity each, and a display that averages them at the grid
// vertices (Gouraud) smears whatever changes inside an element: a contact shadow 15 mm wide
// becomes a 30 mm ramp. Here each quad element becomes a quadtree of cells in its (u, v)
// square. A cell is split into four when the value at its edge midpoints or centre, evaluated
// exactly (the caller's function), differs from what bilinear interpolation of its corners
// would show by more than `tolerance` (relative to the local value, with `floor` as the least
// value that counts), down to `maxDepth` levels. Uniformly lit walls stay one cell an element;
// shadow boundaries get cells of element_size / 2^maxDepth.
//
// The result is crack-free: a cell beside finer cells (in its own element or a neighbour
// across a shared edge) includes the finer side's vertices on its edge and is fanned from its
// centre, so no vertex sits on the inside of another triangle's edge (no T-junction, so no
// seam in radiance.exr or baked.glb). Vertices on an element edge are keyed by the edge's grid
// vertices, so both sides compute the same position bit for bit; edges between facets with
// separate vertices (a crease) are matched by position.
#pragma once
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "mesh/geometry.h"

namespace rad {

// A point of the display mesh: on `element`, at (u, v) of its bilinear square (quads) or of its
// barycentric (u, v) = weights of vertex 1 and 2 (triangles), at `position`.
struct DisplayPoint {
  uint32_t element = 0;
  double u = 0.0, v = 0.0;
  glm::dvec3 position{0.0};
};

// Values (e.g. radiance) at points: out[k] for points[k]. Called once per refinement level
// with every point that level needs, so the caller can spread the work over threads.
using DisplayEvaluator = std::function<void(std::span<const DisplayPoint> points, std::span<glm::dvec3> out)>;

struct DisplayRefineOptions {
  int maxDepth = 2;          // cells down to element_size / 2^maxDepth; 0: the elements as they are
  double tolerance = 0.02;   // relative interpolation error that splits a cell
  double floor = 0.0;        // values below this count as this (no splitting in the dark)
  // Per element, the levels its quad is split to whatever the values say (empty: none): on a
  // curved surface the value is a smooth curve across the facets, which one linear cell per
  // facet shows as bands along the facet edges.
  std::vector<uint8_t> minDepth;
};

struct DisplayMesh {
  // A Geometry whose elements are the display triangles (one each; triangleElement[t] == t),
  // so the camera view and the mesh writers take it as they take the bake's own.
  Geometry geometry;
  std::vector<DisplayPoint> points;   // per vertex: where it came from
  std::vector<glm::dvec3> values;     // per vertex: the evaluator's value
  std::vector<uint32_t> sourceElement;  // per display triangle: the bake's element it lies on
  std::vector<uint32_t> cellsPerElement;  // leaf cells per bake element (1: not split)
  uint64_t evaluations = 0;           // points evaluated, used or not
};

// The bilinear point of a quad element at (u, v), or barycentric point of a triangle.
glm::dvec3 elementPoint(const Geometry& g, const Element& e, double u, double v);

// Weights of an element's corners at (u, v): bilinear for quads, barycentric for triangles.
void cornerWeights(const Element& e, double u, double v, double w[4]);

DisplayMesh refineDisplayMesh(const Geometry& g, const DisplayRefineOptions& options, const DisplayEvaluator& evaluate);

// Counts per surface of elements split and leaf cells, for run.json.
struct RefineCounts {
  uint64_t elements = 0, splitElements = 0, cells = 0;
};
std::vector<RefineCounts> refineCountsPerSurface(const Geometry& g, const DisplayMesh& d);

}  // namespace rad
