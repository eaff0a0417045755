// The form-factor kernels: accumulate item buffers into dense fixed-point rows (one per
// shooter), then compact each row to (element, F) pairs that the host reads back. They know
// images of ids and arrays of weights, not scenes.
#pragma once
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "formfactor/form_factors.h"
#include "resources.h"

namespace rad::vk {

// How the delta form factors are summed on the device.
enum class Accumulation {
  FixedPoint,  // 64-bit integer atomics in units of 2^-40: any order gives the same sum
  Float,       // float atomicAdd (VK_EXT_shader_atomic_float): order-dependent, for measuring
               // what determinism costs
};

class FormFactorKernels {
 public:
  // items: an R32_UINT array image of 5 * maxShooters layers of R x R (one hemicube per
  // "shooter" here), in GENERAL layout when the recorded commands run. weights:
  // fixedPointWeights(R). Accumulation::Float needs ctx.floatAtomics (RuntimeError otherwise).
  // samples > 1 (fixed point only): each row read back is the average of `samples`
  // consecutive hemicubes, summed on the device before compaction.
  // pixelFaces > 0 (fixed point, one sample): each "shooter" is pixelFaces full R x R layers
  // instead of a hemicube, and weights holds a weight for every pixel of them
  // (ff_accumulate_pixels.comp; a light's views, raster/light_source.h).
  FormFactorKernels(const Context& ctx, uint32_t R, uint32_t numElements, uint32_t maxShooters,
                    VkImageView items, const std::vector<uint64_t>& weights,
                    Accumulation accumulation = Accumulation::FixedPoint, uint32_t samples = 1,
                    uint32_t pixelFaces = 0);
  ~FormFactorKernels();  // waits for the device: recorded commands may still use the buffers
  FormFactorKernels(const FormFactorKernels&) = delete;
  FormFactorKernels& operator=(const FormFactorKernels&) = delete;

  // The largest batch whose dense rows and pairs fit the device's buffer limits.
  static uint32_t maxShootersFor(const Context& ctx, uint32_t numElements);

  // Records accumulation, then compaction, for the first `shooters` hemicubes of `items` (a
  // multiple of samples), into shooters / samples rows. Timestamp marks: `mark` after
  // accumulation, `mark + 1` after compaction.
  void record(VkCommandBuffer cmd, uint32_t shooters, const Timestamps* ts = nullptr, uint32_t mark = 0);
  // After the submission completes: the first rows.size() compact rows, sorted by element.
  void readRows(std::span<SparseRow> rows) const;
  // Replaces the weight table (the same size), between submissions.
  void setWeights(const std::vector<uint64_t>& weights);
  uint32_t samples() const { return samples_; }

  size_t deviceBytes() const { return rows_.size + counts_.size + pairs_.size + weights_.size; }

 private:
  void putInOrder(std::vector<std::pair<uint32_t, float>>& entries, SparseRow& row) const;

  const Context& ctx_;
  uint32_t R_, numElements_, maxShooters_, samples_, pixelFaces_;
  Accumulation accumulation_;
  Buffer weights_, rows_, counts_, pairs_;
  mutable std::vector<uint32_t> scatter_;  // readRows' scratch: entry index + 1 per element
  mutable std::vector<std::pair<uint32_t, float>> entries_;  // readRows' scratch: one row
  DescriptorSet accSet_, compactSet_;
  Unique<VkPipelineLayout> accLayout_, compactLayout_;
  Unique<VkPipeline> accPipeline_, compactPipeline_;
};

}  // namespace rad::vk
