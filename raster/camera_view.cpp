#include "camera_view.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include <glm/geometric.hpp>

#include "resources.h"
#include "base/clock.h"
#include "lit_pixel_frag.spv.h"
#include "lit_pixel_vert.spv.h"
#include "lit_vertex_vert.spv.h"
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
  VkDescriptorSet set;  // VK_NULL_HANDLE: none
  const vk::Buffer& vertices;
  const vk::Buffer& indices;
  uint32_t indexCount;
  uint32_t W, H;
  const void* push;
  uint32_t pushBytes;
  VkShaderStageFlags pushStages;
};

// Records the draw into v.color (left in GENERAL, ready to copy).
void recordView(VkCommandBuffer cmd, const ViewTargets& v) {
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
  if (v.set != VK_NULL_HANDLE)
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, v.layout, 0, 1, &v.set, 0, nullptr);
  vkCmdPushConstants(cmd, v.layout, v.pushStages, 0, v.pushBytes, v.push);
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

// The supersampling the device's image limit allows (or InputError when even 1 does not fit).
int fitSupersample(const vk::Context& ctx, const Camera& cam, int supersample) {
  const uint32_t maxDim = ctx.props.limits.maxImageDimension2D;
  supersample = std::max(1, supersample);
  while (supersample > 1 && uint32_t(std::max(cam.width, cam.height) * supersample) > maxDim) --supersample;
  if (uint32_t(std::max(cam.width, cam.height)) > maxDim)
    throw InputError("camera size " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                     " exceeds the device's image limit " + std::to_string(maxDim));
  return supersample;
}

// Camera basis: right = normalize(cross(forward, up)); world up maps to the top of the image.
gpu::ViewPush viewPush(const Camera& cam, double diagonal) {
  glm::dvec3 fwd = glm::normalize(cam.look_at - cam.position);
  glm::dvec3 right = glm::normalize(glm::cross(fwd, cam.up));
  glm::dvec3 down = -glm::cross(right, fwd);
  double tanY = std::tan(cam.fov_y_deg * M_PI / 360.0);
  double tanX = tanY * double(cam.width) / double(cam.height);
  return {glm::vec4(glm::vec3(cam.position), float(1e-6 * std::max(diagonal, 1e-30))),
          glm::vec4(glm::vec3(right / tanX), 0.f), glm::vec4(glm::vec3(down / tanY), 0.f),
          glm::vec4(glm::vec3(fwd), 0.f)};
}

// What a view pipeline is made of: its shaders, vertex layout and push constants, and the
// storage buffer its shaders read (none when lights is null).
struct ViewPipeline {
  const uint32_t* vert;
  size_t vertBytes;
  const uint32_t* frag;
  size_t fragBytes;
  std::vector<VkVertexInputAttributeDescription> attributes;
  uint32_t stride;
  const void* push;
  uint32_t pushBytes;
  VkShaderStageFlags pushStages;
  const void* storage = nullptr;  // bytes for set 0, binding 0
  size_t storageBytes = 0;
};

