// The hemicube form-factor source: for a batch of shooters, one layered, instanced draw renders
// all five faces of every hemicube into R32_UINT item buffers (element ids, reverse-Z depth),
// then compute/'s kernels turn them into compact rows on the device.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "batch_plan.h"
#include "context.h"
#include "ff_kernels.h"
#include "formfactor/form_factors.h"
#include "formfactor/hemicube.h"
#include "hemicube_mesh.h"
#include "mesh/geometry.h"
#include "resources.h"
#include "skirts.h"

namespace rad {

struct HemicubeOptions {
  uint32_t resolution = 128;
  // The hemicube sits at the shooter's centroid (a partly hidden patch's at its shooting point:
  // setLit) pushed off along its normal by offset x the scene's diagonal; the near plane is
  // nearPlane x the diagonal. Both relative, so a scene scaled by 1e-3 or 1e4 gives the same answer.
  double offset = 1e-5;
  double nearPlane = 1e-6;
  uint32_t batch = 0;  // hemicubes per submission; 0 = chosen from memory and device limits
  // Hemicubes per shooter, at the centres of stratified cells of the patch (a partly hidden
  // patch's all at its shooting point, rotated apart: setLit); rows are averaged
  // (summed on the device before compaction, where the batch holds a whole shooter).
  uint32_t samples = 1;
  // Read the item buffers back and accumulate on the CPU instead of in the compute kernel
  // (the CPU side of the GPU/CPU workload split).
  bool cpuAccumulate = false;
  // Sum in the float-atomic kernel (order-dependent) instead of the 64-bit fixed-point one;
  // only for measuring what determinism costs (solver.accumulation "device_float").
  bool floatAccumulate = false;
  bool keepItems = false;  // keep the last computeRows call's item buffers for lastItems() (tests)
  size_t itemBudgetBytes = size_t(256) << 20;  // item + depth images
  // Drivers reset a device whose submission runs for seconds (Windows TDR: 2 s; Linux GPU
  // drivers have similar watchdogs), so a batch is split into submissions of about this many
  // seconds each, sized from the measured time per hemicube of the submissions before.
  double submissionSeconds = 0.25;
  double skirtWidth = kSkirtWidth;  // x the scene diagonal; 0: no skirts (skirts.h)
  // Each face draws only the clusters of up to clusterTriangles triangles (cut at surface
  // boundaries) whose boxes reach into its frustum, found by a compute pass (compute/'s
  // ClusterCuller). The item buffers are those of drawing everything: same triangles in the
  // same order, less the ones that cannot cover a pixel. Off, or on a device without indirect
  // draw counts, every face draws every triangle.
  bool cull = true;
  // And skips the clusters of closed solids whose triangles all face away from a face's eye,
  // where the solid's front faces hide them (HemicubeMeshOptions::backfaceCull).
  bool backfaceCull = true;
  // And skips the clusters that lie wholly in the shadow of one of the eye's largest convex
  // planar polygons (occluders.h), as seen from the eye: their triangles cover every pixel such
  // a cluster could win, nearer (HemicubeMeshOptions::viewsPerEye).
  bool occlusionCull = true;
  uint32_t clusterTriangles = 64;
  // Triangles drawn indexed, sharing vertices (HemicubeMeshOptions::indexed); the same bits.
  bool indexed = true;
  // Planar grid patches drawn as 2 triangles, the element found per fragment (patch_draw.h);
  // the same ids but where a pixel centre lies within rounding of an element edge.
  bool patchDraw = false;
  // The draws of every this many hemicubes are handed to the rasterizer while the next ones are
  // set up: lavapipe bins a render pass's triangles on one thread and rasterizes them on others
  // only once the binned scene is flushed, so a batch's binning and rasterizing ran one after the
  // other (Cornell box, 2 cores: about 0.3 of the cores idle through the solve). A timestamp
  // written after the draws is lavapipe's flush without a wait. The same draws in the same
  // order per layer: the same item buffers. Unset: 4 on a CPU device, never on a GPU (0).
  std::optional<uint32_t> flushEvery;
  // Per cluster list (triangles, skirts), the draw commands of a batch may take this much
  // device memory; clusters grow past clusterTriangles to fit (meshes of millions of triangles).
  uint64_t cullCommandBytes = uint64_t(32) << 20;
};

class HemicubeSource final : public FormFactorSource {
 public:
  HemicubeSource(const vk::Context& ctx, const Geometry& geometry, const HemicubeOptions& options);
  ~HemicubeSource() override;

