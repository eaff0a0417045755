// A hash grid of element centroids, for finding the elements near a point.
#pragma once
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/common.hpp>

#include "mesh/geometry.h"

namespace rad {

// Element centroids in a hash grid of cells `cell` wide: forNear(p, f) calls f(j) for every
// element in the 27 cells around p's (all those within `cell` of p, and some more).
class CentroidGrid {
 public:
  CentroidGrid(const Geometry& g, const std::vector<uint8_t>& skip, double cell) : cell_(cell) {
    for (uint32_t j = 0; j < g.elements.size(); ++j)
      if (!skip[j]) cells_[key(g.elements[j].centroid)].push_back(j);
  }
  template <class F>
  void forNear(const glm::dvec3& p, F&& f) const {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          if (const auto it = cells_.find(key(p + cell_ * glm::dvec3(dx, dy, dz))); it != cells_.end())
            for (uint32_t j : it->second) f(j);
  }

 private:
  uint64_t key(const glm::dvec3& p) const {
    const glm::dvec3 q = glm::floor(p / cell_);
    auto bits = [](double x) { return uint64_t(int64_t(x)) & 0x1FFFFF; };
    return bits(q.x) << 42 | bits(q.y) << 21 | bits(q.z);
  }
  double cell_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

}  // namespace rad
