#include "formfactor/light_irradiance.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "base/parallel.h"
#include "formfactor/sampling.h"

namespace rad {

using glm::dvec3;

namespace {
constexpr double kPi = std::numbers::pi;
double radians(double deg) { return deg * kPi / 180.0; }
}  // namespace

double spotProfile(const Light& light, double cosAlpha) {
  if (light.type != LightType::Spot) return 1.0;
  const double outer = std::cos(radians(light.cone_angle_deg));
  const double inner = std::cos(radians(std::max(0.0, light.cone_angle_deg - light.falloff_angle_deg)));
  if (cosAlpha <= outer) return 0.0;
  if (cosAlpha >= inner) return 1.0;
  const double t = (cosAlpha - outer) / (inner - outer);
  return t * t * (3.0 - 2.0 * t);
}

dvec3 unoccludedIrradiance(const Light& light, const dvec3& x, const dvec3& n, double far, dvec3& toLight,
                           double& distance) {
  if (light.type == LightType::Directional) {
    toLight = -light.direction;
    distance = far;
    return light.irradiance * std::max(0.0, glm::dot(n, toLight));
  }
  const dvec3 w = light.position - x;
  distance = glm::length(w);
  if (!(distance > 0.0)) return dvec3(0.0);
  toLight = w / distance;
  const double cosR = glm::dot(n, toLight);
  if (!(cosR > 0.0)) return dvec3(0.0);
  const double s = spotProfile(light, -glm::dot(light.direction, toLight));
  return light.power / (4.0 * kPi) * (s * cosR / (distance * distance));
}

LightIrradiance::LightIrradiance(const Scene& scene, const Geometry& geometry, const EmbreeScene& embree, bool occlusion)
    : geo_(geometry), embree_(embree), lights_(scene.lights), occlusion_(occlusion) {
  // Past everything from any point of the scene (and any light inside or near it).
  double reach = geometry.diagonal;
  for (const Light& l : lights_)
    if (l.type != LightType::Directional)
      reach = std::max(reach, glm::length(l.position - geometry.boundsMin) + glm::length(l.position - geometry.boundsMax));
  far_ = 2.0 * reach + 1.0;
}

dvec3 LightIrradiance::at(const dvec3& x, const dvec3& n, uint64_t* cast) const {
  dvec3 E(0.0);
  const double off = embree_.offset();
  WorldRay rays[1];
  uint8_t blocked[1];
  for (const Light& l : lights_) {
    dvec3 dir;
    double d = 0.0;
    const dvec3 e = unoccludedIrradiance(l, x, n, far_, dir, d);
    if (!(e.x > 0.0 || e.y > 0.0 || e.z > 0.0)) continue;
    if (occlusion_ && d > 2.0 * off) {
      rays[0] = {x + off * n, dir, d - off};
      embree_.occluded(rays, blocked, RayBatching::Single);
      rays_.fetch_add(1, std::memory_order_relaxed);
      if (cast) ++*cast;
      if (blocked[0]) continue;
    }
    E += e;
  }
  return E;
}

std::vector<dvec3> LightIrradiance::perElement(int side) const {
  std::vector<dvec3> out(geo_.elements.size(), dvec3(0.0));
  if (lights_.empty()) return out;
  side = std::max(1, side);
  constexpr size_t kChunk = 64;
  parallelFor((out.size() + kChunk - 1) / kChunk, [&](size_t c) {
    for (size_t i = c * kChunk; i < std::min(out.size(), (c + 1) * kChunk); ++i) {
      const Element& e = geo_.elements[i];
      dvec3 corner[4];
      for (uint32_t k = 0; k < e.vertexCount; ++k) corner[k] = geo_.vertices[e.vertex[k]];
      dvec3 sum(0.0);
      double weight = 0.0;
      for (int r = 0; r < side; ++r)
        for (int q = 0; q < side; ++q) {
          double jac = 0.0;
          const dvec3 x = pointOn(corner, e.vertexCount, (q + 0.5) / side, (r + 0.5) / side, jac);
          sum += jac * at(x, e.normal);
          weight += jac;
        }
      if (weight > 0.0) out[i] = sum / weight;
    }
  });
  return out;
}

std::vector<size_t> lightsReachingNothing(const Scene& scene, const Geometry& geometry) {
  std::vector<size_t> out;
  for (size_t k = 0; k < scene.lights.size(); ++k) {
    bool reaches = false;
    for (size_t i = 0; i < geometry.elements.size() && !reaches; ++i) {
      const Element& e = geometry.elements[i];
      dvec3 dir;
      double d = 0.0;
      const dvec3 E = unoccludedIrradiance(scene.lights[k], e.centroid, e.normal, 1.0, dir, d);
      reaches = E.x > 0.0 || E.y > 0.0 || E.z > 0.0;
    }
    if (!reaches) out.push_back(k);
  }
  return out;
}

double lightPower(const Scene& scene, const Geometry& geometry) {
  const double radius = 0.5 * geometry.diagonal;
  double total = 0.0;
  for (const Light& l : scene.lights) {
    const dvec3& p = l.power;
    switch (l.type) {
      case LightType::Point: total += p.x + p.y + p.z; break;
      case LightType::Spot: {
        // Flux of I s(alpha) over the sphere: 2 pi I integral of s over cos(alpha), numerically.
        constexpr int kSteps = 2048;
        double integral = 0.0;
        for (int k = 0; k < kSteps; ++k) integral += spotProfile(l, -1.0 + 2.0 * (k + 0.5) / kSteps) * 2.0 / kSteps;
        total += (p.x + p.y + p.z) / (4.0 * kPi) * 2.0 * kPi * integral;
        break;
      }
      case LightType::Directional:
        total += (l.irradiance.x + l.irradiance.y + l.irradiance.z) * kPi * radius * radius;
        break;
    }
  }
  return total;
}

}  // namespace rad
