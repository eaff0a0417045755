#include "formfactor/hidden_elements.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "base/parallel.h"
#include "formfactor/hemicube.h"

namespace rad {

using glm::dvec3;

std::vector<uint8_t> hiddenElements(const Geometry& g, const EmbreeScene& embree) {
  constexpr int kRays = 12;
  std::vector<uint8_t> hidden(g.elements.size(), 0);
  const double off = embree.offset();
  parallelFor((g.elements.size() + 255) / 256, [&](size_t chunk) {
    std::vector<WorldRay> rays;
    std::vector<uint32_t> hit;
    std::vector<float> dist;
    for (size_t i = chunk * 256; i < std::min(g.elements.size(), (chunk + 1) * 256); ++i) {
      const Element& e = g.elements[i];
      if (!(e.area > 0.0)) continue;
      dvec3 t = std::abs(e.normal.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
      t = glm::normalize(glm::cross(e.normal, t));
      const dvec3 b = glm::cross(e.normal, t);
      rays.clear();
      for (int k = 0; k < kRays; ++k) {  // a fixed spiral over the cosine-weighted hemisphere
        const double r2 = (k + 0.5) / kRays, phi = 2.399963229728653 * k;
        const double r = std::sqrt(r2), z = std::sqrt(1.0 - r2);
        const dvec3 d = r * std::cos(phi) * t + r * std::sin(phi) * b + z * e.normal;
        rays.push_back({e.centroid + off * e.normal, d, std::numeric_limits<double>::infinity()});
      }
      hit.assign(rays.size(), 0);
      dist.assign(rays.size(), 0.0f);
      embree.firstHit(rays, hit, RayBatching::Packet16, dist);
      int back = 0;
      for (size_t k = 0; k < rays.size(); ++k) back += (hit[k] == kNoElement && std::isfinite(dist[k])) ? 1 : 0;
      hidden[i] = back == kRays ? 1 : 0;
    }
  });
  return hidden;
}


}  // namespace rad
