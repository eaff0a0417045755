// What the ray-cast estimators share for sampling: a counter-based random stream (so a
// receiver's jitter depends on its seed, not on threads or batch boundaries) and the
// area-preserving map from the unit square onto a quad or triangle.
#pragma once
#include <cmath>
#include <cstdint>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace rad {

inline uint64_t mix(uint64_t z) {  // splitmix64's finalizer
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Uniform numbers in [0, 1) from a state advanced by the golden-ratio increment.
struct Rng {
  uint64_t state;
  double next() {
    state += 0x9E3779B97F4A7C15ull;
    return double(mix(state) >> 11) * (1.0 / 9007199254740992.0);
  }
};

// A point of a quad (bilinear) or triangle (square to triangle, area-preserving) at (u, v) in
// the unit square, and the area element |dx/du x dx/dv| there.
inline glm::dvec3 pointOn(const glm::dvec3* c, uint32_t count, double u, double v, double& jacobian) {
  if (count == 4) {
    const glm::dvec3 du = (1 - v) * (c[1] - c[0]) + v * (c[2] - c[3]), dv = (1 - u) * (c[3] - c[0]) + u * (c[2] - c[1]);
    jacobian = glm::length(glm::cross(du, dv));
    return (1 - u) * (1 - v) * c[0] + u * (1 - v) * c[1] + u * v * c[2] + (1 - u) * v * c[3];
  }
  jacobian = glm::length(glm::cross(c[1] - c[0], c[2] - c[0]));
  const double su = std::sqrt(u);
  return (1 - su) * c[0] + su * (1 - v) * c[1] + su * v * c[2];
}

}  // namespace rad
