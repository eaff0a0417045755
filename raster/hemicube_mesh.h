// What the hemicube faces draw, on the device: the scene's triangles (indexed, over vertices
// shared at grid points; with patchDraw, planar grid patches as 2 triangles each, patch_draw.h)
// and the skirts (skirts.h, a plain vertex buffer), tagged with element ids, and with culling the clusters compute/'s ClusterCuller tests against each face. Owns those buffers; knows how to
// draw them into the faces of a batch, not what the faces are.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec4.hpp>
#include <vulkan/vulkan.h>

#include "context.h"
#include "cull_kernel.h"
#include "occluders.h"
#include "mesh/geometry.h"
#include "resources.h"

namespace rad {

struct HemicubeMeshOptions {
  double skirtWidth = 0.0;  // absolute; 0: no skirts
  // Culling: clusters of up to clusterTriangles triangles, grown where a list's draw commands
  // for maxViews views would pass cullCommandBytes or the device's indirect draw count.
  bool cull = false;
  uint32_t clusterTriangles = 64;
  uint64_t cullCommandBytes = uint64_t(32) << 20;
  // With culling: the clusters of closed solids (closed_solids.h) also carry normal cones, and
  // a face skips those whose triangles all face away from it, seen from outside the solid.
  bool backfaceCull = true;
  // The triangles as indexed vertices shared by neighbours (one per element, not six).
  bool indexed = true;
  // Planar grid patches as their 2 triangles (patch_draw.h); their pipeline is
  // hemicube_patch.vert/.frag with patchDraws() at binding 1.
  bool patchDraw = false;
  // With culling: each view also skips the clusters hidden behind one of its occluders
  // (occluders.h, placeOccluders). resolution: the faces' R (the occluders' edge slack is a
  // fraction of a pixel); 0: no occlusion culling.
  bool occlusionCull = false;
  uint32_t resolution = 0;
};

// The item-buffer pipelines over a HemicubeMesh's two lists: triangles (vertex shader `tri`)
// and skirts (`skirt`), both with the fragment shader `frag`, R32_UINT ids and reverse-Z depth.
struct ItemPipelines {
  vk::Unique<VkPipeline> triangles, skirts;
};
struct ItemShaders {
  const uint32_t* tri;
  size_t triBytes;
  const uint32_t* skirt;
  size_t skirtBytes;
  const uint32_t* frag;
  size_t fragBytes;
  const uint32_t* triFrag = nullptr;  // the triangles' own fragment shader; null: frag
  size_t triFragBytes = 0;
};
ItemPipelines createItemPipelines(const vk::Context& ctx, VkPipelineLayout layout, const ItemShaders& shaders);
// Begins dynamic rendering into `layers` layers of R x R item and depth images (GENERAL and
// DEPTH_ATTACHMENT_OPTIMAL), cleared to "no element" and infinitely far.
void beginItemRendering(VkCommandBuffer cmd, const vk::Image& items, const vk::Image& depth, uint32_t R,
                        uint32_t layers);

class HemicubeMesh {
 public:
  // views: maxViews FaceProjection (the culler reads them); with culling off, or on a device
  // without indirect draw counts, or where clusters cannot fit, every view draws everything.
  HemicubeMesh(const vk::Context& ctx, const Geometry& geometry, const HemicubeMeshOptions& options,
               uint32_t maxViews, const vk::Buffer& views);

  // Vertex layouts of the two pipelines (hemicube.vert, hemicube_skirt.vert).
  struct Vertex {
    float x, y, z;
    uint32_t element;
  };
  struct SkirtVertex {
    float x, y, z;
    uint32_t element;
    glm::vec4 front, side;
  };

  // With culling: records the culling of views [0, views) (before the render pass).
  void cull(VkCommandBuffer cmd, uint32_t views) const;
  // With occlusion culling, before the submission: picks the occluders of view v, which is `face`.
  void placeOccluders(uint32_t v, const FaceProjection& face);
  // Draws views [0, views) as instances, skirts first (the first drawn of two coincident
  // triangles wins), each list with its pipeline; every view receives its triangles in
  // vertex-buffer order whether culled or not. The caller has set the viewport.
  void draw(VkCommandBuffer cmd, VkPipeline triangles, VkPipeline skirts, uint32_t views) const;
  // Views that share a viewport and scissor (viewport 0), drawn one by one as instance `view`.
  // A shader that picks its viewport (gl_ViewportIndex) sends every triangle through
  // lavapipe's primitive assembler, which grows its output by realloc per triangle.
  struct ViewGroup {
    VkViewport viewport;
    VkRect2D scissor;
    std::vector<uint32_t> views;
  };
  void draw(VkCommandBuffer cmd, VkPipeline triangles, VkPipeline skirts, std::span<const ViewGroup> groups) const;
  // Triangles (skirts included) one view draws without culling; after a submission, those all
  // its views drew.
  uint64_t trianglesPerView() const { return vertexCount_ / 3 + skirtVertexCount_ / 3; }
  uint64_t trianglesDrawn(uint32_t views) const;
  // After a submission: the draws its views made, drawn by groups: one per view and list, with
  // culling one per run of kept clusters.
  uint64_t drawCommands(uint32_t views) const;
  // After a submission: the clusters that occluders hid, over its views.
  uint64_t clustersOccluded() const;
  size_t occluderCount() const { return occluders_.size(); }

  bool culling() const { return culler_ != nullptr; }
  // With patchDraw: the patches drawn as 2 triangles, and their PatchDraw buffer (empty: none).
  uint32_t patchDrawCount() const { return patchDrawCount_; }
  const vk::Buffer& patchDraws() const { return patchDraws_; }
  uint32_t triangleClusters() const { return culler_ ? culler_->clusterCount(kTriangleList) : 0; }
  double cullSetupSeconds() const { return cullSetup_; }
  size_t deviceBytes() const;

 private:
  static constexpr size_t kTriangleList = 0, kSkirtList = 1;  // culler_'s cluster lists
  bool indexed() const { return indices_.size > 0; }
  // Binds list l's pipeline, vertices and indices.
  void bind(VkCommandBuffer cmd, VkPipeline pipeline, size_t list) const;
  // List l's draws of views [view, view + instances), as those instances.
  void drawViews(VkCommandBuffer cmd, size_t list, uint32_t view, uint32_t instances) const;

  vk::Buffer vertices_, indices_, skirtVertices_;  // indices_: empty where not indexed
  vk::Buffer patchDraws_;
  uint32_t vertexCount_ = 0, skirtVertexCount_ = 0, patchDrawCount_ = 0;
  std::vector<Occluder> occluders_;  // empty: no occlusion culling
  vk::Buffer occluderSets_;           // one gpu::CullOccluderSet per view, written by the host
  float edgeSlack_ = 0.0f;
  std::unique_ptr<vk::ClusterCuller> culler_;  // null: no culling
  double cullSetup_ = 0.0;
};

}  // namespace rad
