#include "cull_kernel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "cull_clusters_comp.spv.h"
#include "cull_clusters_serial_comp.spv.h"
#include "base/error.h"
#include "vk_check.h"

namespace rad::vk {

namespace {

using glm::dvec3;

dvec3 triangleNormal(std::span<const glm::vec3> p, size_t t) {  // twice the area times the unit normal
  const dvec3 a(p[3 * t]), b(p[3 * t + 1]), c(p[3 * t + 2]);
  return glm::cross(b - a, c - a);
}

// A sliver (twice its area under 2^-8 of its longest edge squared) is rasterized with a
// facing that float rounding may flip; a zero-area triangle has no plane.
bool sliver(std::span<const glm::vec3> p, size_t t) {
  const dvec3 a(p[3 * t]), b(p[3 * t + 1]), c(p[3 * t + 2]);
  const double e2 = std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b), glm::dot(a - c, a - c)});
  return !(glm::length(triangleNormal(p, t)) > e2 / 256.0);
}

// Per vertex id of a solid's triangle, the triangles that use it (compressed rows), and a
// scratch stamp per triangle for gathering a cluster's one-ring.
struct VertexTriangles {
  std::vector<uint32_t> first, triangles, stamp;
  explicit VertexTriangles(const ClusterSolids& s) : stamp(s.solid.size(), ~0u) {
    auto inSolid = [&](size_t v) { return s.solid[v / 3] != ClusterSolids::kNoSolid; };
    uint32_t ids = 0;
    for (size_t v = 0; v < s.vertex.size(); ++v)
      if (inSolid(v)) ids = std::max(ids, s.vertex[v] + 1);
    first.assign(size_t(ids) + 1, 0);
    for (size_t v = 0; v < s.vertex.size(); ++v)
      if (inSolid(v)) ++first[s.vertex[v] + 1];
    for (size_t i = 1; i < first.size(); ++i) first[i] += first[i - 1];
    triangles.resize(first.back());
    std::vector<uint32_t> at(first.begin(), first.end() - 1);
    for (size_t v = 0; v < s.vertex.size(); ++v)
      if (inSolid(v)) triangles[at[s.vertex[v]]++] = uint32_t(v / 3);
  }
};

// The normal cone of triangles [t, end) of one solid and of those sharing a vertex with them:
// an axis, a half-angle (cos rounded down, sin up), the least plane offset n.(v - apex) rounded
// down and the farthest vertex from the apex rounded up; none where a triangle is a sliver or
// the cone opens wider than about 75 degrees.
void setCone(std::span<const glm::vec3> p, size_t t, size_t end, const ClusterSolids& solids,
             VertexTriangles& around, gpu::CullCluster& c) {
  std::vector<uint32_t> tris;
  for (size_t v = 3 * t; v < 3 * end; ++v) {
    const uint32_t id = solids.vertex[v];
    for (uint32_t k = around.first[id]; k < around.first[id + 1]; ++k) {
      const uint32_t n = around.triangles[k];
      if (around.stamp[n] != t) tris.push_back(n);
      around.stamp[n] = uint32_t(t);
    }
  }
  dvec3 sum(0.0);
  for (uint32_t i : tris) {
    if (sliver(p, i)) return;
    sum += glm::normalize(triangleNormal(p, i));
  }
  if (!(glm::length(sum) > 0.0)) return;
  const glm::vec3 axisF(glm::normalize(sum));
  const dvec3 axis = glm::normalize(dvec3(axisF));
  const glm::vec3 apexF = 0.5f * (glm::vec3(c.boxMin) + glm::vec3(c.boxMax));
  const dvec3 apex(apexF);
  double cosA = 1.0, offset = std::numeric_limits<double>::max(), radius = 0.0;
  for (uint32_t i : tris) {
    const dvec3 n = glm::normalize(triangleNormal(p, i));
    cosA = std::min(cosA, glm::dot(axis, n));
    for (size_t v = 3 * size_t(i); v < 3 * size_t(i) + 3; ++v) {
      offset = std::min(offset, glm::dot(n, dvec3(p[v]) - apex));
      radius = std::max(radius, glm::length(dvec3(p[v]) - apex));
    }
  }
  cosA -= 1e-6;  // the axis and normals went through float
  if (cosA < 0.25) return;
  const float down = -std::numeric_limits<float>::infinity(), up = std::numeric_limits<float>::infinity();
  const uint32_t s = solids.solid[t];
  c.boxMin.w = std::nextafter(float(offset), down);
  c.boxMax.w = std::nextafter(float(radius), up);
  c.cone = glm::vec4(axisF, std::nextafter(float(cosA), down));
  c.apex = glm::vec4(apexF, std::nextafter(float(std::sqrt(1.0 - cosA * cosA) + 1e-6), up));
  c.solidMin = glm::vec4(solids.boxMin[s], 0.0f);
  c.solidMax = glm::vec4(solids.boxMax[s], 0.0f);
}

