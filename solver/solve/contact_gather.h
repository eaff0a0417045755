// The adaptive display's near field at contacts: where a surface touches or nearly touches
// another that faces it (a block's face standing on the floor), each receives most of its light
// within a few millimetres of the contact line, from the other's light there, which changes
// below element size (the floor's contact shadow is 15-40 mm wide beside the Cornell box's short
// block). Element means cannot carry that: the face's bottom element gathered the floor
// elements' means, brighter than the floor's shadowed strip it sees up close, and showed a
// bright strip at its base (+13% to +100% in its lowest rows). Here, at each display vertex x
// near a contact, the light from the neighbours' display cells within `reach` is gathered with
// exact point-to-polygon factors, each cell at its display radiosity (its direct light
// ray-cast at display resolution, its indirect interpolated), in place of what the element
// solution delivered from the same cells at their elements' means:
//   H(x) = F(x) + N(x),  N(x) = sum_c w(|c - x|) F(x -> c) B_display(c),
// F(x) the far part, interpolated as the indirect light is (toVertices) from each element's
// indirect light less G_i, the same sum at its centroid with each cell at its element's display
// mean (where the solve's ray-cast near field evaluates a receiver's factors). So the gather
// moves the near light within the elements as the display has it, and keeps the solve's
// amount: with the solve's element values in G_i instead, the floor's display means beside the
// Cornell box's short block, a few percent above them, came into the face's base as well.
// What lies behind the receiving element's plane is left out of both, and what lies in front counts: a floor element a block's face stands across counts
// with its mean in front of the face, a display triangle across the face with its corners in
// front, and a triangle wherever a corner of it lies in front (by its centroid, the triangles at
// a block's foot with most of their area under it were left out, and the foot, which sees them
// up close, showed dark dashes 25-30% down along both Cornell blocks' bases).
// w is 1 up to reach / 2 and fades to 0 at reach; the far part, what lies beyond, changes over
// the window's length, so a reach of a few elements keeps its interpolation error small (at 2
// elements the Cornell box's room corners came out 2-3% dark one element up). Within one
// element size each display triangle shoots, farther its element as one polygon at its
// triangles' mean (within two sizes: 2.5 times the factors for an RMS 0.03% lower in the
// Cornell box). No shadow rays: within
// reach of a contact the neighbours see each other (an occluder inside a few centimetres is
// not looked for). Deterministic: fixed points, fixed summation order.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "formfactor/embree_scene.h"
#include "mesh/display_mesh.h"
#include "mesh/geometry.h"
#include "scene/scene.h"

namespace rad {

// Per element: 1 where its centroid lies within `distance` of the centroid of an element not
// in its plane that faces it and that it faces, and neither is skipped (hidden). These take
// display cells of the finest level, for the gathered light to show.
std::vector<uint8_t> contactElements(const Geometry& g, const std::vector<uint8_t>& skip, double distance);

// Per-element values to per-grid-vertex values, the way the display interpolates the indirect.
using ToVertices = std::function<std::vector<glm::dvec3>(const std::vector<glm::dvec3>&)>;

struct ContactGatherStats {
  uint64_t vertices = 0;  // display vertices corrected
  uint64_t factors = 0;   // point-to-polygon factors evaluated
  double seconds = 0.0;   // wall clock of the gather
  uint64_t visibilityPoints = 0;  // display vertices whose far part was ray-cast (ContactVisibility)
};

// The far part's visibility at contacts. The gather has no shadow rays; the far part F is
// interpolated from element centroids, so a near occluder that hides far light from part of an
// element does not show: beside the Cornell box's short block near its end, the floor sees the
// room past the block's corner from 15 mm out but not at the contact line, and its display was
// 44% too bright there (against a close-up path-traced reference), which the face's base then
// gathered. With rays > 0, at display vertices on elements within `distance` of a facing
// element, V(x) = the far part as x sees it (rays cast, FarVisibility in contact_gather.cpp) is
// added less its interpolation from the centroids: H(x) = F(x) + N(x) + V(x) - V_interp(x).
// Deterministic (fixed directions); the fixed directions alias where a bright far surface lies
// at grazing angles (the lit floor seen from a face's base): 256 rays leave +-15% there, 1024
// about half that (bench/RESULTS.md).
struct ContactVisibility {
  const EmbreeScene* embree = nullptr;
  int rays = 0;           // per display vertex, as k x k, k = floor(sqrt(rays)); 0: off
  double distance = 0.0;  // the contact elements' distance (contactElements)
  // > 0: the far part by source instead (in place of `rays`): every patch facing the point gets
  // shadow rays to this many points of it, its exact factor split over them, whatever its solid
  // angle, so no grazing bright surface is left to a few directions (FarBySource in
  // contact_gather.cpp); patches within their radius plus the reach as their elements. Found
  // first at the contact quads' corners, and at each display vertex only on quads where it
  // changes by more than 2% of the indirect light there (an occluder's edge in view: 134 of the
  // Cornell box's 817 contact elements), interpolated from the corners on the others.
  int sources = 0;
};

// V(x) of ContactVisibility at a point x with normal n, cast with `rays` (k x k) directions:
// the reflected radiosity of what they meet, each times 1 - the near field's window at the
// element it meets (within the reach / 2: 0). For tests.
glm::dvec3 farPartAt(const Scene& scene, const Geometry& g, const EmbreeScene& embree,
                     const std::vector<glm::dvec3>& elementB, double reach, int rays, const glm::dvec3& x,
                     const glm::dvec3& n);

// V(x) sampled by source (ContactVisibility::sources = points per far patch). For tests.
glm::dvec3 farBySourceAt(const Scene& scene, const Geometry& g, const EmbreeScene& embree,
                         const std::vector<glm::dvec3>& elementB, double reach, int points, const glm::dvec3& x,
                         const glm::dvec3& n);

// Adds rho (N(x) - G(x)) to d.values at the display vertices within reach of a contact, and
// rho (V(x) - V_interp(x)) where `visibility` asks for it.
// elementB: the solution per element, as the display shows it.
ContactGatherStats gatherAtContacts(const Scene& scene, const Geometry& g, const std::vector<glm::dvec3>& elementB,
                                    const std::vector<glm::dvec3>& indirect, const std::vector<glm::dvec3>& vertexIndirect,
                                    const std::vector<uint8_t>& hidden, const ToVertices& toVertices, double reach,
                                    DisplayMesh& d, const ContactVisibility& visibility = {});

}  // namespace rad
