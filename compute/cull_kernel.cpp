#include "cull_kernel.h"

#include <algorithm>

#include <glm/common.hpp>

#include "cull_clusters_comp.spv.h"
#include "base/error.h"
#include "vk_check.h"

namespace rad::vk {

std::vector<gpu::CullCluster> makeClusters(std::span<const glm::vec3> positions, std::span<const uint32_t> group,
                                           uint32_t maxTriangles) {
  if (positions.size() != 3 * group.size()) throw RuntimeError("makeClusters: 3 positions per triangle expected");
  maxTriangles = std::max(maxTriangles, 1u);
  std::vector<gpu::CullCluster> out;
  for (size_t t = 0; t < group.size();) {
    size_t end = t + 1;
    while (end < group.size() && end - t < maxTriangles && group[end] == group[t]) ++end;
    glm::vec3 lo = positions[3 * t], hi = lo;
    for (size_t v = 3 * t; v < 3 * end; ++v) {
      lo = glm::min(lo, positions[v]);
      hi = glm::max(hi, positions[v]);
    }
    gpu::CullCluster c{};
    c.boxMin = glm::vec4(lo, 0.0f);
    c.boxMax = glm::vec4(hi, 0.0f);
    c.firstVertex = uint32_t(3 * t);
    c.vertexCount = uint32_t(3 * (end - t));
    out.push_back(c);
    t = end;
  }
  return out;
}

ClusterCuller::ClusterCuller(const Context& ctx, const std::vector<std::vector<gpu::CullCluster>>& lists,
                             uint32_t maxViews, const Buffer& views)
    : ctx_(ctx), maxViews_(maxViews) {
  if (!ctx.indirectCulling)
    throw RuntimeError("cluster culling needs multiDrawIndirect, drawIndirectFirstInstance and drawIndirectCount, "
                       "which " + ctx.deviceName + " does not offer");
  if (lists.empty() || maxViews == 0) throw RuntimeError("cluster culling: no cluster lists or no views");
  std::vector<gpu::CullCluster> all;
  uint64_t commands = 0;
  for (const auto& l : lists) {
    if (l.size() > ctx.props.limits.maxDrawIndirectCount)
      throw RuntimeError("cluster culling: " + std::to_string(l.size()) + " clusters exceed the device's " +
                         std::to_string(ctx.props.limits.maxDrawIndirectCount) + " draws per indirect call");
    List d;
    d.first = uint32_t(all.size());
    d.count = uint32_t(l.size());
    d.commandBase = commands;
    lists_.push_back(d);
    all.insert(all.end(), l.begin(), l.end());
    commands += uint64_t(maxViews) * l.size();
  }
  if (all.empty()) all.push_back(gpu::CullCluster{});  // buffers may not be empty; never read
  clusters_ = uploadBuffer(ctx, all.data(), all.size() * sizeof(gpu::CullCluster), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  commands_ = createBuffer(ctx, std::max<uint64_t>(commands, 1) * sizeof(gpu::DrawCommand),
                           VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT, Memory::Device);
  // Per list and view its number of commands, then per list the triangle total, copied to
  // `stats_` for the host.
  const uint64_t L = lists_.size();
  counts_ = createBuffer(ctx, (L * maxViews + L) * sizeof(uint32_t),
                         VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT |
                             VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                         Memory::Device);
  stats_ = createBuffer(ctx, L * sizeof(uint32_t), VK_BUFFER_USAGE_TRANSFER_DST_BIT, Memory::Readback);
  set_ = createDescriptorSet(ctx,
                             {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                              VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                             VK_SHADER_STAGE_COMPUTE_BIT);
  writeBuffer(ctx, set_, 0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, views);
  writeBuffer(ctx, set_, 1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, clusters_);
  writeBuffer(ctx, set_, 2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, commands_);
  writeBuffer(ctx, set_, 3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, counts_);
  layout_ = createPipelineLayout(ctx, set_.layout, sizeof(gpu::CullPush), VK_SHADER_STAGE_COMPUTE_BIT);
  pipeline_ = createComputePipeline(ctx, layout_, k_cull_clusters_comp, sizeof(k_cull_clusters_comp));
}

ClusterCuller::~ClusterCuller() { vkDeviceWaitIdle(ctx_.device); }

void ClusterCuller::record(VkCommandBuffer cmd, uint32_t views) {
  RAD_DCHECK(views > 0 && views <= maxViews_);
  // The previous submission's draws and copy read the commands and counts.
  barrier(cmd, VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
          VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
          VK_ACCESS_TRANSFER_WRITE_BIT);
  vkCmdFillBuffer(cmd, counts_.buffer, 0, VK_WHOLE_SIZE, 0);
  barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
          VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
          VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &set_.set, 0, nullptr);
  const uint32_t L = uint32_t(lists_.size());
  for (uint32_t l = 0; l < L; ++l) {
    const List& d = lists_[l];
    if (d.count == 0) continue;  // its counts stay 0: draws nothing
    gpu::CullPush p{d.first, d.count, uint32_t(d.commandBase), l * maxViews_, L * maxViews_ + l, 0, 0, 0};
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(p), &p);
    vkCmdDispatch(cmd, views, 1, 1);
  }
  barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
          VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
          VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT);
  VkBufferCopy copy{uint64_t(L) * maxViews_ * sizeof(uint32_t), 0, L * sizeof(uint32_t)};
  vkCmdCopyBuffer(cmd, counts_.buffer, stats_.buffer, 1, &copy);
  barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
          VK_ACCESS_HOST_READ_BIT);
}

void ClusterCuller::draw(VkCommandBuffer cmd, size_t list, uint32_t view) const {
  const List& d = lists_[list];
  if (d.count == 0) return;
  vkCmdDrawIndirectCount(cmd, commands_.buffer, (d.commandBase + uint64_t(view) * d.count) * sizeof(gpu::DrawCommand),
                         counts_.buffer, (uint64_t(list) * maxViews_ + view) * sizeof(uint32_t), d.count,
                         sizeof(gpu::DrawCommand));
}

uint64_t ClusterCuller::trianglesKept(size_t list) const {
  invalidate(ctx_, stats_);
  return static_cast<const uint32_t*>(stats_.mapped)[list];
}

}  // namespace rad::vk