// The normal cone of triangles [t, end) alone and their planes' offsets from the box's centre
// (CullCluster::planes): none where one is a sliver or the cone is wider than about 75 degrees.
void setPlanes(std::span<const glm::vec3> p, size_t t, size_t end, gpu::CullCluster& c) {
  c.planes.w = float(CULL_NO_CONE);
  dvec3 sum(0.0);
  for (size_t i = t; i < end; ++i) {
    if (sliver(p, i)) return;
    sum += glm::normalize(triangleNormal(p, i));
  }
  if (!(glm::length(sum) > 0.0)) return;
  const glm::vec3 axisF(glm::normalize(sum));
  const dvec3 axis = glm::normalize(dvec3(axisF));
  const dvec3 centre(0.5f * (glm::vec3(c.boxMin) + glm::vec3(c.boxMax)));  // as the kernel computes it
  double cosA = 1.0, lo = std::numeric_limits<double>::max(), hi = -lo, radius = 0.0;
  for (size_t i = t; i < end; ++i) {
    const dvec3 n = glm::normalize(triangleNormal(p, i));
    cosA = std::min(cosA, glm::dot(axis, n));
    for (size_t v = 3 * i; v < 3 * i + 3; ++v) {
      lo = std::min(lo, glm::dot(n, dvec3(p[v]) - centre));
      hi = std::max(hi, glm::dot(n, dvec3(p[v]) - centre));
      radius = std::max(radius, glm::length(dvec3(p[v]) - centre));
    }
  }
  cosA -= 1e-6;  // the axis and normals went through float
  if (cosA < 0.25) return;
  const float down = -std::numeric_limits<float>::infinity(), up = std::numeric_limits<float>::infinity();
  c.planes = glm::vec4(axisF, std::nextafter(float(cosA), down));
  c.planeSpan = glm::vec4(std::nextafter(float(lo), down), std::nextafter(float(hi), up),
                          std::nextafter(float(std::sqrt(1.0 - cosA * cosA) + 1e-6), up), std::nextafter(float(radius), up));
}

// Where a run that started at triangle `first` must end before triangle `t`.
bool cutBefore(std::span<const glm::vec3> p, std::span<const uint32_t> group, const ClusterSolids* solids,
               size_t first, size_t t) {
  if (group[t] != group[first]) return true;
  if (!solids) return false;
  const uint32_t s = solids->solid[first];
  if (solids->solid[t] != s) return true;
  if (s == ClusterSolids::kNoSolid) return false;
  const dvec3 a = triangleNormal(p, first), b = triangleNormal(p, t);
  return !(glm::dot(a, b) > 0.5 * glm::length(a) * glm::length(b));  // more than 60 degrees apart
}

}  // namespace

std::vector<gpu::CullCluster> makeClusters(std::span<const glm::vec3> positions, std::span<const uint32_t> group,
                                           uint32_t maxTriangles, const ClusterSolids* solids) {
  if (positions.size() != 3 * group.size()) throw RuntimeError("makeClusters: 3 positions per triangle expected");
  if (solids && (solids->solid.size() != group.size() || solids->vertex.size() != positions.size()))
    throw RuntimeError("makeClusters: one solid per triangle and one vertex id per position expected");
  maxTriangles = std::max(maxTriangles, 1u);
  std::optional<VertexTriangles> around;
  if (solids) around.emplace(*solids);
  std::vector<gpu::CullCluster> out;
  for (size_t t = 0; t < group.size();) {
    size_t end = t + 1;
    while (end < group.size() && end - t < maxTriangles && !cutBefore(positions, group, solids, t, end)) ++end;
    glm::vec3 lo = positions[3 * t], hi = lo;
    for (size_t v = 3 * t; v < 3 * end; ++v) {
      lo = glm::min(lo, positions[v]);
      hi = glm::max(hi, positions[v]);
    }
    gpu::CullCluster c{};
    c.boxMin = glm::vec4(lo, 0.0f);
    c.boxMax = glm::vec4(hi, 0.0f);
    c.cone.w = float(CULL_NO_CONE);
    c.firstVertex = uint32_t(3 * t);
    c.vertexCount = uint32_t(3 * (end - t));
    if (solids && solids->solid[t] != ClusterSolids::kNoSolid) setCone(positions, t, end, *solids, *around, c);
    setPlanes(positions, t, end, c);
    out.push_back(c);
    t = end;
  }
  return out;
}

