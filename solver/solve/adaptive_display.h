// The adaptive bake's final step: radiosity at the vertices of a display mesh refined where
// the light calls for it (mesh/display_mesh.h), free of hemicube aliasing.
//
// At a point x on element i:  B(x) = E_i + rho_i (H_direct(x) + H_indirect(x)), where
//   - H_direct(x) is the emitters' irradiance evaluated at x itself (formfactor/direct_light.h:
//     exact point-to-polygon factors, shadow rays), so shadow and contact-shadow edges are
//     where the light puts them, not smeared over an element and its neighbours;
//   - H_indirect is the rest of what the solution delivered to each element,
//     (B_i - E_i) / rho_i - H_direct,i (H_direct,i: what the emitters' first shots gave it),
//     averaged at the grid vertices (smoothed over indirectSmoothing), extrapolated to the
//     surfaces' borders (extrapolateBorders) and interpolated across the element as Gouraud would,
//     or, on the quads of a curved surface (corner normals more than 2 degrees apart), C1 across
//     element edges (SmoothField), those quads split to maxDepth so the curve shows.
// Cells are split where H_direct (as radiosity) differs from what interpolating the cell's
// corners would show; indirect light changes slowly and needs no finer cells.
#pragma once
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include <glm/vec3.hpp>

#include "formfactor/embree_scene.h"
#include "formfactor/light_irradiance.h"
#include "mesh/display_mesh.h"
#include "mesh/geometry.h"
#include "scene/scene.h"
#include "solve/contact_gather.h"

namespace rad {

struct AdaptiveDisplayOptions {
  int maxDepth = 2;         // display cells down to element_size / 2^maxDepth
  double tolerance = 0.02;  // relative interpolation error of the direct light that splits a cell
  int shadowRays = 16;      // per emitter patch and display vertex
  int penumbraRays = 0;     // per emitter patch, where shadowRays find it partly hidden (DirectLightOptions)
  uint64_t seed = 1;
  // The length over which the indirect part is smoothed (0: not at all). Rows from hemicubes
  // give an element a count of pixels, which for elements smaller than a pixel's footprint at
  // the typical shooter distance is noise (stripes and dots at 5 mm); the indirect field at each
  // grid vertex is a plane fitted to the surface's element values around it (local linear
  // regression, Gaussian weights of this sigma), so elements finer than the hemicube can tell
  // apart take their indirect light from their neighbourhood, and a linear field stays exact
  // up to the borders. The bake's length: indirectSmoothingLength (below).
  // An element already averages over its own size h, so the fit's sigma is only the rest,
  // sqrt(length^2 - h^2): none for elements at least this long (smoothing 15 mm elements over
  // 11 mm blurred the Cornell box's corners and block faces: RMS 2.98% against 2.12% without).
  double indirectSmoothing = 0.0;
  double elementSize = 0.0;  // the mesh's element size, to turn the length into steps
  // The scene's lights, evaluated at each display point like the emitters (one shadow ray
  // each, exact); null: none. elementDirect must then include what they gave each element.
  const LightIrradiance* lights = nullptr;
  bool occlusion = true;  // false (the effect plan): the emitters' direct light casts no shadow rays
  bool occluderCulling = true;  // DirectLightOptions::occluderCulling
  // The near field gathered at contacts (solve/contact_gather.h), in element sizes; 0: none.
  double contactReach = 0.0;
  // With contactReach: rays per display vertex for the far part's visibility at contacts
  // (ContactVisibility); 0: none.
  int contactRays = 0;
  // With contactReach: the far part's visibility at contacts by source, points per far patch
  // (ContactVisibility::sources); 0: none. In place of contactRays.
  int contactSources = 0;
};

// The smoothing length for hemicube rows of resolution R in a scene of this diagonal:
// 1.5 x diagonal / R (a few pixels' footprint at a typical shooter distance) times
// sqrt(1 - N) for an element that catches N = (h R / diagonal)^2 pixels on average, 0 from
// N = 1 on: a count of 0 or 1 pixels varies as sqrt(N (1 - N)), relative sqrt((1 - N) / N),
// so averaging M = (L / h)^2 elements brings it to sqrt(1 - N) x footprint / L.
double indirectSmoothingLength(double diagonal, int resolution, double elementSize);

struct AdaptiveDisplay {
  DisplayMesh mesh;                  // mesh.geometry: what the camera view and mesh writers show
  std::vector<glm::dvec3> radiosity;  // per display vertex
  uint64_t directRays = 0;
  ContactGatherStats contact;
  double seconds = 0.0;
};

// elementB: the solution per element (ambient included if the images show it);
// elementDirect: per element, the irradiance the emitters' first shots delivered;
// hidden: per element, 1 where nothing can light it (formfactor/hidden_elements.h), as the
// solve found them (DirectFirstSource::hidden).
class DisplayDirectAhead;

// ahead (may be null): the direct light at the points that need no solution, made beforehand.
AdaptiveDisplay buildAdaptiveDisplay(const Scene& scene, const Geometry& geometry, const EmbreeScene& embree,
                                     const std::vector<glm::dvec3>& elementB,
                                     const std::vector<glm::dvec3>& elementDirect, const std::vector<uint8_t>& hidden,
                                     const AdaptiveDisplayOptions& options, DisplayDirectAhead* ahead = nullptr);

// The direct light (emitters and lights) at the display points that do not depend on the
// solution, made on a thread of the lowest priority while the solve runs: the grid's corners, every
// element's first midpoints and centre, and the cells curved quads and the elements at contacts
// split whatever the values (refineDisplayMesh asks for these before any value can split a
// cell); then, with what time is
// left, the points of the cells that a refinement by the direct light alone splits (the
// solution's indirect part, smooth, splits fewer: nearly all the real refinement's points, the
// penumbrae's costly ones among them). The direct light at a point depends on the point alone,
// so buildAdaptiveDisplay takes those made in time and makes the rest itself: the display is
// bitwise the same however far the thread got. On lavapipe the device leaves a core partly idle
// during the solve (its queue thread is serial); this fills it.
class DisplayDirectAhead {
 public:
  // options' lights, if any, and embree must outlive this. hidden: as buildAdaptiveDisplay's,
  // for the elements at contacts it splits to the full depth (options.contactReach > 0).
  DisplayDirectAhead(const Scene& scene, const Geometry& geometry, const EmbreeScene& embree,
                     const std::vector<uint8_t>& hidden, const AdaptiveDisplayOptions& options);
  ~DisplayDirectAhead();  // stops the thread and waits for it
  DisplayDirectAhead(const DisplayDirectAhead&) = delete;
  DisplayDirectAhead& operator=(const DisplayDirectAhead&) = delete;
  // The direct irradiance at p when made already; `rays` is then added the shadow rays it took.
  bool find(const DisplayPoint& p, glm::dvec3& direct, uint64_t& rays) const;
  void stop();  // nothing more is made
  bool complete() const;  // every point made that needs no value
  bool guessed() const;   // and those of the splits the direct light alone makes

