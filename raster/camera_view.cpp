#include "camera_view.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>

#include "resources.h"
#include "shaders/raster_layout.h"
#include "view_frag.spv.h"
#include "view_vert.spv.h"
#include "vk_check.h"

namespace rad {

namespace {

// What one camera-view submission draws with.
struct ViewTargets {
  const vk::Image& color;
  const vk::Image& depth;
  VkPipeline pipeline;
  VkPipelineLayout layout;
  const vk::Buffer& vertices;
  const vk::Buffer& indices;
  uint32_t indexCount;
  uint32_t W, H;
};

// Records the draw into v.color (left in GENERAL, ready to copy).
void recordView(VkCommandBuffer cmd, const ViewTargets& v, const gpu::ViewPush& push) {
  vk::initLayout(cmd, v.color, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL);
  vk::initLayout(cmd, v.depth, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL);
  VkRenderingAttachmentInfo ca{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  ca.imageView = v.color.view;
  ca.imageLayout = VK_IMAGE_LAYOUT_GENERAL;
  ca.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  ca.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  VkRenderingAttachmentInfo da{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  da.imageView = v.depth.view;
  da.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
  da.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  da.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  da.clearValue.depthStencil.depth = 0.0f;
  VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
  ri.renderArea = {{0, 0}, {v.W, v.H}};
  ri.layerCount = 1;
  ri.colorAttachmentCount = 1;
  ri.pColorAttachments = &ca;
  ri.pDepthAttachment = &da;
  vkCmdBeginRendering(cmd, &ri);
  VkViewport vp{0, 0, float(v.W), float(v.H), 0, 1};
  VkRect2D sc{{0, 0}, {v.W, v.H}};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, v.pipeline);
  vkCmdPushConstants(cmd, v.layout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(push), &push);
  VkDeviceSize off = 0;
  vkCmdBindVertexBuffers(cmd, 0, 1, v.vertices.buffer.ptr(), &off);
  vkCmdBindIndexBuffer(cmd, v.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
  vkCmdDrawIndexed(cmd, v.indexCount, 1, 0, 0, 0);
  vkCmdEndRendering(cmd);
  vk::barrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
              VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
}

// Box filter of supersample x supersample blocks of an RGBA float image W pixels wide.
ImageRGB boxFilter(const float* px, const Camera& cam, uint32_t W, int supersample) {
  ImageRGB out;
  out.width = cam.width;
  out.height = cam.height;
  out.rgb.assign(size_t(cam.width) * cam.height * 3, 0.0f);
  const double norm = 1.0 / (supersample * supersample);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      for (int c = 0; c < 3; ++c) {
        double sum = 0.0;
        for (int sy = 0; sy < supersample; ++sy)
          for (int sx = 0; sx < supersample; ++sx)
            sum += px[(size_t(y * supersample + sy) * W + size_t(x * supersample + sx)) * 4 + c];
        out.rgb[(size_t(y) * cam.width + x) * 3 + c] = float(sum * norm);
      }
  return out;
}

}  // namespace

ImageRGB renderCameraView(const vk::Context& ctx, const Geometry& geo, const std::vector<glm::dvec3>& radiance,
                          const Camera& cam, int supersample) {
  const uint32_t maxDim = ctx.props.limits.maxImageDimension2D;
  supersample = std::max(1, supersample);
  while (supersample > 1 && uint32_t(std::max(cam.width, cam.height) * supersample) > maxDim) --supersample;
  if (uint32_t(std::max(cam.width, cam.height)) > maxDim)
    throw InputError("camera size " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                     " exceeds the device's image limit " + std::to_string(maxDim));
  const uint32_t W = uint32_t(cam.width * supersample), H = uint32_t(cam.height * supersample);

  // Camera basis: right = normalize(cross(forward, up)); world up maps to the top of the image.
  glm::dvec3 fwd = glm::normalize(cam.look_at - cam.position);
  glm::dvec3 right = glm::normalize(glm::cross(fwd, cam.up));
  glm::dvec3 down = -glm::cross(right, fwd);
  double tanY = std::tan(cam.fov_y_deg * M_PI / 360.0);
  double tanX = tanY * double(cam.width) / double(cam.height);
  gpu::ViewPush push{glm::vec4(glm::vec3(cam.position), float(1e-6 * std::max(geo.diagonal, 1e-30))),
                     glm::vec4(glm::vec3(right / tanX), 0.f), glm::vec4(glm::vec3(down / tanY), 0.f),
                     glm::vec4(glm::vec3(fwd), 0.f)};

  std::vector<float> verts(geo.vertices.size() * 6);
  for (size_t i = 0; i < geo.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      verts[6 * i + k] = float(geo.vertices[i][k]);
      verts[6 * i + 3 + k] = float(radiance[i][k]);
    }
  }

  // Owners all: a throw anywhere below (or a submission that fails) leaves nothing behind.
  vk::Buffer vb = vk::uploadBuffer(ctx, verts.data(), verts.size() * sizeof(float), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  vk::Buffer ib = vk::uploadBuffer(ctx, geo.triangles.data(), geo.triangles.size() * sizeof(uint32_t),
                                   VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  vk::Image color = vk::createImage(ctx, VK_FORMAT_R32G32B32A32_SFLOAT, W, H, 1,
                                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                    VK_IMAGE_ASPECT_COLOR_BIT);
  vk::Image depth = vk::createImage(ctx, VK_FORMAT_D32_SFLOAT, W, H, 1, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                                    VK_IMAGE_ASPECT_DEPTH_BIT);
  vk::Buffer readback = vk::createBuffer(ctx, vk::imageBytes(color.format, W, H, 1), VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                         vk::Memory::Readback);
  vk::Unique<VkPipelineLayout> layout =
      vk::createPipelineLayout(ctx, VK_NULL_HANDLE, sizeof(push), VK_SHADER_STAGE_VERTEX_BIT);
  vk::GraphicsPipelineDesc d;
  d.vertCode = k_view_vert;
  d.vertBytes = sizeof(k_view_vert);
  d.fragCode = k_view_frag;
  d.fragBytes = sizeof(k_view_frag);
  d.attributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12}};
  d.stride = 6 * sizeof(float);
  d.colorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
  vk::Unique<VkPipeline> pipeline = vk::createGraphicsPipeline(ctx, layout, d);

  vk::Submission sub = vk::createSubmission(ctx);
  vk::begin(ctx, sub);
  recordView(sub.cmd, {color, depth, pipeline, layout, vb, ib, uint32_t(geo.triangles.size()), W, H}, push);
  vk::copyImageToBuffer(sub.cmd, color, 1, readback);
  vk::submitAndWait(ctx, sub);
  vk::invalidate(ctx, readback);
  return boxFilter(static_cast<const float*>(readback.mapped), cam, W, supersample);
}


}  // namespace rad
