// The camera's view of a solution: per-vertex radiance rasterized with Gouraud interpolation
// into a float RGB image (supersampled, box-filtered), for radiance.exr and preview.png; and the
// same view with local lighting (`radiosity render`'s techniques, docs/render.md).
#pragma once
#include <vector>

#include <glm/vec3.hpp>

#include "context.h"
#include "mesh/geometry.h"
#include "output/output.h"
#include "scene/scene.h"
#include "shaders/raster_layout.h"

namespace rad {

// Frames to time after the image is drawn (`radiosity render --frames`): each frame is recorded,
// submitted and waited for, without reading back; secondsPerFrame is their wall clock mean,
// deviceSecondsPerFrame the mean between timestamps around the draw (-1: no timestamps).
struct ViewFrames {
  int frames = 0;
  double secondsPerFrame = 0.0;
  double deviceSecondsPerFrame = -1.0;
};

// vertexRadiance: one value per Geometry::vertices entry (L = B / pi).
ImageRGB renderCameraView(const vk::Context& ctx, const Geometry& geometry,
                          const std::vector<glm::dvec3>& vertexRadiance, const Camera& camera, int supersample = 2,
                          ViewFrames* timing = nullptr);

// A mesh with what local lighting needs per vertex, kLitVertexFloats floats each: position,
// normal (unit), radiance L, reflectance, specular, shininess, emitted radiance (emission / pi).
inline constexpr int kLitVertexFloats = 19;
struct LitView {
  std::vector<float> vertices;
  std::vector<uint32_t> triangles;
  double diagonal = 0.0;  // the scene's size, for the near plane
  std::vector<gpu::ViewLight> lights;
  glm::vec3 ambient{0.0f};  // ambient radiance
  uint32_t flags = 0;       // RAD_SHADE_* (shaders/raster_layout.h)
};
ImageRGB renderLitView(const vk::Context& ctx, const LitView& view, const Camera& camera, int supersample = 2,
                       ViewFrames* timing = nullptr);

}  // namespace rad
