#include "hemicube_mesh.h"

#include <algorithm>
#include <span>
#include <unordered_map>
#include <vector>

#include "base/clock.h"
#include "closed_solids.h"
#include "formfactor/hemicube_layout.h"
#include "patch_draw.h"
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

// The triangle list as indexed vertices: the triangles in the same order with the same corner
// order and positions, but sharing vertices, so the draw module shades a grid vertex once for
// its neighbours, not once per corner. The element id is flat, taken from a triangle's first
// (provoking) vertex, so a first corner is a vertex of that element's own; the other corners
// take any vertex at their grid point. A quad element's two triangles share their first
// corner, and a grid's elements have different ones: about one vertex per element. A patch
// draw's triangles (whose vertices carry the patch's frame) take their own at every corner.
void indexTriangles(const Geometry& geo, const DrawTriangles& list, std::vector<HemicubeMesh::Vertex>& verts,
                    std::vector<uint32_t>& indices) {
  constexpr uint32_t kNone = ~0u;
  std::vector<uint32_t> any(geo.vertices.size(), kNone);  // per grid point: a vertex there
  std::vector<bool> claimed;  // per vertex: some triangle's first corner (its element id counts)
  std::unordered_map<uint64_t, uint32_t> provoking;  // (grid point, element) -> vertex
  verts.clear();
  indices.clear();
  indices.reserve(list.corners.size());
  auto add = [&](uint32_t gv, uint32_t element, bool first) {
    const glm::dvec3& p = geo.vertices[gv];
    verts.push_back({float(p.x), float(p.y), float(p.z), element});
    claimed.push_back(first);
    if (any[gv] == kNone) any[gv] = uint32_t(verts.size() - 1);
    return uint32_t(verts.size() - 1);
  };
  auto own = [&](uint32_t gv, uint32_t e) {  // a vertex at gv whose id is e
    auto [it, inserted] = provoking.try_emplace((uint64_t(gv) << 32) | e, kNone);
    if (inserted) {
      const uint32_t v = any[gv];
      if (v != kNone && (!claimed[v] || verts[v].element == e)) {  // unclaimed: no one reads its id
        verts[v].element = e;
        claimed[v] = true;
        it->second = v;
      } else {
        it->second = add(gv, e, true);
      }
    }
    return it->second;
  };
  for (size_t t = 0; t < list.count(); ++t) {
    const uint32_t e = list.tag[t];
    indices.push_back(own(list.corners[3 * t], e));
    for (int k = 1; k < 3; ++k) {
      const uint32_t gv = list.corners[3 * t + k];
      indices.push_back((e & RAD_PATCH_DRAW) ? own(gv, e) : any[gv] != kNone ? any[gv] : add(gv, e, false));
    }
  }
}

}  // namespace

