// Buffers, images, shaders, pipelines, descriptor sets, submission and timestamp queries.
// Plain structs and free functions (as in niagara), made of vk::Unique owners (unique.h): they
// are move-only and destroy themselves, so a half-built object leaves nothing behind.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "context.h"
#include "unique.h"

namespace rad::vk {

enum class Memory {
  Device,    // device-local, not mapped
  Upload,    // host-visible and coherent, mapped: the CPU writes, the device reads
  Readback,  // host-visible (cached where possible), mapped: the device writes, the CPU reads
};

// Members in this order so that the buffer goes before its memory.
struct Buffer {
  Unique<VkDeviceMemory> memory;
  Unique<VkBuffer> buffer;
  VkDeviceSize size = 0;
  void* mapped = nullptr;
  bool coherent = true;
};
Buffer createBuffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, Memory memory);
// Makes device writes visible to the host for a Readback buffer that is not coherent.
void invalidate(const Context& ctx, const Buffer& b);

struct Image {
  Unique<VkDeviceMemory> memory;
  Unique<VkImage> image;
  Unique<VkImageView> view;  // 2D array view of all layers
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0, height = 0, layers = 0;
};
Image createImage(const Context& ctx, VkFormat format, uint32_t width, uint32_t height, uint32_t layers,
                  VkImageUsageFlags usage, VkImageAspectFlags aspect);
VkDeviceSize imageBytes(VkFormat format, uint32_t width, uint32_t height, uint32_t layers);

Unique<VkShaderModule> createShaderModule(const Context& ctx, const uint32_t* code, size_t bytes);

// One descriptor set whose binding i has type types[i].
struct DescriptorSet {
  Unique<VkDescriptorSetLayout> layout;
  Unique<VkDescriptorPool> pool;
  VkDescriptorSet set = VK_NULL_HANDLE;  // freed with the pool
};
DescriptorSet createDescriptorSet(const Context& ctx, const std::vector<VkDescriptorType>& types,
                                  VkShaderStageFlags stages);
void writeBuffer(const Context& ctx, const DescriptorSet& d, uint32_t binding, VkDescriptorType type,
                 const Buffer& b);
void writeStorageImage(const Context& ctx, const DescriptorSet& d, uint32_t binding, VkImageView view);

Unique<VkPipelineLayout> createPipelineLayout(const Context& ctx, VkDescriptorSetLayout setLayout, uint32_t pushBytes,
                                              VkShaderStageFlags pushStages);
Unique<VkPipeline> createComputePipeline(const Context& ctx, VkPipelineLayout layout, const uint32_t* code,
                                         size_t bytes);

// RADIOSITY_FAULT_INJECT, a test hook: "device_lost_after_submissions=N" or
// "out_of_device_memory_after_submissions=N" (the older "..._after_batches=N" still accepted)
// makes submission N+1 of a Submission, counted from when it was armed, throw DeviceError with
// VK_ERROR_DEVICE_LOST or VK_ERROR_OUT_OF_DEVICE_MEMORY instead of running, as a driver would
// report it. Unset or empty: no fault.
struct FaultInjection {
  int64_t afterSubmissions = -1;  // -1: none
  VkResult result = VK_SUCCESS;
  std::string spec;  // the variable's text, for the message
};
FaultInjection parseFaultInjection(const char* spec);  // throws RuntimeError when malformed
FaultInjection faultInjectionFromEnvironment();        // parses RADIOSITY_FAULT_INJECT

// A command buffer (from a pool of its own: pools are not thread-safe) with a fence, for
// recording and waiting on one submission at a time.
struct Submission {
  Unique<VkCommandPool> pool;
  VkCommandBuffer cmd = VK_NULL_HANDLE;  // freed with the pool
  Unique<VkFence> fence;
  FaultInjection fault;    // none unless the owner arms it
  uint64_t submitted = 0;  // submissions since it was armed
};
Submission createSubmission(const Context& ctx);
void begin(const Context& ctx, Submission& s);
// Ends, submits, waits. Device loss surfaces as DeviceError; so does an armed fault.
void submitAndWait(const Context& ctx, Submission& s);

// Timestamp queries: write(i) after the stage that ends at mark i; seconds(i, j) between marks.
struct Timestamps {
  Unique<VkQueryPool> pool;
  uint32_t count = 0;
  double period = 1.0;  // nanoseconds per tick
  bool enabled = false;
};
Timestamps createTimestamps(const Context& ctx, uint32_t count);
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
// shader), one dynamic viewport and scissor, dynamic rendering, one colour and one depth target.
struct GraphicsPipelineDesc {
  const uint32_t* vertCode = nullptr;
  size_t vertBytes = 0;
  const uint32_t* fragCode = nullptr;
  size_t fragBytes = 0;
  std::vector<VkVertexInputAttributeDescription> attributes;  // all from binding 0
  uint32_t stride = 0;
  VkFormat colorFormat = VK_FORMAT_UNDEFINED;
  VkFormat depthFormat = VK_FORMAT_D32_SFLOAT;
  VkCompareOp depthCompare = VK_COMPARE_OP_GREATER;  // reverse-Z
};
Unique<VkPipeline> createGraphicsPipeline(const Context& ctx, VkPipelineLayout layout, const GraphicsPipelineDesc& d);
}  // namespace rad::vk
