// Direct irradiance from the emitters at any point, by Wallace, Elmquist & Haines's (1989)
// receiver-side estimate: for each emitter patch, Lambert's exact unoccluded point-to-polygon
// factor times the visible fraction of the patch (shadow rays to stratified points on it,
// weighted by the form-factor kernel). No hemicube is involved, so the value at a point does
// not depend on how many pixels of anyone's item buffer it caught: it is what the adaptive
// display evaluates at its vertices, and what the emitters' own rows are made of.
#pragma once
#include <atomic>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "formfactor/embree_scene.h"
#include "formfactor/occluders.h"
#include "mesh/geometry.h"
#include "scene/scene.h"

namespace rad {

// Per patch, the area-weighted emission of its elements (0 for patches that emit nothing).
std::vector<glm::dvec3> patchExitance(const Scene& scene, const Geometry& geometry);

struct DirectLightOptions {
  int shadowRays = 16;  // per emitter patch and point
  // Where those rays find the patch partly hidden (a penumbra), the point is evaluated again
  // with this many (when more than shadowRays); 0: never.
  int penumbraRays = 0;
  uint64_t seed = 1;
  bool occlusion = true;  // false: no shadow rays (nothing can block anything)
  // A point that a large convex occluder hides from a whole emitter patch casts no rays to it
  // (formfactor/occluders.h: exact, they would all be blocked; the irradiance is the same).
  bool occluderCulling = true;
};

class DirectLight {
 public:
  DirectLight(const Scene& scene, const Geometry& geometry, const EmbreeScene& embree, DirectLightOptions options);

  size_t emitterPatches() const { return emitters_.size(); }
  // Irradiance (W/m^2 per channel) at x, facing n, on `surface` (a flat surface does not light
  // itself). The shadow rays aim at the same jittered stratified points of each emitter patch
  // for every x, so a penumbra varies smoothly with x (no per-point noise).
  // `rays`, when given, is added the shadow rays this call cast (a function of x, n, surface).
  glm::dvec3 irradiance(const glm::dvec3& x, const glm::dvec3& n, uint32_t surface, uint64_t* rays = nullptr) const;
  uint64_t raysCast() const { return rays_; }

 private:
  struct Sample {
    glm::dvec3 y;   // a point of the emitter patch
    double jac;     // the area element there
    int perRow;     // points in its row of strata
  };
  struct Emitter {
    uint32_t patch, surface;
    glm::dvec3 exitance;  // area-weighted emission of the patch's elements
    // The points every receiving point's shadow rays aim at, made once: shadowRays of them,
    // and penumbraRays for a penumbra (empty unless more).
    std::vector<Sample> points, penumbraPoints;
    ShooterUmbra umbra;  // the occluders that may hide a point from the whole patch
  };
  std::vector<Sample> samples(const Emitter& em, int N, uint64_t stream) const;
  double visibleFraction(const Emitter& em, const glm::dvec3& x, const glm::dvec3& n, const std::vector<Sample>& points,
                         bool& partial, uint64_t& cast) const;
  const Geometry& geo_;
  const EmbreeScene& embree_;
  DirectLightOptions opt_;
  std::vector<Emitter> emitters_;
  std::vector<uint8_t> flat_;
  mutable std::atomic<uint64_t> rays_{0};
};

}  // namespace rad