  struct State;

 private:
  std::unique_ptr<State> state_;
};

// C1 interpolation of per-vertex values over quad elements (the adaptive display's indirect on
// curved quads): along each edge a cubic Hermite curve, its end tangents from the vertex
// beyond each end (the neighbour across the vertex along the same grid line; none at a border:
// the edge's own slope), limited as Fritsch & Carlson (1980) do, so nothing overshoots the
// vertex values (0 at an extremum, at most 3 x the lesser secant); inside the quad the tensor
// product of the edges' curves, without twist. Neighbouring quads share each edge's curve, and
// a quadratic along a uniform grid is reproduced exactly. Bilinear interpolation is C0: its
// slope jumps at every element edge, which the eye sees as bands (Mach bands) along the facets
// of a curved surface whose light curves (the sphere of thesis_sphere_torus).
class SmoothField {
 public:
  // values: per vertex, kept by reference; smooth: per element, 1 for those `at` is asked about.
  SmoothField(const Geometry& geometry, const std::vector<glm::dvec3>& values, const std::vector<uint8_t>& smooth);
  // At (u, v) of a quad element marked smooth (cornerWeights' corner order), clamped at 0.
  glm::dvec3 at(const Element& e, double u, double v) const;

 private:
  // The derivative at vertex c of the value along the edge c -> a, in units of the edge.
  glm::dvec3 tangent(uint32_t c, uint32_t a) const;
  const Geometry& g_;
  const std::vector<glm::dvec3>& v_;
  std::unordered_map<uint32_t, std::vector<uint32_t>> next_;  // edge neighbours of smooth quads' vertices
};

// A point x at (u, v) of a curved surface's facet, moved out to the smooth surface its vertex
// normals describe, as Hanika (2021, "Hacking the shadow terminator") does: the weighted
// mean of x projected onto each corner's tangent plane, where x lies below that plane. The
// facet itself is inside the curve: from it, a shadow ray towards a light just above the
// horizon of the interpolated normal goes into the surface and hits a neighbouring facet,
// which darkened the terminator of thesis_sphere_torus's sphere facet by facet (a band with
// half its direct light lost). Flat and concave surfaces keep x.
glm::dvec3 smoothSurfacePoint(const Geometry& geometry, const Element& e, const std::vector<glm::dvec3>& normals,
                              double u, double v, const glm::dvec3& x);

// Per-vertex values of element means (vertex averages) made exact at surfaces' borders for a
// linear field. At a border a vertex average is the border element's mean, the value half an
// element inside: where the light falls off towards the border (a room's corner, the base of a
// block's face over its contact shadow) the border showed too bright. A linear field's value
// there is 2 V_b - V_i, V_i the vertex one element inwards (along the one element edge that
// leaves the border, or across the element at a quad's corner); kept within [V_b / 2, 3 V_b / 2]
// where the field is not linear. Vertices beside hidden elements, and those without a single
// inward neighbour, keep theirs.
std::vector<glm::dvec3> extrapolateBorders(const Geometry& geometry, const std::vector<glm::dvec3>& vertexValues,
                                           const std::vector<uint8_t>& hidden);

}  // namespace rad
