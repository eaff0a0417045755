#include "light_source.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "base/clock.h"
#include "base/error.h"
#include "formfactor/hemicube.h"
#include "formfactor/light_irradiance.h"
#include "hemicube_frag.spv.h"
#include "light_skirt_vert.spv.h"
#include "light_vert.spv.h"
#include "vk_check.h"

namespace rad {

using glm::dvec3;

namespace {

constexpr double kPi = std::numbers::pi;

// The solid angle of [0, a] x [0, b] on a plane at distance 1, seen from the origin.
double cornerSolidAngle(double a, double b) { return std::atan(a * b / std::sqrt(1.0 + a * a + b * b)); }

FaceProjection projection(const dvec3& eye, double near, const dvec3& X, const dvec3& Y, const dvec3& F, double wz) {
  return {glm::vec4(glm::vec3(eye), float(near)), glm::vec4(glm::vec3(X), 0.0f), glm::vec4(glm::vec3(Y), 0.0f),
          glm::vec4(glm::vec3(F), float(wz))};
}

// Six faces looking along +-x, +-y, +-z, each with right X, down Y = F x X and forward F, a
// right-handed triple as hemicube.cpp's faces (front faces stay counter-clockwise on screen);
// pixel (col, row) looks along F + u X + v Y, u and v its centre in [-1, 1].
void cubeViews(const Light& light, uint32_t R, double near, const std::vector<double>& omega, LightViews& lv) {
  const dvec3 F[kLightCubeFaces] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const dvec3 X[kLightCubeFaces] = {{0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}};
  lv.count = kLightCubeFaces;
  lv.scale = light.power;
  lv.weights.assign(size_t(kLightCubeFaces) * R * R, 0);
  const bool spot = light.type == LightType::Spot;
  for (uint32_t f = 0; f < kLightCubeFaces; ++f) {
    const dvec3 Y = glm::cross(F[f], X[f]);
    lv.views[f] = projection(light.position, near, X[f], Y, F[f], 0.0);
    for (uint32_t row = 0; row < R; ++row)
      for (uint32_t col = 0; col < R; ++col) {
        double s = 1.0;
        if (spot) {
          const double u = -1.0 + (2.0 * col + 1.0) / R, v = -1.0 + (2.0 * row + 1.0) / R;
          s = spotProfile(light, glm::dot(light.direction, glm::normalize(F[f] + u * X[f] + v * Y)));
        }
        const double fraction = s * omega[size_t(row) * R + col] / (4.0 * kPi);
        lv.weights[(size_t(f) * R + row) * R + col] = uint64_t(std::llround(fraction * kFixedPointOne));
      }
  }
}

// One orthographic view along the light's direction, a square around the scene's bounds as
// seen along it; the eye 4 bounding radii behind the centre, depth over 6 radii (light_view.glsl).
void orthographicView(const Light& light, const Geometry& geo, uint32_t R, LightViews& lv) {
  const dvec3 F = light.direction;
  const dvec3 a = std::abs(F.x) < 0.6 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
  const dvec3 X = glm::normalize(glm::cross(a, F)), Y = glm::cross(F, X);
  const dvec3 c = 0.5 * (geo.boundsMin + geo.boundsMax);
  double half = 0.0;
  for (int k = 0; k < 8; ++k) {
    const dvec3 p((k & 1 ? geo.boundsMax : geo.boundsMin).x, (k & 2 ? geo.boundsMax : geo.boundsMin).y,
                  (k & 4 ? geo.boundsMax : geo.boundsMin).z);
    half = std::max({half, std::abs(glm::dot(p - c, X)), std::abs(glm::dot(p - c, Y))});
  }
  half = std::max(half * (1.0 + 1e-6), 1e-30);  // float rounding must not clip the bounds
  const double r = std::max(0.5 * geo.diagonal, 1e-30);
  lv.count = 1;
  lv.views[0] = projection(c - 4.0 * r * F, 0.0, X / half, Y / half, F, 1.0 / (6.0 * r));
  lv.texel = 2.0 * half / R;
  lv.scale = light.irradiance * (4.0 * half * half);
  lv.weights.assign(size_t(kLightCubeFaces) * R * R, 0);
  std::fill(lv.weights.begin(), lv.weights.begin() + size_t(R) * R,
            uint64_t(std::llround(kFixedPointOne / (double(R) * R))));
}

}  // namespace

double cubePixelSolidAngle(uint32_t R, uint32_t col, uint32_t row) {
  const double u0 = -1.0 + 2.0 * col / R, u1 = -1.0 + 2.0 * (col + 1) / R;
  const double v0 = -1.0 + 2.0 * row / R, v1 = -1.0 + 2.0 * (row + 1) / R;
  return cornerSolidAngle(u1, v1) - cornerSolidAngle(u0, v1) - cornerSolidAngle(u1, v0) + cornerSolidAngle(u0, v0);
}

std::vector<double> cubeFaceSolidAngles(uint32_t R) {
  // From the corner function on the (R + 1)^2 pixel corners: 4x fewer arc tangents per pixel.
  std::vector<double> corner(size_t(R + 1) * (R + 1));
  for (uint32_t j = 0; j <= R; ++j)
    for (uint32_t i = 0; i <= R; ++i) corner[size_t(j) * (R + 1) + i] = cornerSolidAngle(-1.0 + 2.0 * i / R, -1.0 + 2.0 * j / R);
  std::vector<double> omega(size_t(R) * R);
  for (uint32_t row = 0; row < R; ++row)
    for (uint32_t col = 0; col < R; ++col) {
      const double* c0 = &corner[size_t(row) * (R + 1) + col];
      const double* c1 = c0 + (R + 1);
      omega[size_t(row) * R + col] = c1[1] - c1[0] - c0[1] + c0[0];
    }
  return omega;
}

LightViews lightViews(const Light& light, const Geometry& geometry, uint32_t R, double nearPlane,
                      const std::vector<double>* faceSolidAngles) {
  LightViews lv;
  if (light.type == LightType::Directional) {
    orthographicView(light, geometry, R, lv);
  } else if (faceSolidAngles) {
    cubeViews(light, R, nearPlane, *faceSolidAngles, lv);
  } else {
    cubeViews(light, R, nearPlane, cubeFaceSolidAngles(R), lv);
  }
  return lv;
}

LightRaster::LightRaster(const vk::Context& ctx, const Geometry& geometry, const LightRasterOptions& options)
    : ctx_(ctx), geo_(geometry), opt_(options), R_(options.resolution) {
  if (R_ < 2 || R_ > maxResolution(ctx))
    throw InputError("light resolution " + std::to_string(R_) + " is not in [2, " + std::to_string(maxResolution(ctx)) +
                     "] (the device's image limit)");
  faces_ = vk::createBuffer(ctx, sizeof(FaceProjection) * kLightCubeFaces, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                            vk::Memory::Upload);
  HemicubeMeshOptions mo;
  mo.skirtWidth = opt_.skirtWidth * geo_.diagonal;
  mesh_ = std::make_unique<HemicubeMesh>(ctx, geo_, mo, kLightCubeFaces, faces_);
  items_img_ = vk::createImage(ctx, VK_FORMAT_R32_UINT, R_, R_, kLightCubeFaces,
                               VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_STORAGE_BIT |
                                   VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                               VK_IMAGE_ASPECT_COLOR_BIT);
  depth_ = vk::createImage(ctx, VK_FORMAT_D32_SFLOAT, R_, R_, kLightCubeFaces,
                           VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
  if (opt_.keepItems)
    itemReadback_ = vk::createBuffer(ctx, vk::imageBytes(VK_FORMAT_R32_UINT, R_, R_, kLightCubeFaces),
                                     VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::Memory::Readback);
  set_ = vk::createDescriptorSet(ctx, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, VK_SHADER_STAGE_VERTEX_BIT);
  vk::writeBuffer(ctx, set_, 0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, faces_);
  layout_ = vk::createPipelineLayout(ctx, set_.layout, 0, 0);
  const ItemShaders shaders{k_light_vert,    sizeof(k_light_vert), k_light_skirt_vert, sizeof(k_light_skirt_vert),
                            k_hemicube_frag, sizeof(k_hemicube_frag)};
  pipelines_ = createItemPipelines(ctx, layout_, shaders);
  submission_ = vk::createSubmission(ctx);
  kernels_ = std::make_unique<vk::FormFactorKernels>(
      ctx, R_, uint32_t(geo_.elements.size()), 1, items_img_.view,
      std::vector<uint64_t>(size_t(kLightCubeFaces) * R_ * R_, 0), vk::Accumulation::FixedPoint, 1, kLightCubeFaces);
  vk::begin(ctx, submission_);
  vk::initLayout(submission_.cmd, items_img_, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL);
  vk::initLayout(submission_.cmd, depth_, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL);
  vk::submitAndWait(ctx, submission_);
}

LightRaster::~LightRaster() { vkDeviceWaitIdle(ctx_.device); }

void LightRaster::record(uint32_t views) {
  VkCommandBuffer cmd = submission_.cmd;
  // The previous light's kernels and copies read these images; wait for them before clearing.
  vk::barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
              VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT,
              VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT |
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
              VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
  // All six layers are cleared; a directional light draws only the first.
  beginItemRendering(cmd, items_img_, depth_, R_, kLightCubeFaces);
  const VkViewport vp{0, 0, float(R_), float(R_), 0, 1};
  const VkRect2D sc{{0, 0}, {R_, R_}};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_.set, 0, nullptr);
  mesh_->draw(cmd, pipelines_.triangles, pipelines_.skirts, views);
  vkCmdEndRendering(cmd);
  kernels_->record(cmd, 1);
  if (opt_.keepItems) {
    vk::barrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    vk::copyImageToBuffer(cmd, items_img_, kLightCubeFaces, itemReadback_);
  }
}

void LightRaster::addPower(const Light& light, std::vector<dvec3>& power) {
  if (light.type != LightType::Directional && faceSolidAngles_.empty()) faceSolidAngles_ = cubeFaceSolidAngles(R_);
  const LightViews lv = lightViews(light, geo_, R_, opt_.nearPlane * geo_.diagonal, &faceSolidAngles_);
  std::copy(lv.views.begin(), lv.views.end(), static_cast<FaceProjection*>(faces_.mapped));
  kernels_->setWeights(lv.weights);
  vk::begin(ctx_, submission_);
  record(lv.count);
  const double t0 = now();
  vk::submitAndWait(ctx_, submission_);
  deviceSeconds_ += now() - t0;
  views_ += lv.count;
  SparseRow row;
  kernels_->readRows(std::span<SparseRow>(&row, 1));
  for (size_t i = 0; i < row.element.size(); ++i) power[row.element[i]] += lv.scale * double(row.factor[i]);
  if (opt_.keepItems) {
    vk::invalidate(ctx_, itemReadback_);
    const auto* src = static_cast<const uint32_t*>(itemReadback_.mapped);
    items_.assign(src, src + size_t(kLightCubeFaces) * R_ * R_);
  }
}

std::vector<dvec3> LightRaster::perElement(std::span<const Light> lights) {
  std::vector<dvec3> E(geo_.elements.size(), dvec3(0.0));
  for (const Light& l : lights) addPower(l, E);
  for (size_t i = 0; i < E.size(); ++i) E[i] = geo_.elements[i].area > 0.0 ? E[i] / geo_.elements[i].area : dvec3(0.0);
  return E;
}

}  // namespace rad
