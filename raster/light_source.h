// The lights' first shots through item buffers (docs/hemicube-notes.md, Lights through item
// buffers): a point or spot light renders the six full faces of a cube around its position, a
// directional light one orthographic view along its direction covering the scene's bounds,
// into R32_UINT item buffers with the hemicube's fragment shader and skirts; compute/'s kernels
// (ff_accumulate_pixels.comp) sum, per element, the fraction of the light's power that each
// pixel carries. Shadows are exact at the item buffer's resolution. The ray-cast first shot
// (formfactor/light_irradiance.h) is the check; solver.light_method picks one.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "context.h"
#include "ff_kernels.h"
#include "hemicube_mesh.h"
#include "mesh/geometry.h"
#include "resources.h"
#include "scene/scene.h"
#include "skirts.h"

namespace rad {

constexpr uint32_t kLightCubeFaces = 6;

// A light's views and what each pixel carries: weights[(view * R + row) * R + col] is the
// fraction of `scale` (W per channel) through that pixel, in units of 2^-40 (kFixedPointOne);
// the element a pixel shows receives scale x fraction. Point, spot: scale = power, fraction =
// s(alpha) dOmega / 4 pi (dOmega the pixel's exact solid angle); directional: scale = E_0 x the
// view's area, fraction = 1 / R^2 (views 1-5 weigh nothing).
struct LightViews {
  std::array<FaceProjection, kLightCubeFaces> views{};
  uint32_t count = 0;  // 6 or 1
  std::vector<uint64_t> weights;
  glm::dvec3 scale{0.0};
  double texel = 0.0;  // directional: a pixel's side in scene units; 0 for a cube
};
// faceSolidAngles: cubeFaceSolidAngles(R), computed here where null.
LightViews lightViews(const Light& light, const Geometry& geometry, uint32_t R, double nearPlane,
                      const std::vector<double>* faceSolidAngles = nullptr);

// The exact solid angle of pixel (col, row) of an R x R cube face at distance 1.
double cubePixelSolidAngle(uint32_t R, uint32_t col, uint32_t row);
// The same for every pixel of a face, row-major (the six faces share it).
std::vector<double> cubeFaceSolidAngles(uint32_t R);

struct LightRasterOptions {
  uint32_t resolution = 512;  // cube face / orthographic view side, pixels (solver.light_resolution)
  double nearPlane = 1e-6;    // x the scene diagonal
  double skirtWidth = kSkirtWidth;  // x the scene diagonal (skirts.h)
  bool keepItems = false;     // keep the last light's item buffers for lastItems() (tests)
};

class LightRaster {
 public:
  LightRaster(const vk::Context& ctx, const Geometry& geometry, const LightRasterOptions& options);
  ~LightRaster();  // waits for the device
  LightRaster(const LightRaster&) = delete;
  LightRaster& operator=(const LightRaster&) = delete;

  // Per element, the mean irradiance the lights deliver (W/m^2 per channel): E_j = Phi_j / A_j.
  std::vector<glm::dvec3> perElement(std::span<const Light> lights);
  // What one light delivers to each element, Phi_j (W per channel), added to `power`.
  void addPower(const Light& light, std::vector<glm::dvec3>& power);

  uint32_t resolution() const { return R_; }
  // With keepItems: the last light's item buffers, 6 layers of R x R (unused layers hold none).
  const std::vector<uint32_t>& lastItems() const { return items_; }
  uint64_t views() const { return views_; }  // views rendered so far
  double deviceSeconds() const { return deviceSeconds_; }  // submissions' wall time

  static uint32_t maxResolution(const vk::Context& ctx) { return ctx.props.limits.maxImageDimension2D; }

 private:
  void record(uint32_t views);

  const vk::Context& ctx_;
  const Geometry& geo_;
  LightRasterOptions opt_;
  uint32_t R_;
  // Owners in creation order, so they go in reverse.
  vk::Buffer faces_, itemReadback_;
  std::unique_ptr<HemicubeMesh> mesh_;
  vk::Image items_img_, depth_;
  vk::DescriptorSet set_;
  vk::Unique<VkPipelineLayout> layout_;
  ItemPipelines pipelines_;
  vk::Submission submission_;
  std::vector<double> faceSolidAngles_;
  std::unique_ptr<vk::FormFactorKernels> kernels_;
  std::vector<uint32_t> items_;
  uint64_t views_ = 0;
  double deviceSeconds_ = 0.0;
};

}  // namespace rad
