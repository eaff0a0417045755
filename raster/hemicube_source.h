// The hemicube form-factor source: for a batch of shooters, one layered, instanced draw renders
// all five faces of every hemicube into R32_UINT item buffers (element ids, reverse-Z depth),
// then compute/'s kernels turn them into compact rows on the device.
#pragma once
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "context.h"
#include "ff_kernels.h"
#include "form_factors.h"
#include "geometry.h"
#include "hemicube.h"
#include "resources.h"

namespace rad {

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
  bool keepItems = false;  // keep the last batch's item buffers for lastItems() (tests)
  size_t itemBudgetBytes = size_t(256) << 20;  // item + depth images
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

  // The frame of hemicube `sample` of a request: a point of the patch (its centroid for one
  // sample), pushed off along the normal, rotated by an angle drawn from the request's seed.
  HemicubeFrame frameFor(const ShooterRequest& r, uint32_t sample = 0) const;
  // With keepItems: the last batch's item buffers, 5 layers of R x R per shooter.
  const std::vector<uint32_t>& lastItems() const { return items_; }
  uint32_t resolution() const { return R_; }
  const std::vector<uint64_t>& weights() const { return weights_; }
  size_t deviceBytes() const;

  // The largest resolution the device's image limits allow.
  static uint32_t maxResolution(const vk::Context& ctx);

 private:
  void renderBatch(std::span<const HemicubeFrame> frames, std::span<SparseRow> rows);

  const vk::Context& ctx_;
  const Geometry& geo_;
  HemicubeOptions opt_;
  uint32_t R_ = 0, batch_ = 1, vertexCount_ = 0;
  std::vector<uint64_t> weights_;
  vk::Buffer vertices_, faces_, itemReadback_;
  vk::Image items_img_, depth_;
  vk::DescriptorSet set_;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  vk::Submission submission_;
  vk::Timestamps timestamps_;
  std::unique_ptr<vk::FormFactorKernels> kernels_;
  StageTimes times_;
  uint64_t hemicubes_ = 0;
  std::vector<uint32_t> items_;
  std::vector<uint64_t> dense_;
};

}  // namespace rad
