// Skirts: strips kSkirtWidth x the scene diagonal wide along every boundary edge of every
// surface, slanted 45 degrees in under the surface and straddling the edge, drawn first.
// Surfaces never share vertices, so where two meet (a room's corner, a box standing on a floor)
// the rasterizer leaves a few hemicube pixels along the seam showing what lies behind it (the
// room next door, the floor under the box): a light leak. A ray there hits a skirt first. Seen
// from where its element's surface is seen from (in front of the surface, on its side of the
// edge), a skirt counts for the element it hangs from, so a closed room still sums to 1; from
// anywhere else it is an occluder that shows no element (hemicube_skirt.vert), so light never
// reaches through. Wider than the leaking band, shallower behind the surface than
// kTwoSidedOffset, and at most a tenth of the elements it hangs from wide, so tiny surfaces are
// not hidden by their own. The measurements behind these sizes: docs/hemicube-notes.md.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "mesh/geometry.h"

namespace rad {

constexpr double kSkirtWidth = 1e-4;  // x the scene diagonal
struct Skirt {
  std::array<glm::dvec3, 4> corner;  // counter-clockwise seen from the surface's front side
  uint32_t element = 0;
  glm::dvec4 front{0.0}, side{0.0};  // planes (n, -n.p): the eye counts it where both are > 0
};
// width: absolute (kSkirtWidth x the diagonal for the bake).
std::vector<Skirt> hemicubeSkirts(const Geometry& geometry, double width);

}  // namespace rad
