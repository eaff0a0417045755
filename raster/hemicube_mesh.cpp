#include "hemicube_mesh.h"

#include <algorithm>
#include <span>
#include <vector>

#include "base/clock.h"
#include "closed_solids.h"
#include "formfactor/hemicube_layout.h"
#include "skirts.h"

namespace rad {

namespace {

// Clusters cut at `group` changes, of clusterTriangles triangles or, where that would make more
// than `fit` of them, the fewest doublings more; false when even one per group is too many.
// With solids, whose cones cut runs more often, and failing that without them (no back-face
// culling rather than no culling at all).
bool clustersFitting(std::span<const glm::vec3> pos, std::span<const uint32_t> group, uint32_t clusterTriangles,
                     uint64_t fit, std::vector<gpu::CullCluster>& out, const vk::ClusterSolids* solids = nullptr) {
  for (const vk::ClusterSolids* s : {solids, static_cast<const vk::ClusterSolids*>(nullptr)}) {
    for (uint64_t per = clusterTriangles; per <= 2 * group.size() + clusterTriangles; per *= 2) {
      out = vk::makeClusters(pos, group, uint32_t(std::min<uint64_t>(per, 1u << 30)), s);
      if (out.size() <= fit) return true;
    }
    if (!s) break;
  }
  return false;  // more surfaces than draws fit
}

}  // namespace

ItemPipelines createItemPipelines(const vk::Context& ctx, VkPipelineLayout layout, const ItemShaders& sh,
                                  uint32_t viewports) {
  vk::GraphicsPipelineDesc d;
  d.vertCode = sh.tri;
  d.vertBytes = sh.triBytes;
  d.fragCode = sh.frag;
  d.fragBytes = sh.fragBytes;
  d.attributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32_UINT, 12}};
  d.stride = sizeof(HemicubeMesh::Vertex);
  d.viewports = viewports;
  d.colorFormat = VK_FORMAT_R32_UINT;
  ItemPipelines p;
  p.triangles = vk::createGraphicsPipeline(ctx, layout, d);
  d.vertCode = sh.skirt;
  d.vertBytes = sh.skirtBytes;
  d.attributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                  {1, 0, VK_FORMAT_R32_UINT, 12},
                  {2, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 16},
                  {3, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 32}};
  d.stride = sizeof(HemicubeMesh::SkirtVertex);
  p.skirts = vk::createGraphicsPipeline(ctx, layout, d);
  return p;
}

