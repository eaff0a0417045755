// The hemicube form-factor source: for a batch of shooters, one layered, instanced draw renders
// all five faces of every hemicube into R32_UINT item buffers (element ids, reverse-Z depth),
// then compute/'s kernels turn them into compact rows on the device.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "context.h"
#include "cull_kernel.h"
#include "ff_kernels.h"
#include "formfactor/form_factors.h"
#include "mesh/geometry.h"
#include "formfactor/hemicube.h"
#include "resources.h"

namespace rad {

// Skirts: strips kSkirtDepth x the scene diagonal wide along every boundary edge of every
// surface, slanted 45 degrees in under the surface and straddling the edge, drawn first. Surfaces
// never share vertices, so where two meet (a room's corner, a box standing on a floor) the
// rasterizer leaves about one hemicube pixel in 10^4 along the seam (lavapipe) showing what
// lies behind it (the room next door, the floor under the box): a light leak. A ray there hits
// a skirt first. Seen from where its element's surface is seen from (in front of the surface,
// on its side of the edge), a skirt counts for the element it hangs from, so a closed room
// still sums to 1; from anywhere else it is an occluder that shows no element
// (hemicube_skirt.vert), so light never reaches through. Wider than the leaking band (2e-5 of
// the diagonal at R = 128), shallower behind the surface (0.7 x) than kTwoSidedOffset, and at
// most a tenth of the elements it hangs from wide, so tiny surfaces are not hidden by their own.
constexpr double kSkirtDepth = 1e-4;
struct Skirt {
  std::array<glm::dvec3, 4> corner;  // counter-clockwise seen from the surface's front side
  uint32_t element = 0;
  glm::dvec4 front{0.0}, side{0.0};  // planes (n, -n.p): the eye counts it where both are > 0
};
std::vector<Skirt> hemicubeSkirts(const Geometry& geometry, double depth);

struct HemicubeOptions {
  uint32_t resolution = 128;
  // The hemicube sits at the shooter's centroid pushed off along its normal by offset x the
  // scene's diagonal; the near plane is nearPlane x the diagonal. Both relative, so a scene
  // scaled by 1e-3 or 1e4 gives the same answer.
  double offset = 1e-5;
  double nearPlane = 1e-6;
  uint32_t batch = 0;  // hemicubes per submission; 0 = chosen from memory and device limits
  // Hemicubes per shooter, at the centres of stratified cells of the patch; rows are averaged.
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
  double skirtDepth = kSkirtDepth;  // x the scene diagonal; 0: no skirts (see hemicubeSkirts)
  // Each face draws only the clusters of up to clusterTriangles triangles (cut at surface
  // boundaries) whose boxes reach into its frustum, found by a compute pass (compute/'s
  // ClusterCuller). The item buffers are those of drawing everything: same triangles in the
  // same order, less the ones that cannot cover a pixel. Off, or on a device without indirect
  // draw counts, every face draws every triangle.
  bool cull = true;
  uint32_t clusterTriangles = 64;
  // Per cluster list (triangles, skirts), the draw commands of a batch may take this much
  // device memory; clusters grow past clusterTriangles to fit (meshes of millions of triangles).
  uint64_t cullCommandBytes = uint64_t(32) << 20;
};

// How many hemicubes the next submission may hold: about targetSeconds of device time at
// secondsPerHemicube (the measured estimate; <= 0 when nothing has been measured yet, which
// gives a small probe of `probe` hemicubes), at least 1 and at most batch.
uint32_t hemicubesPerSubmission(uint32_t batch, double secondsPerHemicube, double targetSeconds,
                                uint32_t probe = 2);

// RADIOSITY_FAULT_INJECT, a test hook: "device_lost_after_batches=N" or
// "out_of_device_memory_after_batches=N" makes submission N+1 (counted from 1 over the source's
// life) throw vk::DeviceError with VK_ERROR_DEVICE_LOST or VK_ERROR_OUT_OF_DEVICE_MEMORY
// instead of running, as a driver would report it. Unset or empty: no fault.
struct FaultInjection {
  int64_t afterSubmissions = -1;  // -1: none
  VkResult result = VK_SUCCESS;
  std::string spec;  // the variable's text, for the message
};
FaultInjection parseFaultInjection(const char* spec);  // throws RuntimeError when malformed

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
  // triangle in every face would have been (skirts included in both).
  Counters counters() const override;
  bool culling() const { return culler_ != nullptr; }
  // Clusters in the triangle list (0 without culling).
  uint32_t triangleClusters() const { return culler_ ? culler_->clusterCount(kTriangleList) : 0; }

  // The frame of hemicube `sample` of a request: a point of the patch (its centroid for one
  // sample), pushed off along the normal, rotated by an angle drawn from the request's seed.
  HemicubeFrame frameFor(const ShooterRequest& r, uint32_t sample = 0) const;
  // With keepItems: the last computeRows call's item buffers, 5 layers of R x R per hemicube.
  const std::vector<uint32_t>& lastItems() const { return items_; }
  uint32_t resolution() const { return R_; }
  const std::vector<uint64_t>& weights() const { return weights_; }
  size_t deviceBytes() const override;
  // Device submissions so far, and the longest one's wall time (seconds).
  uint64_t submissions() const { return submissions_; }
  double longestSubmissionSeconds() const { return longestSubmission_; }
  uint32_t batchCapacity() const { return batch_; }

  // The largest resolution the device's image limits allow.
  static uint32_t maxResolution(const vk::Context& ctx);

 private:
  void renderBatch(std::span<const HemicubeFrame> frames, std::span<SparseRow> rows);

  const vk::Context& ctx_;
  const Geometry& geo_;
  HemicubeOptions opt_;
  uint32_t R_ = 0, batch_ = 1, vertexCount_ = 0;
  std::vector<uint64_t> weights_;
  vk::Buffer vertices_, skirtVertices_, faces_, itemReadback_;
  uint32_t skirtVertexCount_ = 0;
  VkPipeline skirtPipeline_ = VK_NULL_HANDLE;
  vk::Image items_img_, depth_;
  vk::DescriptorSet set_;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  vk::Submission submission_;
  vk::Timestamps timestamps_;
  std::unique_ptr<vk::FormFactorKernels> kernels_;
  static constexpr size_t kTriangleList = 0, kSkirtList = 1;  // culler_'s cluster lists
  std::unique_ptr<vk::ClusterCuller> culler_;                 // null: no culling
  uint64_t trianglesDrawn_ = 0, trianglesUnculled_ = 0;
  StageTimes times_;
  uint64_t hemicubes_ = 0;
  uint64_t submissions_ = 0;
  double secondsPerHemicube_ = 0.0;  // smoothed measurement, for splitting batches
  double longestSubmission_ = 0.0;
  FaultInjection fault_;
  std::vector<uint32_t> items_;
  std::vector<uint64_t> dense_;
};

}  // namespace rad