ItemPipelines createItemPipelines(const vk::Context& ctx, VkPipelineLayout layout, const ItemShaders& sh) {
  vk::GraphicsPipelineDesc d;
  d.vertCode = sh.tri;
  d.vertBytes = sh.triBytes;
  d.fragCode = sh.triFrag ? sh.triFrag : sh.frag;
  d.fragBytes = sh.triFrag ? sh.triFragBytes : sh.fragBytes;
  d.attributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32_UINT, 12}};
  d.stride = sizeof(HemicubeMesh::Vertex);
  d.colorFormat = VK_FORMAT_R32_UINT;
  ItemPipelines p;
  p.triangles = vk::createGraphicsPipeline(ctx, layout, d);
  d.fragCode = sh.frag;
  d.fragBytes = sh.fragBytes;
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
  const DrawTriangles list = drawTriangles(geo, opt.patchDraw);
  patchDrawCount_ = uint32_t(list.patches.size());
  if (patchDrawCount_)
    patchDraws_ = vk::uploadBuffer(ctx, list.patches.data(), list.patches.size() * sizeof(gpu::PatchDraw),
                                   VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  std::vector<Vertex> verts;
  verts.reserve(list.corners.size());
  for (size_t t = 0; t < list.count(); ++t)
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3& p = geo.vertices[list.corners[3 * t + k]];
      verts.push_back({float(p.x), float(p.y), float(p.z), list.tag[t]});
    }
  vertexCount_ = uint32_t(verts.size());
  std::vector<Vertex> shared;
  std::vector<uint32_t> indices;
  if (opt.indexed) indexTriangles(geo, list, shared, indices);
  // Devices without fullDrawIndexUint32 may take indices below 2^24 only.
  if (!shared.empty() && shared.size() - 1 <= ctx.props.limits.maxDrawIndexedIndexValue) {
    vertices_ = vk::uploadBuffer(ctx, shared.data(), shared.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    indices_ = vk::uploadBuffer(ctx, indices.data(), indices.size() * sizeof(uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  } else {
    vertices_ = vk::uploadBuffer(ctx, verts.data(), verts.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  }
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
  // draw command (20 indexed) per view and cluster.
  const uint64_t commandBytes = indexed() ? sizeof(VkDrawIndexedIndirectCommand) : sizeof(gpu::DrawCommand);
  const uint64_t fit = std::min<uint64_t>(ctx.props.limits.maxDrawIndirectCount,
                                          opt.cullCommandBytes / (uint64_t(maxViews) * commandBytes));
  std::vector<std::vector<gpu::CullCluster>> lists(2);
  std::vector<glm::vec3> pos;
  std::vector<uint32_t> group;
  pos.reserve(verts.size());
  for (const Vertex& v : verts) pos.push_back({v.x, v.y, v.z});
  group = list.surface;
  // Skirts stay out of it: they hang under surfaces and are no solid's faces.
  const vk::ClusterSolids solids = opt.backfaceCull ? closedSolids(pos, group) : vk::ClusterSolids{};
  bool fits = clustersFitting(pos, group, opt.clusterTriangles, fit, lists[kTriangleList],
                              opt.backfaceCull ? &solids : nullptr);
  if (fits && opt.occlusionCull && opt.resolution > 0) {
    // Planar to 1e-6 of the scene, as a patch drawn whole (patch_draw.h), and at least 1e-4 of
    // its diagonal squared (13 cm across in a floor of three rooms).
    occluders_ = findOccluders(pos, group, geo.boundsMin, geo.boundsMax, 1e-6 * geo.diagonal,
                               1e-4 * geo.diagonal * geo.diagonal);
    if (!occluders_.empty())
      occluderSets_ = vk::createBuffer(ctx, sizeof(gpu::CullOccluderSet) * maxViews, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                       vk::Memory::Upload);
    // A quarter pixel where a face's pixels are smallest (2 / R in the plane at distance 1):
    // Vulkan snaps vertices to at least 1/16 pixel.
    edgeSlack_ = 0.5f / float(opt.resolution);
  }
  pos.clear();
  group.clear();
  for (size_t i = 0; i < skirtVerts.size(); ++i) {
    pos.push_back({skirtVerts[i].x, skirtVerts[i].y, skirtVerts[i].z});
    if (i % 3 == 0) group.push_back(geo.elements[skirtVerts[i].element].surface);
  }
  fits = fits && clustersFitting(pos, group, opt.clusterTriangles, fit, lists[kSkirtList]);
  if (fits)
    culler_ = std::make_unique<vk::ClusterCuller>(ctx, lists, maxViews, views, std::vector<bool>{indexed(), false},
                                                  vk::ClusterCuller::Kernel::Auto,
                                                  occluders_.empty() ? nullptr : &occluderSets_, 1);
  cullSetup_ = now() - t0;  // host: clusters, their upload, the pipeline
}

void HemicubeMesh::cull(VkCommandBuffer cmd, uint32_t views) const {
  if (culler_) culler_->record(cmd, views);
}

void HemicubeMesh::placeOccluders(uint32_t v, const FaceProjection& face) {
  if (occluders_.empty() || !culler_) return;
  static_cast<gpu::CullOccluderSet*>(occluderSets_.mapped)[v] = pickOccluders(occluders_, face, edgeSlack_);
}

void HemicubeMesh::bind(VkCommandBuffer cmd, VkPipeline pipeline, size_t list) const {
  const VkDeviceSize offset = 0;
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
  vkCmdBindVertexBuffers(cmd, 0, 1, (list == kTriangleList ? vertices_ : skirtVertices_).buffer.ptr(), &offset);
  if (list == kTriangleList && indexed()) vkCmdBindIndexBuffer(cmd, indices_.buffer, 0, VK_INDEX_TYPE_UINT32);
}

void HemicubeMesh::drawViews(VkCommandBuffer cmd, size_t list, uint32_t view, uint32_t instances) const {
  if (culler_) {
    for (uint32_t v = view; v < view + instances; ++v) culler_->draw(cmd, list, v);
  } else if (list == kTriangleList && indexed()) {
    vkCmdDrawIndexed(cmd, vertexCount_, instances, 0, 0, view);
  } else {
    vkCmdDraw(cmd, list == kTriangleList ? vertexCount_ : skirtVertexCount_, instances, 0, view);
  }
}

void HemicubeMesh::draw(VkCommandBuffer cmd, VkPipeline triangles, VkPipeline skirts, uint32_t views) const {
  for (size_t list : {kSkirtList, kTriangleList}) {
    if (list == kSkirtList && !skirtVertexCount_) continue;
    bind(cmd, list == kSkirtList ? skirts : triangles, list);
    drawViews(cmd, list, 0, views);
  }
}

void HemicubeMesh::draw(VkCommandBuffer cmd, VkPipeline triangles, VkPipeline skirts,
                        std::span<const ViewGroup> groups) const {
  for (size_t list : {kSkirtList, kTriangleList}) {
    if (list == kSkirtList && !skirtVertexCount_) continue;
    bind(cmd, list == kSkirtList ? skirts : triangles, list);
    for (const ViewGroup& g : groups) {
      if (g.views.empty()) continue;
      vkCmdSetViewport(cmd, 0, 1, &g.viewport);
      vkCmdSetScissor(cmd, 0, 1, &g.scissor);
      for (uint32_t v : g.views) drawViews(cmd, list, v, 1);
    }
  }
}

uint64_t HemicubeMesh::trianglesDrawn(uint32_t views) const {
  return culler_ ? culler_->trianglesKept(kTriangleList) + culler_->trianglesKept(kSkirtList)
                 : uint64_t(views) * trianglesPerView();
}

uint64_t HemicubeMesh::drawCommands(uint32_t views) const {
  if (culler_) return culler_->commandsWritten(kTriangleList) + culler_->commandsWritten(kSkirtList);
  return uint64_t(views) * (skirtVertexCount_ ? 2 : 1);
}

uint64_t HemicubeMesh::clustersOccluded() const {
  return culler_ ? culler_->clustersOccluded(kTriangleList) + culler_->clustersOccluded(kSkirtList) : 0;
}

size_t HemicubeMesh::deviceBytes() const {
  return vertices_.size + indices_.size + skirtVertices_.size + patchDraws_.size + occluderSets_.size +
         (culler_ ? culler_->deviceBytes() : 0);
}

}  // namespace rad
