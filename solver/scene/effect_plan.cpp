#include "scene/effect_plan.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace rad {

namespace {

using glm::dvec3;

// A polygon as the plan sees it: one side of a surface's polygon or facet.
struct Face {
  std::vector<dvec3> v;
  dvec3 n{0.0};
  uint32_t material = 0;
  uint32_t surface = 0;
};

dvec3 newellNormal(const std::vector<dvec3>& p) {
  dvec3 n(0.0);
  for (size_t i = 0; i < p.size(); ++i) n += glm::cross(p[i], p[(i + 1) % p.size()]);
  return glm::length(n) > 0.0 ? glm::normalize(n) : n;
}

// Every face of the scene, the back of a two-sided surface as a face of its own.
std::vector<Face> faces(const Scene& scene) {
  std::vector<Face> out;
  auto add = [&](const std::vector<dvec3>& polygon, uint32_t material, uint32_t surface, bool twoSided) {
    Face f{polygon, newellNormal(polygon), material, surface};
    out.push_back(f);
    if (!twoSided) return;
    std::reverse(f.v.begin(), f.v.end());
    f.n = -f.n;
    out.push_back(std::move(f));
  };
  for (uint32_t s = 0; s < scene.surfaces.size(); ++s) {
    const Surface& surface = scene.surfaces[s];
    if (!surface.polygon.empty()) add(surface.polygon, surface.material, s, surface.twoSided);
    for (const Facet& f : surface.facets) add(f.polygon, f.material, s, surface.twoSided);
  }
  return out;
}

double sceneSize(const std::vector<Face>& fs) {
  dvec3 lo(1e300), hi(-1e300);
  for (const Face& f : fs)
    for (const dvec3& v : f.v) lo = glm::min(lo, v), hi = glm::max(hi, v);
  return fs.empty() ? 0.0 : glm::distance(lo, hi);
}

bool positive(const dvec3& c) { return c.x > 0.0 || c.y > 0.0 || c.z > 0.0; }

// Signed distance of x from f's plane, positive in front.
double height(const Face& f, const dvec3& x) { return glm::dot(f.n, x - f.v[0]); }

bool someVertexInFront(const Face& of, const Face& plane, double eps) {
  return std::any_of(of.v.begin(), of.v.end(), [&](const dvec3& v) { return height(plane, v) > eps; });
}

// Can light reach `r` from anywhere, occlusion ignored?
bool canReceive(const Scene& scene, const std::vector<Face>& fs, const std::vector<size_t>& emitters, const Face& r,
                double eps) {
  for (const Light& l : scene.lights) {
    if (l.type == LightType::Directional ? glm::dot(r.n, -l.direction) > 0.0 : height(r, l.position) > eps)
      return true;
  }
  for (size_t e : emitters) {
    const Face& s = fs[e];
    if (&s == &r) continue;
    if (someVertexInFront(s, r, eps) && someVertexInFront(r, s, eps)) return true;
  }
  return false;
}

// More face pairs than this are not examined: the effect is simulated, which is always right.
constexpr double kMaxPairs = 2e7;

Effect planInterreflection(const Scene& scene, const std::vector<Face>& fs, double eps) {
  std::vector<size_t> emitters;
  for (size_t i = 0; i < fs.size(); ++i)
    if (positive(scene.materials[fs[i].material].emission)) emitters.push_back(i);
  if (double(fs.size()) * double(emitters.size() + scene.lights.size()) > kMaxPairs)
    return {true, "too many faces to rule it out (" + std::to_string(fs.size()) + ")"};
  for (const Face& r : fs) {
    if (!positive(scene.materials[r.material].reflectance)) continue;
    if (canReceive(scene, fs, emitters, r, eps)) {
      const Surface& s = scene.surfaces[r.surface];
      return {true, "surface '" + s.name + "' (" + s.jsonPath + ") has reflectance > 0 and can receive light"};
    }
  }
  return {false, "no surface that can receive light reflects (reflectance 0 wherever light arrives): only "
                 "direct transport, the emitters shoot once"};
}

Effect planOcclusion(const Scene& scene, const std::vector<Face>& fs, double eps) {
  if (double(fs.size()) * double(fs.size()) > kMaxPairs)
    return {true, "too many faces to rule it out (" + std::to_string(fs.size()) + ")"};
  for (const Face& a : fs) {
    for (const Face& b : fs) {
      if (&a == &b) continue;
      for (const dvec3& v : b.v)
        if (height(a, v) < -eps) {
          const Surface &sa = scene.surfaces[a.surface], &sb = scene.surfaces[b.surface];
          return {true, "surface '" + sb.name + "' (" + sb.jsonPath + ") reaches behind the plane of '" + sa.name +
                            "' (" + sa.jsonPath + "): not one convex enclosure, something can block something"};
        }
    }
    for (const Light& l : scene.lights) {
      const bool front = l.type == LightType::Directional ? glm::dot(a.n, -l.direction) >= 0.0
                                                          : height(a, l.position) >= -eps;
      if (!front) {
        const Surface& sa = scene.surfaces[a.surface];
        return {true, "light '" + l.name + "' (" + l.jsonPath + ") shines from behind surface '" + sa.name + "' (" +
                          sa.jsonPath + "), which can block it"};
      }
    }
  }
  return {false, "nothing can block anything (every polygon faces the others, one convex enclosure with nothing "
                 "inside): no shadow rays are cast, the hemicube has nothing to cull"};
}

}  // namespace

EffectPlan planEffects(const Scene& scene) {
  const std::vector<Face> fs = faces(scene);
  const double eps = 1e-9 * std::max(sceneSize(fs), 1e-300);
  EffectPlan plan;
  plan.interreflection = planInterreflection(scene, fs, eps);
  plan.occlusion = planOcclusion(scene, fs, eps);
  if (scene.solver.effects == "all")
    for (Effect* e : {&plan.interreflection, &plan.occlusion})
      if (!e->simulated) *e = {true, "simulated anyway (solver.effects \"all\"), though " + e->reason};
  const size_t n = scene.lights.size();
  plan.lights = n ? Effect{true, std::to_string(n) + (n == 1 ? " light" : " lights") +
                                     " (\"lights\"), shot first with one shadow ray per point"}
                  : Effect{false, "the scene has no \"lights\""};
  plan.specular = {false, "no material has specular > 0"};
  for (const Material& m : scene.materials)
    if (positive(m.specular)) {
      plan.specular = {true, "material '" + m.name + "' has specular > 0 (renders show its highlights)"};
      break;
    }
  return plan;
}

std::string effectSummary(const EffectPlan& plan) {
  std::string s = "effects:";
  for (const auto& [name, e] : plan.entries()) s += " " + name + (e->simulated ? " yes" : " no") + ",";
  s.pop_back();
  return s;
}

}  // namespace rad
