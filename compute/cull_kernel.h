// Per-view culling of triangle clusters: a compute pass tests each cluster's bounding box
// against each hemicube face's frustum (and, for clusters of closed solids, its normal cone
// against the eye) and writes, per face, the draw commands of the clusters it may see, in
// cluster order; the faces then draw through vkCmdDrawIndirectCount. Geometry is
// what a hemicube costs (every face used to draw every triangle), and a face sees a fraction of
// the scene. Knows boxes, views and draw commands, not scenes.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "resources.h"
#include "shaders/cull_layout.h"

namespace rad::vk {

// Triangles that belong to closed solids (raster/'s closedSolids finds them): per triangle
// its solid or kNoSolid, per solid its box. Where every triangle of a solid faces away from
// the eye and the eye lies outside the solid's box, the solid's own front faces hide them.
struct ClusterSolids {
  static constexpr uint32_t kNoSolid = ~0u;
  std::vector<uint32_t> solid;   // per triangle
  std::vector<uint32_t> vertex;  // per position: an id shared by bitwise-equal positions
  std::vector<glm::vec3> boxMin, boxMax;
};

// Clusters over a non-indexed triangle list (positions: 3 per triangle): runs of at most
// maxTriangles consecutive triangles, cut where `group` (one per triangle, e.g. the surface)
// changes, so a cluster's box stays tight. Boxes are the exact float bounds of the vertices.
// With `solids`, runs are also cut where the solid changes or, within a solid, where a
// triangle turns more than 60 degrees from the run's first, and a run inside one solid gets
// the normal cone the culler tests: over its triangles and those sharing a vertex with them,
// so that a face skips it only where none of them is on the solid's silhouette (a back face
// next to a front face can win pixels along their edge by rounding), and none where a
// triangle is a sliver (its rasterized facing could disagree with its plane's).
std::vector<gpu::CullCluster> makeClusters(std::span<const glm::vec3> positions, std::span<const uint32_t> group,
                                           uint32_t maxTriangles, const ClusterSolids* solids = nullptr);

// Culls several cluster lists (each over its own vertex buffer, drawn with its own pipeline)
// with one pipeline and one set of buffers.
class ClusterCuller {
 public:
  // Which kernel: a workgroup per view (GPUs) or an invocation per view walking its clusters
  // (CPU devices: no barriers); Auto picks by the device's type. The commands are the same.
  enum class Kernel { Auto, WorkgroupPerView, InvocationPerView };
  // views: a buffer of maxViews gpu::FaceProjection that the host fills before each submission.
  // An empty list is allowed (it draws nothing).
  // indexed[l]: list l is drawn indexed (its clusters count indices, its commands are
  // VkDrawIndexedIndirectCommand).
  // occluders: with occluderViews > 0, a buffer of gpu::CullOccluderSet, one per occluderViews
  // consecutive views (a hemicube's faces), that the host fills before each submission; view v
  // also drops the clusters hidden by set v / occluderViews's occluders.
  ClusterCuller(const Context& ctx, const std::vector<std::vector<gpu::CullCluster>>& lists, uint32_t maxViews,
                const Buffer& views, const std::vector<bool>& indexed = {}, Kernel kernel = Kernel::Auto,
                const Buffer* occluders = nullptr, uint32_t occluderViews = 0);
  ~ClusterCuller();  // waits for the device: recorded commands may still use the buffers
  ClusterCuller(const ClusterCuller&) = delete;
  ClusterCuller& operator=(const ClusterCuller&) = delete;

  // Records the culling of views [0, views) for every list, then a barrier to the
  // indirect-draw stage.
  void record(VkCommandBuffer cmd, uint32_t views);
  // Records view v's draws of list l as instance v (its pipeline and vertex buffer bound).
  void draw(VkCommandBuffer cmd, size_t list, uint32_t view) const;
  // After the submission: the triangles of list l drawn over all views of the last record.
  uint64_t trianglesKept(size_t list) const;
  // After the submission: the draw commands of list l over all views of the last record (a
  // run of consecutive kept clusters is one command).
  uint64_t commandsWritten(size_t list) const;
  // After the submission: the clusters of list l that frustum and back faces kept but an
  // occluder hid, over all views of the last record.
  uint64_t clustersOccluded(size_t list) const;
  // After the submission, for tests: list l's commands for view v, their words one after another.
  std::vector<uint32_t> commandWords(size_t list, uint32_t view) const;
  uint32_t clusterCount(size_t list) const { return lists_[list].count; }
  size_t deviceBytes() const { return clusters_.size + commands_.size + counts_.size + stats_.size; }

 private:
  struct List {
    uint32_t first = 0, count = 0;  // in the cluster buffer
    uint64_t commandBase = 0;       // in words
    uint32_t words = 4;             // per command: 4 (DrawCommand) or 5 (indexed)
  };
  const Context& ctx_;
  uint32_t maxViews_ = 0;
  bool perInvocation_ = false;  // Kernel::InvocationPerView
  uint32_t occluderViews_ = 0;
  std::vector<List> lists_;
  Buffer clusters_, commands_, counts_, stats_;
  Buffer noOccluders_;  // bound where there are none
  DescriptorSet set_;
  Unique<VkPipelineLayout> layout_;
  Unique<VkPipeline> pipeline_;
};

}  // namespace rad::vk
