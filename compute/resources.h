// Buffers, images, shaders, pipelines, descriptor sets, submission and timestamp queries.
// Plain structs and free functions (as in niagara); the classes that own them call destroy().
#pragma once
#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "context.h"

namespace rad::vk {

enum class Memory {
  Device,    // device-local, not mapped
  Upload,    // host-visible and coherent, mapped: the CPU writes, the device reads
  Readback,  // host-visible (cached where possible), mapped: the device writes, the CPU reads
};

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;
  bool coherent = true;
};
Buffer createBuffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, Memory memory);
void destroy(const Context& ctx, Buffer& b);
// Makes device writes visible to the host for a Readback buffer that is not coherent.
void invalidate(const Context& ctx, const Buffer& b);

struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;  // 2D array view of all layers
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0, height = 0, layers = 0;
};
Image createImage(const Context& ctx, VkFormat format, uint32_t width, uint32_t height, uint32_t layers,
                  VkImageUsageFlags usage, VkImageAspectFlags aspect);
void destroy(const Context& ctx, Image& img);
VkDeviceSize imageBytes(VkFormat format, uint32_t width, uint32_t height, uint32_t layers);

VkShaderModule createShaderModule(const Context& ctx, const uint32_t* code, size_t bytes);

// One descriptor set whose binding i has type types[i].
struct DescriptorSet {
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
};
DescriptorSet createDescriptorSet(const Context& ctx, const std::vector<VkDescriptorType>& types,
                                  VkShaderStageFlags stages);
void destroy(const Context& ctx, DescriptorSet& d);
void writeBuffer(const Context& ctx, const DescriptorSet& d, uint32_t binding, VkDescriptorType type,
                 const Buffer& b);
void writeStorageImage(const Context& ctx, const DescriptorSet& d, uint32_t binding, VkImageView view);

VkPipelineLayout createPipelineLayout(const Context& ctx, VkDescriptorSetLayout setLayout, uint32_t pushBytes,
                                      VkShaderStageFlags pushStages);
VkPipeline createComputePipeline(const Context& ctx, VkPipelineLayout layout, const uint32_t* code, size_t bytes);

// A command buffer with a fence, for recording and waiting on one submission at a time.
struct Submission {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
};
Submission createSubmission(const Context& ctx);
void destroy(const Context& ctx, Submission& s);
void begin(const Context& ctx, Submission& s);
// Ends, submits, waits. Device loss surfaces as DeviceError.
void submitAndWait(const Context& ctx, Submission& s);

// Timestamp queries: write(i) after the stage that ends at mark i; seconds(i, j) between marks.
struct Timestamps {
  VkQueryPool pool = VK_NULL_HANDLE;
  uint32_t count = 0;
  double period = 1.0;  // nanoseconds per tick
  bool enabled = false;
};
Timestamps createTimestamps(const Context& ctx, uint32_t count);
void destroy(const Context& ctx, Timestamps& t);
void reset(VkCommandBuffer cmd, const Timestamps& t);
void write(VkCommandBuffer cmd, const Timestamps& t, uint32_t index, VkPipelineStageFlagBits stage);
// Reads back all marks after the submission finished; returns seconds between marks i and i+1.
std::vector<double> intervals(const Context& ctx, const Timestamps& t);

// A full memory barrier between two stages (the kernels here are few and large).
void barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags srcAccess, VkPipelineStageFlags dst,
             VkAccessFlags dstAccess);

}  // namespace rad::vk

namespace rad::vk {
// A device-local buffer filled with `bytes` from `data` through a staging buffer.
Buffer uploadBuffer(const Context& ctx, const void* data, VkDeviceSize bytes, VkBufferUsageFlags usage);
// Moves a whole image from UNDEFINED to `layout` (contents discarded).
void initLayout(VkCommandBuffer cmd, const Image& img, VkImageAspectFlags aspect, VkImageLayout layout);
// Copies `layers` layers of a GENERAL-layout colour image into a buffer, tightly packed.
void copyImageToBuffer(VkCommandBuffer cmd, const Image& img, uint32_t layers, const Buffer& dst);
}  // namespace rad::vk

namespace rad::vk {
// What raster/ needs of a graphics pipeline: no culling (facing is decided in the fragment
// shader), dynamic viewports and scissors, dynamic rendering, one colour and one depth target.
struct GraphicsPipelineDesc {
  const uint32_t* vertCode = nullptr;
  size_t vertBytes = 0;
  const uint32_t* fragCode = nullptr;
  size_t fragBytes = 0;
  std::vector<VkVertexInputAttributeDescription> attributes;  // all from binding 0
  uint32_t stride = 0;
  uint32_t viewports = 1;
  VkFormat colorFormat = VK_FORMAT_UNDEFINED;
  VkFormat depthFormat = VK_FORMAT_D32_SFLOAT;
  VkCompareOp depthCompare = VK_COMPARE_OP_GREATER;  // reverse-Z
};
VkPipeline createGraphicsPipeline(const Context& ctx, VkPipelineLayout layout, const GraphicsPipelineDesc& d);
}  // namespace rad::vk