// Draws `vertices` (p.stride bytes each) and `indices` once, reads the image back, box-filters
// it; then draws timing->frames more, timed, if asked.
ImageRGB drawView(const vk::Context& ctx, const ViewPipeline& p, const std::vector<float>& verts,
                  const std::vector<uint32_t>& indices, const Camera& cam, int supersample, ViewFrames* timing) {
  supersample = fitSupersample(ctx, cam, supersample);
  const uint32_t W = uint32_t(cam.width * supersample), H = uint32_t(cam.height * supersample);
  // Owners all: a throw anywhere below (or a submission that fails) leaves nothing behind.
  vk::Buffer vb = vk::uploadBuffer(ctx, verts.data(), verts.size() * sizeof(float), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  vk::Buffer ib = vk::uploadBuffer(ctx, indices.data(), indices.size() * sizeof(uint32_t),
                                   VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  vk::Image color = vk::createImage(ctx, VK_FORMAT_R32G32B32A32_SFLOAT, W, H, 1,
                                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                    VK_IMAGE_ASPECT_COLOR_BIT);
  vk::Image depth = vk::createImage(ctx, VK_FORMAT_D32_SFLOAT, W, H, 1, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                                    VK_IMAGE_ASPECT_DEPTH_BIT);
  vk::Buffer readback = vk::createBuffer(ctx, vk::imageBytes(color.format, W, H, 1), VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                         vk::Memory::Readback);
  std::optional<vk::DescriptorSet> set;
  vk::Buffer storage;
  if (p.storage) {
    storage = vk::uploadBuffer(ctx, p.storage, p.storageBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    set = vk::createDescriptorSet(ctx, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, p.pushStages);
    vk::writeBuffer(ctx, *set, 0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, storage);
  }
  vk::Unique<VkPipelineLayout> layout =
      vk::createPipelineLayout(ctx, set ? VkDescriptorSetLayout(set->layout) : VK_NULL_HANDLE, p.pushBytes, p.pushStages);
  vk::GraphicsPipelineDesc d;
  d.vertCode = p.vert;
  d.vertBytes = p.vertBytes;
  d.fragCode = p.frag;
  d.fragBytes = p.fragBytes;
  d.attributes = p.attributes;
  d.stride = p.stride;
  d.colorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
  vk::Unique<VkPipeline> pipeline = vk::createGraphicsPipeline(ctx, layout, d);

  const ViewTargets targets{color, depth, pipeline, layout, set ? set->set : VK_NULL_HANDLE, vb, ib,
                            uint32_t(indices.size()), W, H, p.push, p.pushBytes, p.pushStages};
  vk::Submission sub = vk::createSubmission(ctx);
  vk::begin(ctx, sub);
  recordView(sub.cmd, targets);
  vk::copyImageToBuffer(sub.cmd, color, 1, readback);
  vk::submitAndWait(ctx, sub);
  vk::invalidate(ctx, readback);
  ImageRGB image = boxFilter(static_cast<const float*>(readback.mapped), cam, W, supersample);
  if (timing && timing->frames > 0) {  // the frame above was the warm-up
    const vk::Timestamps marks = vk::createTimestamps(ctx, 2);
    double deviceSeconds = 0.0;
    const double start = now();
    for (int f = 0; f < timing->frames; ++f) {
      vk::begin(ctx, sub);
      vk::reset(sub.cmd, marks);
      vk::write(sub.cmd, marks, 0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
      recordView(sub.cmd, targets);
      vk::write(sub.cmd, marks, 1, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);
      vk::submitAndWait(ctx, sub);
      deviceSeconds += vk::intervals(ctx, marks)[0];
    }
    timing->secondsPerFrame = (now() - start) / timing->frames;
    timing->deviceSecondsPerFrame = marks.enabled ? deviceSeconds / timing->frames : -1.0;
  }
  return image;
}

}  // namespace

ImageRGB renderCameraView(const vk::Context& ctx, const Geometry& geo, const std::vector<glm::dvec3>& radiance,
                          const Camera& cam, int supersample, ViewFrames* timing) {
  const gpu::ViewPush push = viewPush(cam, geo.diagonal);
  std::vector<float> verts(geo.vertices.size() * 6);
  for (size_t i = 0; i < geo.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      verts[6 * i + k] = float(geo.vertices[i][k]);
      verts[6 * i + 3 + k] = float(radiance[i][k]);
    }
  }
  const ViewPipeline p{k_view_vert, sizeof(k_view_vert), k_view_frag, sizeof(k_view_frag),
                       {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12}},
                       6 * sizeof(float), &push, sizeof(push), VK_SHADER_STAGE_VERTEX_BIT};
  return drawView(ctx, p, verts, geo.triangles, cam, supersample, timing);
}

ImageRGB renderLitView(const vk::Context& ctx, const LitView& view, const Camera& cam, int supersample,
                       ViewFrames* timing) {
  gpu::LitPush push{viewPush(cam, view.diagonal), glm::vec4(view.ambient, 0.0f),
                    glm::uvec4(view.flags, uint32_t(view.lights.size()), 0, 0)};
  std::vector<gpu::ViewLight> lights = view.lights;
  if (lights.empty()) lights.push_back({});  // a buffer must have a size; the count says none
  const auto attr = [](uint32_t location, VkFormat format, uint32_t floatOffset) {
    return VkVertexInputAttributeDescription{location, 0, format, uint32_t(floatOffset * sizeof(float))};
  };
  const VkFormat f3 = VK_FORMAT_R32G32B32_SFLOAT;
  // Per pixel: lit_pixel's pair; per vertex: lit_vertex.vert and view.frag (the colour alone).
  const bool perPixel = (view.flags & RAD_SHADE_PER_PIXEL) != 0;
  const ViewPipeline p{perPixel ? k_lit_pixel_vert : k_lit_vertex_vert,
                       perPixel ? sizeof(k_lit_pixel_vert) : sizeof(k_lit_vertex_vert),
                       perPixel ? k_lit_pixel_frag : k_view_frag,
                       perPixel ? sizeof(k_lit_pixel_frag) : sizeof(k_view_frag),
                       {attr(0, f3, 0), attr(1, f3, 3), attr(2, f3, 6), attr(3, f3, 9), attr(4, f3, 12),
                        attr(5, VK_FORMAT_R32_SFLOAT, 15), attr(6, f3, 16)},
                       kLitVertexFloats * sizeof(float), &push, sizeof(push),
                       VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT,
                       lights.data(), lights.size() * sizeof(gpu::ViewLight)};
  return drawView(ctx, p, view.vertices, view.triangles, cam, supersample, timing);
}

}  // namespace rad