ClusterCuller::ClusterCuller(const Context& ctx, const std::vector<std::vector<gpu::CullCluster>>& lists,
                             uint32_t maxViews, const Buffer& views, const std::vector<bool>& indexed, Kernel kernel,
                             const Buffer* occluders, uint32_t occluderViews)
    : ctx_(ctx), maxViews_(maxViews), occluderViews_(occluders ? occluderViews : 0) {
  if (!ctx.indirectCulling)
    throw RuntimeError("cluster culling needs multiDrawIndirect, drawIndirectFirstInstance and drawIndirectCount, "
                       "which " + ctx.deviceName + " does not offer");
  if (lists.empty() || maxViews == 0) throw RuntimeError("cluster culling: no cluster lists or no views");
  std::vector<gpu::CullCluster> all;
  uint64_t words = 0;
  for (size_t i = 0; i < lists.size(); ++i) {
    const std::vector<gpu::CullCluster>& l = lists[i];
    if (l.size() > ctx.props.limits.maxDrawIndirectCount)
      throw RuntimeError("cluster culling: " + std::to_string(l.size()) + " clusters exceed the device's " +
                         std::to_string(ctx.props.limits.maxDrawIndirectCount) + " draws per indirect call");
    // The kernel merges kept neighbours into one draw: they must be consecutive vertices.
    for (size_t k = 1; k < l.size(); ++k)
      if (l[k].firstVertex != l[k - 1].firstVertex + l[k - 1].vertexCount)
        throw RuntimeError("cluster culling: cluster " + std::to_string(k) + " does not follow its predecessor");
    List d;
    d.first = uint32_t(all.size());
    d.count = uint32_t(l.size());
    d.commandBase = words;
    d.words = i < indexed.size() && indexed[i] ? 5 : 4;
    lists_.push_back(d);
    all.insert(all.end(), l.begin(), l.end());
    words += uint64_t(maxViews) * l.size() * d.words;
  }
  if (all.empty()) all.push_back(gpu::CullCluster{});  // buffers may not be empty; never read
  clusters_ = uploadBuffer(ctx, all.data(), all.size() * sizeof(gpu::CullCluster), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  if (words >= (uint64_t(1) << 32)) throw RuntimeError("cluster culling: more than 2^32 words of draw commands");
  // TRANSFER_SRC: commandWords() copies them out (tests).
  commands_ = createBuffer(ctx, std::max<uint64_t>(words, 1) * sizeof(uint32_t),
                           VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT |
                               VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                           Memory::Device);
  // Per list and view its number of commands, then per list the triangle total, the command
  // total and the occluded clusters, copied to `stats_` for the host.
  const uint64_t L = lists_.size();
  counts_ = createBuffer(ctx, (L * maxViews + 3 * L) * sizeof(uint32_t),
                         VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT |
                             VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                         Memory::Device);
  stats_ = createBuffer(ctx, 3 * L * sizeof(uint32_t), VK_BUFFER_USAGE_TRANSFER_DST_BIT, Memory::Readback);
  if (!occluderViews_)
    noOccluders_ = createBuffer(ctx, sizeof(gpu::CullOccluderSet), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, Memory::Device);
  set_ = createDescriptorSet(ctx, std::vector<VkDescriptorType>(5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER),
                             VK_SHADER_STAGE_COMPUTE_BIT);
  writeBuffer(ctx, set_, 0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, views);
  writeBuffer(ctx, set_, 1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, clusters_);
  writeBuffer(ctx, set_, 2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, commands_);
  writeBuffer(ctx, set_, 3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, counts_);
  writeBuffer(ctx, set_, 4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, occluderViews_ ? *occluders : noOccluders_);
  layout_ = createPipelineLayout(ctx, set_.layout, sizeof(gpu::CullPush), VK_SHADER_STAGE_COMPUTE_BIT);
  perInvocation_ = kernel == Kernel::InvocationPerView ||
                   (kernel == Kernel::Auto && ctx.props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU);
  pipeline_ = perInvocation_ ? createComputePipeline(ctx, layout_, k_cull_clusters_serial_comp,
                                                     sizeof(k_cull_clusters_serial_comp))
                             : createComputePipeline(ctx, layout_, k_cull_clusters_comp, sizeof(k_cull_clusters_comp));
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
    const uint32_t stats = L * maxViews_;  // triangles at stats + l, commands at + L, occluded at + 2L
    gpu::CullPush p{d.first,  d.count,        uint32_t(d.commandBase), l * maxViews_,  stats + l, 0,
                    stats + L + l, d.words, views,                   occluderViews_, stats + 2 * L + l};
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(p), &p);
    vkCmdDispatch(cmd, perInvocation_ ? (views + CULL_SERIAL_GROUP - 1) / CULL_SERIAL_GROUP : views, 1, 1);
  }
  barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
          VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
          VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT);
  VkBufferCopy copy{uint64_t(L) * maxViews_ * sizeof(uint32_t), 0, 3 * L * sizeof(uint32_t)};
  vkCmdCopyBuffer(cmd, counts_.buffer, stats_.buffer, 1, &copy);
  barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
          VK_ACCESS_HOST_READ_BIT);
}

