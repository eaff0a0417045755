// Irradiance from the scene's lights (point, spot, directional: Scene::lights), by ray casting:
// the closed-form unoccluded irradiance at a point times one shadow ray toward the light, which
// is exact for a light of no size (point-to-point visibility). It is what the lights' first
// shots deliver to elements with solver.light_method "raycast" (the mean over a grid of points
// on each; "raster" renders item buffers instead: raster/light_source.h), what the adaptive
// display evaluates at its vertices, and the check the tests compare closed forms against.
//
//   point:       E = I cos(theta_r) / d^2,              I = power / (4 pi)  (W/sr)
//   spot:        E = I s(alpha) cos(theta_r) / d^2,     s: 1 inside cone - falloff, 0 outside
//                                                       the cone, smoothstep between
//   directional: E = E_0 cos(theta_r),                  shadow ray to the scene's bounds
// theta_r: the angle between the receiver's normal and the way to the light (no light below
// the horizon); alpha: the angle between the spot's direction and the way from it to x.
#pragma once
#include <atomic>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "formfactor/embree_scene.h"
#include "mesh/geometry.h"
#include "scene/scene.h"

namespace rad {

// The spot profile s(alpha) in [0, 1] at cos(alpha) (1 for point and directional lights).
double spotProfile(const Light& light, double cosAlpha);

// Unoccluded irradiance at x facing n from one light, per channel; toLight/distance: the
// shadow ray's unit direction and length (the light's position, or past the scene for a
// directional light, `far` away).
glm::dvec3 unoccludedIrradiance(const Light& light, const glm::dvec3& x, const glm::dvec3& n, double far,
                                glm::dvec3& toLight, double& distance);

class LightIrradiance {
 public:
  // occlusion false: no shadow rays (the effect plan found nothing that can block anything).
  LightIrradiance(const Scene& scene, const Geometry& geometry, const EmbreeScene& embree, bool occlusion = true);

  bool empty() const { return lights_.empty(); }
  // Irradiance at x facing n from every light, one shadow ray each (`rays`, when given, is added
  // those this call cast).
  glm::dvec3 at(const glm::dvec3& x, const glm::dvec3& n, uint64_t* rays = nullptr) const;
  // Per element, the mean irradiance over side x side points (cell centres of the element's
  // parameter square, weighted by the area they stand for): the lights' first shot.
  std::vector<glm::dvec3> perElement(int side = 4) const;
  uint64_t raysCast() const { return rays_; }

 private:
  const Geometry& geo_;
  const EmbreeScene& embree_;
  std::vector<Light> lights_;
  bool occlusion_;
  double far_;
  mutable std::atomic<uint64_t> rays_{0};
};

// The lights (indices into Scene::lights) that reach the front of no element's centroid even
// with nothing in the way: facing away from every surface, or outside a room behind its walls.
// Their power is lost, which is most likely a mistake (the bake warns).
std::vector<size_t> lightsReachingNothing(const Scene& scene, const Geometry& geometry);

// The power the lights send into the scene's bounding sphere, per channel summed (W): point
// and spot lights their flux (a spot's within its cone), directional ones E_0 x the bounding
// sphere's cross-section. What the scene receives of it is the sum of E_j A_j.
double lightPower(const Scene& scene, const Geometry& geometry);

}  // namespace rad