  std::string name() const override { return "hemicube"; }
  size_t preferredBatch() const override { return std::max<size_t>(1, batch_ / opt_.samples); }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) override;
  StageTimes stageTimes() const override { return times_; }
  uint64_t rowsComputed() const override { return hemicubes_; }
  // "triangles_drawn": triangles the faces drew; "triangles_unculled": what drawing every
  // triangle in every face would have been (skirts included in both); "draw_commands": the
  // draws that rasterized them (on lavapipe each has a fixed cost); "patches_drawn_whole": the
  // patches each face draws as 2 triangles (patchDraw); "clusters_occluded": the clusters that
  // frustum and back faces kept but an occluder hid, over all faces.
  Counters counters() const override;
  bool culling() const { return mesh_->culling(); }
  // Clusters in the triangle list (0 without culling).
  uint32_t triangleClusters() const { return mesh_->triangleClusters(); }
  // Patches drawn as their 2 triangles (0 without patchDraw).
  uint32_t patchDraws() const { return mesh_->patchDrawCount(); }

  // The frame of hemicube `sample` of a request: a point of the patch (for one sample, or a
  // partly hidden patch, its shooting point, setLit: the centroid, or the lit part's), pushed
  // off along the normal, rotated by an angle drawn from the request's seed.
  HemicubeFrame frameFor(const ShooterRequest& r, uint32_t sample = 0) const;
  // With keepItems: the last computeRows call's item buffers, 5 layers of R x R per hemicube.
  const std::vector<uint32_t>& lastItems() const { return items_; }
  uint32_t resolution() const { return R_; }
  // A partly hidden patch's hemicube sits at its lit part (LitParts::shootingPoint), not under
  // the block that hides the rest, where it would see the block's inside; with several samples
  // each sits there (their rotations differ), as the patch's grid points may be under the block.
  void setLit(const LitParts& lit) override {
    shootingPoint_ = lit.shootingPoint;
    partlyHidden_ = lit.partlyHidden;
  }
  const std::vector<uint64_t>& weights() const { return weights_; }
  size_t deviceBytes() const override;
  // Device submissions so far, and the longest one's wall time (seconds).
  uint64_t submissions() const { return submissions_; }
  // Flushes of the draws to the rasterizer within batches so far (HemicubeOptions::flushEvery).
  uint64_t rasterFlushes() const { return rasterFlushes_; }
  double longestSubmissionSeconds() const { return longestSubmission_; }

  // The largest resolution the device's image limits allow.
  static uint32_t maxResolution(const vk::Context& ctx);

 private:
  // Timestamp marks of a submission, in the order written; an interval ends at its mark.
  // With cpuAccumulate, Accumulated marks the item copy and Compacted repeats it.
  enum Mark : uint32_t { kStart, kCulled, kRastered, kAccumulated, kCompacted, kMarks };

  // `frames` hemicubes in one submission, into rows (one per shooter where the device sums
  // the samples, else one per hemicube).
  void renderBatch(std::span<const HemicubeFrame> frames, std::span<SparseRow> rows);
  void createPipelines();  // the triangle and skirt pipelines, their layout and set (faces_)
  void writeFaces(std::span<const HemicubeFrame> frames);
  void recordRaster(VkCommandBuffer cmd, uint32_t hemicubes);
  void submit(uint32_t hemicubes);
  void readItems(uint32_t hemicubes, std::span<SparseRow> rows, double since);
  // Samples summed on the host: each shooter's S rows averaged.
  void averageSamples(std::span<const SparseRow> sampleRows, std::span<SparseRow> rows) const;
  bool deviceSumsSamples() const { return kernels_ && kernels_->samples() > 1; }

  const vk::Context& ctx_;
  const Geometry& geo_;
  HemicubeOptions opt_;
  uint32_t R_ = 0, batch_ = 1;
  std::vector<uint64_t> weights_;
  std::vector<glm::dvec3> shootingPoint_;  // per patch (setLit); empty: the centroids
  std::vector<uint8_t> partlyHidden_;      // per patch (setLit); empty: none
  // Owners in creation order, so they go in reverse: nothing outlives what it refers to.
  vk::Buffer faces_, itemReadback_;  // faces_: 5 FaceProjection per hemicube, written by the host
  std::unique_ptr<HemicubeMesh> mesh_;
  vk::Image items_img_, depth_;
  vk::DescriptorSet set_;
  vk::Unique<VkPipelineLayout> layout_;
  vk::Unique<VkPipeline> pipeline_, skirtPipeline_;
  vk::Submission submission_;
  vk::Timestamps timestamps_;
  vk::Timestamps flushMarks_;  // written, never read: each one flushes the draws before it
  uint32_t flushEvery_ = 0;    // hemicubes; 0: never
  uint64_t rasterFlushes_ = 0;
  std::unique_ptr<vk::FormFactorKernels> kernels_;
  uint64_t trianglesDrawn_ = 0, trianglesUnculled_ = 0, drawCommands_ = 0, clustersOccluded_ = 0;
  StageTimes times_;
  uint64_t hemicubes_ = 0;
  uint64_t submissions_ = 0;
  double secondsPerHemicube_ = 0.0;  // smoothed measurement, for splitting batches
  double longestSubmission_ = 0.0;
  std::vector<uint32_t> items_;
  std::vector<uint64_t> dense_;
};

}  // namespace rad
