#include "resources.h"

#include <algorithm>
#include <mutex>
#include <cstdlib>
#include <cstring>
#include <string>

#include "vk_check.h"

namespace rad::vk {

static uint32_t findMemoryType(const Context& ctx, uint32_t bits, VkMemoryPropertyFlags want,
                               VkMemoryPropertyFlags avoid = 0) {
  for (int pass = 0; pass < 2; ++pass) {
    for (uint32_t i = 0; i < ctx.memory.memoryTypeCount; ++i) {
      VkMemoryPropertyFlags f = ctx.memory.memoryTypes[i].propertyFlags;
      if (!(bits & (1u << i)) || (f & want) != want) continue;
      if (pass == 0 && (f & avoid)) continue;
      return i;
    }
  }
  return UINT32_MAX;
}

static Unique<VkDeviceMemory> allocate(const Context& ctx, const VkMemoryRequirements& req, Memory kind,
                                       bool& coherent) {
  uint32_t type = UINT32_MAX;
  coherent = true;
  switch (kind) {
    case Memory::Device:
      type = findMemoryType(ctx, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
      if (type == UINT32_MAX) type = findMemoryType(ctx, req.memoryTypeBits, 0);
      break;
    case Memory::Upload:
      type = findMemoryType(ctx, req.memoryTypeBits,
                            VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
      break;
    case Memory::Readback:
      type = findMemoryType(ctx, req.memoryTypeBits,
                            VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
      if (type == UINT32_MAX)
        type = findMemoryType(ctx, req.memoryTypeBits,
                              VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
      break;
  }
  if (type == UINT32_MAX) throw RuntimeError("no suitable Vulkan memory type for a " + std::to_string(req.size) + "-byte allocation");
  coherent = ctx.memory.memoryTypes[type].propertyFlags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = type;
  VkDeviceMemory mem = VK_NULL_HANDLE;
  VK_CREATE(vkAllocateMemory(ctx.device, &ai, nullptr, &mem));
  detail::memoryAllocated(mem, ai.allocationSize);
  return {ctx.device, mem};
}

Buffer createBuffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, Memory memory) {
  Buffer b;
  b.size = size;
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = size;
  bi.usage = usage;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer buffer = VK_NULL_HANDLE;
  VK_CREATE(vkCreateBuffer(ctx.device, &bi, nullptr, &buffer));
  b.buffer = {ctx.device, buffer};
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(ctx.device, b.buffer, &req);
  b.memory = allocate(ctx, req, memory, b.coherent);
  VK_CHECK(vkBindBufferMemory(ctx.device, b.buffer, b.memory, 0));
  if (memory != Memory::Device) VK_CHECK(vkMapMemory(ctx.device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
  return b;
}

void invalidate(const Context& ctx, const Buffer& b) {
  if (b.coherent || !b.mapped) return;
  VkMappedMemoryRange r{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  r.memory = b.memory;
  r.size = VK_WHOLE_SIZE;
  VK_CHECK(vkInvalidateMappedMemoryRanges(ctx.device, 1, &r));
}

Image createImage(const Context& ctx, VkFormat format, uint32_t width, uint32_t height, uint32_t layers,
                  VkImageUsageFlags usage, VkImageAspectFlags aspect) {
  Image img;
  img.format = format;
  img.width = width;
  img.height = height;
  img.layers = layers;
  VkImageCreateInfo ii{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ii.imageType = VK_IMAGE_TYPE_2D;
  ii.format = format;
  ii.extent = {width, height, 1};
  ii.mipLevels = 1;
  ii.arrayLayers = layers;
  ii.samples = VK_SAMPLE_COUNT_1_BIT;
  ii.tiling = VK_IMAGE_TILING_OPTIMAL;
  ii.usage = usage;
  ii.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImage image = VK_NULL_HANDLE;
  VK_CREATE(vkCreateImage(ctx.device, &ii, nullptr, &image));
  img.image = {ctx.device, image};
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(ctx.device, img.image, &req);
  bool coherent;
  img.memory = allocate(ctx, req, Memory::Device, coherent);
  VK_CHECK(vkBindImageMemory(ctx.device, img.image, img.memory, 0));
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = img.image;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D_ARRAY;
  vi.format = format;
  vi.subresourceRange = {aspect, 0, 1, 0, layers};
  VkImageView view = VK_NULL_HANDLE;
  VK_CREATE(vkCreateImageView(ctx.device, &vi, nullptr, &view));
  img.view = {ctx.device, view};
  return img;
}

VkDeviceSize imageBytes(VkFormat format, uint32_t width, uint32_t height, uint32_t layers) {
  VkDeviceSize texel = format == VK_FORMAT_R32G32B32A32_SFLOAT ? 16 : 4;
  return texel * width * height * layers;
}

Unique<VkShaderModule> createShaderModule(const Context& ctx, const uint32_t* code, size_t bytes) {
  VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  ci.codeSize = bytes;
  ci.pCode = code;
  VkShaderModule m = VK_NULL_HANDLE;
  VK_CREATE(vkCreateShaderModule(ctx.device, &ci, nullptr, &m));
  return {ctx.device, m};
}

DescriptorSet createDescriptorSet(const Context& ctx, const std::vector<VkDescriptorType>& types,
                                  VkShaderStageFlags stages) {
  DescriptorSet d;
  std::vector<VkDescriptorSetLayoutBinding> bindings(types.size());
  std::vector<VkDescriptorPoolSize> sizes;
  for (uint32_t i = 0; i < types.size(); ++i) {
    bindings[i] = {i, types[i], 1, stages, nullptr};
    sizes.push_back({types[i], 1});
  }
  VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  li.bindingCount = uint32_t(bindings.size());
  li.pBindings = bindings.data();
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  VK_CREATE(vkCreateDescriptorSetLayout(ctx.device, &li, nullptr, &layout));
  d.layout = {ctx.device, layout};
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.maxSets = 1;
  pi.poolSizeCount = uint32_t(sizes.size());
  pi.pPoolSizes = sizes.data();
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VK_CREATE(vkCreateDescriptorPool(ctx.device, &pi, nullptr, &pool));
  d.pool = {ctx.device, pool};
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = d.pool;
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = d.layout.ptr();
  VK_CHECK(vkAllocateDescriptorSets(ctx.device, &ai, &d.set));
  return d;
}

void writeBuffer(const Context& ctx, const DescriptorSet& d, uint32_t binding, VkDescriptorType type,
                 const Buffer& b) {
  VkDescriptorBufferInfo bi{b.buffer, 0, VK_WHOLE_SIZE};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = d.set;
  w.dstBinding = binding;
  w.descriptorCount = 1;
  w.descriptorType = type;
  w.pBufferInfo = &bi;
  vkUpdateDescriptorSets(ctx.device, 1, &w, 0, nullptr);
}

void writeStorageImage(const Context& ctx, const DescriptorSet& d, uint32_t binding, VkImageView view) {
  VkDescriptorImageInfo ii{VK_NULL_HANDLE, view, VK_IMAGE_LAYOUT_GENERAL};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = d.set;
  w.dstBinding = binding;
  w.descriptorCount = 1;
  w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
  w.pImageInfo = &ii;
  vkUpdateDescriptorSets(ctx.device, 1, &w, 0, nullptr);
}

Unique<VkPipelineLayout> createPipelineLayout(const Context& ctx, VkDescriptorSetLayout setLayout, uint32_t pushBytes,
                                              VkShaderStageFlags pushStages) {
  VkPushConstantRange range{pushStages, 0, pushBytes};
  VkPipelineLayoutCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  ci.setLayoutCount = setLayout ? 1 : 0;
  ci.pSetLayouts = &setLayout;
  ci.pushConstantRangeCount = pushBytes ? 1 : 0;
  ci.pPushConstantRanges = &range;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VK_CREATE(vkCreatePipelineLayout(ctx.device, &ci, nullptr, &layout));
  return {ctx.device, layout};
}

Unique<VkPipeline> createComputePipeline(const Context& ctx, VkPipelineLayout layout, const uint32_t* code,
                                         size_t bytes) {
  Unique<VkShaderModule> module = createShaderModule(ctx, code, bytes);
  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  ci.stage.module = module;
  ci.stage.pName = "main";
  ci.layout = layout;
  VkPipeline p = VK_NULL_HANDLE;
  VK_CREATE(vkCreateComputePipelines(ctx.device, ctx.pipelineCache, 1, &ci, nullptr, &p));
  return {ctx.device, p};
}

FaultInjection parseFaultInjection(const char* spec) {
  FaultInjection f;
  if (!spec || !*spec) return f;
  f.spec = spec;
  const std::string text = spec;
  // It counts submissions; "_after_batches" is the older, misleading name, still accepted.
  const struct {
    const char* key;
    VkResult result;
  } kinds[] = {{"device_lost_after_submissions=", VK_ERROR_DEVICE_LOST},
               {"out_of_device_memory_after_submissions=", VK_ERROR_OUT_OF_DEVICE_MEMORY},
               {"device_lost_after_batches=", VK_ERROR_DEVICE_LOST},
               {"out_of_device_memory_after_batches=", VK_ERROR_OUT_OF_DEVICE_MEMORY}};
  for (const auto& k : kinds) {
    const std::string key = k.key;
    if (text.rfind(key, 0) != 0) continue;
    const std::string number = text.substr(key.size());
    if (!number.empty() && number.size() < 18 && number.find_first_not_of("0123456789") == std::string::npos) {
      f.afterSubmissions = std::stoll(number);
      f.result = k.result;
      return f;
    }
  }
  throw RuntimeError("RADIOSITY_FAULT_INJECT: expected device_lost_after_submissions=N or "
                     "out_of_device_memory_after_submissions=N, got '" + text + "'");
}

FaultInjection faultInjectionFromEnvironment() { return parseFaultInjection(std::getenv("RADIOSITY_FAULT_INJECT")); }

Submission createSubmission(const Context& ctx) {
  Submission s;
  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = ctx.queueFamily;
  VkCommandPool pool = VK_NULL_HANDLE;
  VK_CREATE(vkCreateCommandPool(ctx.device, &pci, nullptr, &pool));
  s.pool = {ctx.device, pool};
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = s.pool;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VK_CHECK(vkAllocateCommandBuffers(ctx.device, &ai, &s.cmd));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  VK_CREATE(vkCreateFence(ctx.device, &fi, nullptr, &fence));
  s.fence = {ctx.device, fence};
  return s;
}

void begin(const Context&, Submission& s) {
  VK_CHECK(vkResetCommandBuffer(s.cmd, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(s.cmd, &bi));
}

void submitAndWait(const Context& ctx, Submission& s) {
  VK_CHECK(vkEndCommandBuffer(s.cmd));
  const FaultInjection& f = s.fault;
  if (f.afterSubmissions >= 0 && s.submitted >= uint64_t(f.afterSubmissions))  // recorded, never submitted
    throw DeviceError(std::string("vkQueueSubmit failed with ") + resultName(f.result) + ": " +
                          (f.result == VK_ERROR_DEVICE_LOST ? "device lost" : "out of device memory") +
                          " (injected by RADIOSITY_FAULT_INJECT=" + f.spec + ")",
                      f.result);
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &s.cmd;
  VK_CHECK(vkResetFences(ctx.device, 1, s.fence.ptr()));
  {
    // Vulkan wants a queue's use externally synchronized: the solver's row worker
    // (solver/solve/rows_in_flight.h) and the snapshots' camera view submit from two threads.
    static std::mutex queueMutex;
    std::lock_guard<std::mutex> lock(queueMutex);
    VK_CHECK(vkQueueSubmit(ctx.queue, 1, &si, s.fence));
  }
  ++s.submitted;
  VK_CHECK(vkWaitForFences(ctx.device, 1, s.fence.ptr(), VK_TRUE, UINT64_MAX));
}

Timestamps createTimestamps(const Context& ctx, uint32_t count) {
  Timestamps t;
  t.count = count;
  t.period = ctx.props.limits.timestampPeriod;
  t.enabled = ctx.timestamps;
  if (!t.enabled) return t;
  VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
  qi.queryCount = count;
  VkQueryPool pool = VK_NULL_HANDLE;
  VK_CREATE(vkCreateQueryPool(ctx.device, &qi, nullptr, &pool));
  t.pool = {ctx.device, pool};
  return t;
}

void reset(VkCommandBuffer cmd, const Timestamps& t) {
  if (t.enabled) vkCmdResetQueryPool(cmd, t.pool, 0, t.count);
}

void write(VkCommandBuffer cmd, const Timestamps& t, uint32_t index, VkPipelineStageFlagBits stage) {
  if (t.enabled) vkCmdWriteTimestamp(cmd, stage, t.pool, index);
}

std::vector<double> intervals(const Context& ctx, const Timestamps& t) {
  std::vector<double> out(t.count > 0 ? t.count - 1 : 0, 0.0);
  if (!t.enabled || t.count < 2) return out;
  std::vector<uint64_t> ticks(t.count);
  VK_CHECK(vkGetQueryPoolResults(ctx.device, t.pool, 0, t.count, ticks.size() * sizeof(uint64_t), ticks.data(),
                                 sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  for (uint32_t i = 0; i + 1 < t.count; ++i) out[i] = double(ticks[i + 1] - ticks[i]) * t.period * 1e-9;
  return out;
}

void barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags srcAccess, VkPipelineStageFlags dst,
             VkAccessFlags dstAccess) {
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = srcAccess;
  mb.dstAccessMask = dstAccess;
  vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &mb, 0, nullptr, 0, nullptr);
}

}  // namespace rad::vk

namespace rad::vk {

Buffer uploadBuffer(const Context& ctx, const void* data, VkDeviceSize bytes, VkBufferUsageFlags usage) {
  bytes = std::max<VkDeviceSize>(bytes, 16);
  Buffer staging = createBuffer(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, Memory::Upload);
  std::memcpy(staging.mapped, data, bytes);
  Buffer dst = createBuffer(ctx, bytes, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, Memory::Device);
  Submission s = createSubmission(ctx);
  begin(ctx, s);
  VkBufferCopy region{0, 0, bytes};
  vkCmdCopyBuffer(s.cmd, staging.buffer, dst.buffer, 1, &region);
  barrier(s.cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
          VK_ACCESS_MEMORY_READ_BIT);
  submitAndWait(ctx, s);
  return dst;
}

void initLayout(VkCommandBuffer cmd, const Image& img, VkImageAspectFlags aspect, VkImageLayout layout) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = 0;
  b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  b.newLayout = layout;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = img.image;
  b.subresourceRange = {aspect, 0, 1, 0, img.layers};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &b);
}

void copyImageToBuffer(VkCommandBuffer cmd, const Image& img, uint32_t layers, const Buffer& dst) {
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, layers};
  region.imageExtent = {img.width, img.height, 1};
  vkCmdCopyImageToBuffer(cmd, img.image, VK_IMAGE_LAYOUT_GENERAL, dst.buffer, 1, &region);
  barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
          VK_ACCESS_HOST_READ_BIT);
}

}  // namespace rad::vk

namespace rad::vk {

Unique<VkPipeline> createGraphicsPipeline(const Context& ctx, VkPipelineLayout layout, const GraphicsPipelineDesc& d) {
  Unique<VkShaderModule> vert = createShaderModule(ctx, d.vertCode, d.vertBytes);
  Unique<VkShaderModule> frag = createShaderModule(ctx, d.fragCode, d.fragBytes);
  VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                               {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = vert;
  stages[0].pName = "main";
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = frag;
  stages[1].pName = "main";
  VkVertexInputBindingDescription binding{0, d.stride, VK_VERTEX_INPUT_RATE_VERTEX};
  VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vi.vertexBindingDescriptionCount = 1;
  vi.pVertexBindingDescriptions = &binding;
  vi.vertexAttributeDescriptionCount = uint32_t(d.attributes.size());
  vi.pVertexAttributeDescriptions = d.attributes.data();
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1;
  vp.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  ds.depthTestEnable = VK_TRUE;
  ds.depthWriteEnable = VK_TRUE;
  ds.depthCompareOp = d.depthCompare;
  VkPipelineColorBlendAttachmentState att{};
  att.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                       VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = 1;
  cb.pAttachments = &att;
  VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dy.dynamicStateCount = 2;
  dy.pDynamicStates = dyn;
  VkPipelineRenderingCreateInfo ri{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
  ri.colorAttachmentCount = 1;
  ri.pColorAttachmentFormats = &d.colorFormat;
  ri.depthAttachmentFormat = d.depthFormat;
  VkGraphicsPipelineCreateInfo ci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &ri};
  ci.stageCount = 2;
  ci.pStages = stages;
  ci.pVertexInputState = &vi;
  ci.pInputAssemblyState = &ia;
  ci.pViewportState = &vp;
  ci.pRasterizationState = &rs;
  ci.pMultisampleState = &ms;
  ci.pDepthStencilState = &ds;
  ci.pColorBlendState = &cb;
  ci.pDynamicState = &dy;
  ci.layout = layout;
  VkPipeline p = VK_NULL_HANDLE;
  VK_CREATE(vkCreateGraphicsPipelines(ctx.device, ctx.pipelineCache, 1, &ci, nullptr, &p));
  return {ctx.device, p};
}

}  // namespace rad::vk
