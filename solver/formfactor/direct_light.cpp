#include "formfactor/direct_light.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "formfactor/raycast_source.h"
#include "formfactor/sampling.h"

namespace rad {

using glm::dvec3;

std::vector<glm::dvec3> patchExitance(const Scene& scene, const Geometry& geometry) {
  std::vector<dvec3> out(geometry.patches.size(), dvec3(0.0));
  for (uint32_t p = 0; p < geometry.patches.size(); ++p) {
    const Patch& patch = geometry.patches[p];
    if (!(patch.area > 0.0)) continue;
    dvec3 power(0.0);
    for (uint32_t k = 0; k < patch.elementCount; ++k) {
      const Element& e = geometry.elements[patch.firstElement + k];
      power += scene.materials[e.material].emission * e.area;
    }
    out[p] = power / patch.area;
  }
  return out;
}

// The occluders an emitter patch tests the points it lights against (ShooterUmbra).
constexpr size_t kMaxEmitterOccluders = 16;

DirectLight::DirectLight(const Scene& scene, const Geometry& geometry, const EmbreeScene& embree, DirectLightOptions options)
    : geo_(geometry), embree_(embree), opt_(options) {
  opt_.shadowRays = std::max(1, opt_.shadowRays);
  flat_ = flatSurfaces(geometry);
  const std::vector<dvec3> exitance = patchExitance(scene, geometry);
  for (uint32_t p = 0; p < geometry.patches.size(); ++p)
    if (exitance[p].x > 0.0 || exitance[p].y > 0.0 || exitance[p].z > 0.0)
      emitters_.push_back({p, geometry.patches[p].surface, exitance[p], {}, {}});
  const std::vector<ConvexOccluder> occluders =
      opt_.occlusion && opt_.occluderCulling ? findMeshOccluders(geometry, 0.0) : std::vector<ConvexOccluder>{};
  for (Emitter& em : emitters_) {  // stream 0 for the first rays, 1 for a penumbra's
    const Patch& p = geometry.patches[em.patch];
    // samples() takes points of the bilinear patch, inside its corners' hull.
    if (!occluders.empty())
      em.umbra = ShooterUmbra(occluders, std::span<const dvec3>(p.corner, p.cornerCount), geometry.diagonal,
                              kMaxEmitterOccluders);
    em.points = samples(em, opt_.shadowRays, 0);
    if (opt_.penumbraRays > opt_.shadowRays) em.penumbraPoints = samples(em, opt_.penumbraRays, 1);
  }
}

// The N stratified jittered points of emitter patch `em` that `stream` picks (the same for
// every receiving point), with their area elements.
std::vector<DirectLight::Sample> DirectLight::samples(const Emitter& em, int N, uint64_t stream) const {
  const Patch& p = geo_.patches[em.patch];
  const int side = std::max(1, int(std::lround(std::sqrt(double(N)))));
  // The same stratified points on an emitter patch for every receiver point: a penumbra is
  // then a smooth function of position (steps of 1/N of the patch), not N-ray noise that
  // differs from vertex to vertex (the speckle it made on the sphere of thesis_sphere_torus).
  Rng rng{mix(opt_.seed ^ mix(uint64_t(em.patch) + 0x9E3779B97F4A7C15ull) ^ stream)};
  std::vector<Sample> out(size_t(std::max(N, 0)));
  // Stratified: `side` rows of cells, the last row taking what N leaves over.
  for (int k = 0; k < N; ++k) {
    const int row = std::min(k / side, side - 1), perRow = row == side - 1 ? N - side * (side - 1) : side;
    const int col = k - row * side;
    double jac = 0.0;
    const dvec3 y = pointOn(p.corner, p.cornerCount, (col + rng.next()) / perRow, (row + rng.next()) / side, jac);
    out[size_t(k)] = {y, jac, perRow};
  }
  return out;
}

// The visible fraction of emitter `em` from x (facing n), by shadow rays to its points
// `points` (samples()), weighted by the form-factor kernel. partial: some rays blocked and
// some not.
double DirectLight::visibleFraction(const Emitter& em, const dvec3& x, const dvec3& n, const std::vector<Sample>& points,
                                    bool& partial, uint64_t& cast) const {
  const Patch& p = geo_.patches[em.patch];
  const double off = embree_.offset();
  thread_local std::vector<WorldRay> rays;
  thread_local std::vector<double> weight;
  thread_local std::vector<uint8_t> blocked;
  rays.clear();
  weight.clear();
  double total = 0.0, visible = 0.0;
  for (const Sample& s : points) {
    const dvec3 w = s.y - x;
    const double r2 = glm::dot(w, w), cx = glm::dot(n, w), cy = -glm::dot(p.normal, w);
    if (!(cx > 0.0 && cy > 0.0 && r2 > 0.0)) continue;
    const double kw = s.jac * cx * cy / (r2 * r2) / s.perRow;
    total += kw;
    const dvec3 origin = x + off * n, d = s.y - origin;
    const double len = glm::length(d);
    if (!(len > 2.0 * off)) {
      visible += kw;
      continue;
    }
    rays.push_back({origin, d / len, len - off});
    weight.push_back(kw);
  }
  partial = false;
  if (!(total > 0.0)) return 0.0;  // the visible sliver of the patch got no sample: negligible
  if (!opt_.occlusion) {
    for (double w : weight) visible += w;
  } else if (!rays.empty()) {
    blocked.resize(rays.size());
    embree_.occluded(rays, blocked);
    rays_.fetch_add(rays.size(), std::memory_order_relaxed);
    cast += rays.size();
    size_t hits = 0;
    for (size_t k = 0; k < rays.size(); ++k)
      if (!blocked[k]) visible += weight[k];
      else ++hits;
    partial = hits > 0 && hits < rays.size();
  }
  return visible / total;
}

glm::dvec3 DirectLight::irradiance(const glm::dvec3& x, const glm::dvec3& n, uint32_t surface, uint64_t* rays) const {
  dvec3 H(0.0);
  uint64_t cast = 0;
  for (const Emitter& em : emitters_) {
    const Patch& p = geo_.patches[em.patch];
    if (em.surface == surface && flat_[surface]) continue;
    if (!(glm::dot(p.normal, x - p.centroid) > 1e-9 * geo_.diagonal)) continue;  // behind the emitter
    if (em.umbra.size() > 0) {  // the rays start at x pushed off along n by Embree's offset
      const dvec3 origin = x + embree_.offset() * n;
      if (em.umbra.hides(std::span<const dvec3>(&origin, 1))) continue;
    }
    const double F0 = pointToPolygonFactor(x, n, std::span<const dvec3>(p.corner, p.cornerCount));
    if (!(F0 > 0.0)) continue;
    bool partial = false;
    double v = visibleFraction(em, x, n, em.points, partial, cast);
    // In a penumbra the N points' hard shadows show as steps of 1/N that the display's cells
    // catch here and there (a ragged shadow edge); there, penumbraRays points make them fine.
    if (partial && opt_.penumbraRays > opt_.shadowRays) v = visibleFraction(em, x, n, em.penumbraPoints, partial, cast);
    H += em.exitance * (F0 * v);
  }
  if (rays) *rays += cast;
  return H;
}

}  // namespace rad