void ClusterCuller::draw(VkCommandBuffer cmd, size_t list, uint32_t view) const {
  const List& d = lists_[list];
  if (d.count == 0) return;
  const VkDeviceSize at = (d.commandBase + uint64_t(view) * d.count * d.words) * sizeof(uint32_t);
  const VkDeviceSize countAt = (uint64_t(list) * maxViews_ + view) * sizeof(uint32_t);
  if (d.words == 5)
    vkCmdDrawIndexedIndirectCount(cmd, commands_.buffer, at, counts_.buffer, countAt, d.count, 5 * sizeof(uint32_t));
  else
    vkCmdDrawIndirectCount(cmd, commands_.buffer, at, counts_.buffer, countAt, d.count, sizeof(gpu::DrawCommand));
}

uint64_t ClusterCuller::trianglesKept(size_t list) const {
  invalidate(ctx_, stats_);
  return static_cast<const uint32_t*>(stats_.mapped)[list];
}

std::vector<uint32_t> ClusterCuller::commandWords(size_t list, uint32_t view) const {
  const List& d = lists_[list];
  const VkDeviceSize words = uint64_t(d.count) * d.words;
  Buffer out = createBuffer(ctx_, (1 + std::max<VkDeviceSize>(words, 1)) * sizeof(uint32_t),
                            VK_BUFFER_USAGE_TRANSFER_DST_BIT, Memory::Readback);
  Submission s = createSubmission(ctx_);
  begin(ctx_, s);
  const VkBufferCopy count{(uint64_t(list) * maxViews_ + view) * sizeof(uint32_t), 0, sizeof(uint32_t)};
  vkCmdCopyBuffer(s.cmd, counts_.buffer, out.buffer, 1, &count);
  if (words) {
    const VkBufferCopy cmds{(d.commandBase + uint64_t(view) * words) * sizeof(uint32_t), sizeof(uint32_t),
                            words * sizeof(uint32_t)};
    vkCmdCopyBuffer(s.cmd, commands_.buffer, out.buffer, 1, &cmds);
  }
  barrier(s.cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
          VK_ACCESS_HOST_READ_BIT);
  submitAndWait(ctx_, s);
  invalidate(ctx_, out);
  const auto* w = static_cast<const uint32_t*>(out.mapped);
  return std::vector<uint32_t>(w + 1, w + 1 + size_t(w[0]) * d.words);
}

uint64_t ClusterCuller::commandsWritten(size_t list) const {
  invalidate(ctx_, stats_);
  return static_cast<const uint32_t*>(stats_.mapped)[lists_.size() + list];
}

uint64_t ClusterCuller::clustersOccluded(size_t list) const {
  invalidate(ctx_, stats_);
  return static_cast<const uint32_t*>(stats_.mapped)[2 * lists_.size() + list];
}

}  // namespace rad::vk
