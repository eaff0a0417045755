// The camera's view of a solution: per-vertex radiance rasterized with Gouraud interpolation
// into a float RGB image (supersampled, box-filtered), for radiance.exr and preview.png.
#pragma once
#include <vector>

#include <glm/vec3.hpp>

#include "context.h"
#include "mesh/geometry.h"
#include "output/output.h"
#include "scene/scene.h"

namespace rad {

// vertexRadiance: one value per Geometry::vertices entry (L = B / pi).
ImageRGB renderCameraView(const vk::Context& ctx, const Geometry& geometry,
                          const std::vector<glm::dvec3>& vertexRadiance, const Camera& camera, int supersample = 2);

}  // namespace rad