void beginItemRendering(VkCommandBuffer cmd, const vk::Image& items, const vk::Image& depth, uint32_t R,
                        uint32_t layers) {
  VkRenderingAttachmentInfo color{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  color.imageView = items.view;
  color.imageLayout = VK_IMAGE_LAYOUT_GENERAL;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  color.clearValue.color.uint32[0] = RAD_NO_ELEMENT;
  VkRenderingAttachmentInfo da{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  da.imageView = depth.view;
  da.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
  da.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  da.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  da.clearValue.depthStencil.depth = 0.0f;  // reverse-Z: 0 is infinitely far
  VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
  ri.renderArea = {{0, 0}, {R, R}};
  ri.layerCount = layers;
  ri.colorAttachmentCount = 1;
  ri.pColorAttachments = &color;
  ri.pDepthAttachment = &da;
  vkCmdBeginRendering(cmd, &ri);
}

HemicubeMesh::HemicubeMesh(const vk::Context& ctx, const Geometry& geo, const HemicubeMeshOptions& opt,
                           uint32_t maxViews, const vk::Buffer& views) {
  std::vector<Vertex> verts;
  verts.reserve(geo.triangleCount() * 3);
  for (size_t t = 0; t < geo.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3& p = geo.vertices[geo.triangles[3 * t + k]];
      verts.push_back({float(p.x), float(p.y), float(p.z), geo.triangleElement[t]});
    }
  vertexCount_ = uint32_t(verts.size());
  vertices_ = vk::uploadBuffer(ctx, verts.data(), verts.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  std::vector<SkirtVertex> skirtVerts;
  if (opt.skirtWidth > 0)
    for (const Skirt& q : hemicubeSkirts(geo, opt.skirtWidth))
      for (int k : {0, 1, 2, 0, 2, 3})
        skirtVerts.push_back({float(q.corner[k].x), float(q.corner[k].y), float(q.corner[k].z), q.element,
                              glm::vec4(q.front), glm::vec4(q.side)});
  skirtVertexCount_ = uint32_t(skirtVerts.size());
  if (skirtVertexCount_)
    skirtVertices_ = vk::uploadBuffer(ctx, skirtVerts.data(), skirtVerts.size() * sizeof(SkirtVertex),
                                      VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  if (!opt.cull || !ctx.indirectCulling) return;

  const double t0 = now();
  // Two lists, the triangles and the skirts, each cut into clusters at surface boundaries (a
  // cluster spanning a floor and a wall would have a box that most faces see), 16 bytes of
  // draw command per view and cluster.
  const uint64_t fit = std::min<uint64_t>(ctx.props.limits.maxDrawIndirectCount,
                                          opt.cullCommandBytes / (uint64_t(maxViews) * sizeof(gpu::DrawCommand)));
  std::vector<std::vector<gpu::CullCluster>> lists(2);
  std::vector<glm::vec3> pos;
  std::vector<uint32_t> group;
  pos.reserve(verts.size());
  for (const Vertex& v : verts) pos.push_back({v.x, v.y, v.z});
  for (size_t t = 0; t < geo.triangleCount(); ++t) group.push_back(geo.elements[geo.triangleElement[t]].surface);
  // Skirts stay out of it: they hang under surfaces and are no solid's faces.
  const vk::ClusterSolids solids = opt.backfaceCull ? closedSolids(pos, group) : vk::ClusterSolids{};
  bool fits = clustersFitting(pos, group, opt.clusterTriangles, fit, lists[kTriangleList],
                              opt.backfaceCull ? &solids : nullptr);
  pos.clear();
  group.clear();
  for (size_t i = 0; i < skirtVerts.size(); ++i) {
    pos.push_back({skirtVerts[i].x, skirtVerts[i].y, skirtVerts[i].z});
    if (i % 3 == 0) group.push_back(geo.elements[skirtVerts[i].element].surface);
  }
  fits = fits && clustersFitting(pos, group, opt.clusterTriangles, fit, lists[kSkirtList]);
  if (fits) culler_ = std::make_unique<vk::ClusterCuller>(ctx, lists, maxViews, views);
  cullSetup_ = now() - t0;  // host: clusters, their upload, the pipeline
}

void HemicubeMesh::cull(VkCommandBuffer cmd, uint32_t views) const {
  if (culler_) culler_->record(cmd, views);
}

void HemicubeMesh::drawList(VkCommandBuffer cmd, VkPipeline pipeline, const vk::Buffer& vertices,
                            uint32_t vertexCount, size_t list, uint32_t views) const {
  const VkDeviceSize offset = 0;
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
  vkCmdBindVertexBuffers(cmd, 0, 1, vertices.buffer.ptr(), &offset);
  if (culler_)
    for (uint32_t v = 0; v < views; ++v) culler_->draw(cmd, list, v);
  else
    vkCmdDraw(cmd, vertexCount, views, 0, 0);
}

void HemicubeMesh::draw(VkCommandBuffer cmd, VkPipeline triangles, VkPipeline skirts, uint32_t views) const {
  if (skirtVertexCount_) drawList(cmd, skirts, skirtVertices_, skirtVertexCount_, kSkirtList, views);
  drawList(cmd, triangles, vertices_, vertexCount_, kTriangleList, views);
}

void HemicubeMesh::drawGroups(VkCommandBuffer cmd, VkPipeline pipeline, const vk::Buffer& vertices,
                              uint32_t vertexCount, size_t list, std::span<const ViewGroup> groups) const {
  const VkDeviceSize offset = 0;
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
  vkCmdBindVertexBuffers(cmd, 0, 1, vertices.buffer.ptr(), &offset);
  for (const ViewGroup& g : groups) {
    if (g.views.empty()) continue;
    vkCmdSetViewport(cmd, 0, 1, &g.viewport);
    vkCmdSetScissor(cmd, 0, 1, &g.scissor);
    for (uint32_t v : g.views)
      if (culler_)
        culler_->draw(cmd, list, v);
      else
        vkCmdDraw(cmd, vertexCount, 1, 0, v);
  }
}

void HemicubeMesh::draw(VkCommandBuffer cmd, VkPipeline triangles, VkPipeline skirts,
                        std::span<const ViewGroup> groups) const {
  if (skirtVertexCount_) drawGroups(cmd, skirts, skirtVertices_, skirtVertexCount_, kSkirtList, groups);
  drawGroups(cmd, triangles, vertices_, vertexCount_, kTriangleList, groups);
}

uint64_t HemicubeMesh::trianglesDrawn(uint32_t views) const {
  return culler_ ? culler_->trianglesKept(kTriangleList) + culler_->trianglesKept(kSkirtList)
                 : uint64_t(views) * trianglesPerView();
}

uint64_t HemicubeMesh::drawCommands(uint32_t views) const {
  if (culler_) return culler_->commandsWritten(kTriangleList) + culler_->commandsWritten(kSkirtList);
  return uint64_t(views) * (skirtVertexCount_ ? 2 : 1);
}

size_t HemicubeMesh::deviceBytes() const {
  return vertices_.size + skirtVertices_.size + (culler_ ? culler_->deviceBytes() : 0);
}

}  // namespace rad
