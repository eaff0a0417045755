#include "ff_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "ff_accumulate_comp.spv.h"
#include "ff_accumulate_float_comp.spv.h"
#include "ff_accumulate_pixels_comp.spv.h"
#include "ff_compact_comp.spv.h"
#include "ff_compact_float_comp.spv.h"
#include "ff_compact_samples_comp.spv.h"
#include "formfactor/hemicube.h"
#include "shaders/ff_layout.h"
#include "vk_check.h"

namespace rad::vk {

uint32_t FormFactorKernels::maxShootersFor(const Context& ctx, uint32_t numElements) {
  uint64_t range = ctx.props.limits.maxStorageBufferRange;
  uint64_t perShooter = uint64_t(std::max(numElements, 1u)) * sizeof(uint64_t);
  return uint32_t(std::min<uint64_t>(range / perShooter, 65535));
}

FormFactorKernels::FormFactorKernels(const Context& ctx, uint32_t R, uint32_t numElements, uint32_t maxShooters,
                                     VkImageView items, const std::vector<uint64_t>& weights,
                                     Accumulation accumulation, uint32_t samples, uint32_t pixelFaces)
    : ctx_(ctx), R_(R), numElements_(std::max(numElements, 1u)), maxShooters_(maxShooters),
      samples_(std::max(samples, 1u)), pixelFaces_(pixelFaces), accumulation_(accumulation) {
  const bool useFloat = accumulation_ == Accumulation::Float;
  RAD_DCHECK(samples_ == 1 || !useFloat);
  RAD_DCHECK(pixelFaces_ == 0 || (samples_ == 1 && !useFloat && weights.size() == size_t(pixelFaces_) * R * R));
  if (useFloat && !ctx.floatAtomics)
    throw RuntimeError("float accumulation needs shaderBufferFloat32AtomicAdd (VK_EXT_shader_atomic_float), which " +
                       ctx.deviceName + " does not offer; use accumulation \"device\"");
  if (maxShooters_ == 0 || maxShooters_ > maxShootersFor(ctx, numElements_))
    throw RuntimeError("form-factor batch of " + std::to_string(maxShooters) + " shooters x " +
                       std::to_string(numElements) + " elements exceeds the device's storage buffer range");
  const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  const uint64_t entries = uint64_t(maxShooters_) * numElements_;
  weights_ = createBuffer(ctx, weights.size() * sizeof(uint64_t), storage, Memory::Upload);
  std::memcpy(weights_.mapped, weights.data(), weights.size() * sizeof(uint64_t));
  rows_ = createBuffer(ctx, entries * (useFloat ? sizeof(float) : sizeof(uint64_t)), storage, Memory::Device);
  counts_ = createBuffer(ctx, maxShooters_ * sizeof(uint32_t), storage, Memory::Readback);
  pairs_ = createBuffer(ctx, entries * 2 * sizeof(uint32_t), storage, Memory::Readback);

  accSet_ = createDescriptorSet(ctx,
                                {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                 VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                VK_SHADER_STAGE_COMPUTE_BIT);
  writeStorageImage(ctx, accSet_, 0, items);
  writeBuffer(ctx, accSet_, 1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, weights_);
  writeBuffer(ctx, accSet_, 2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rows_);
  compactSet_ = createDescriptorSet(ctx,
                                    {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                     VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                    VK_SHADER_STAGE_COMPUTE_BIT);
  writeBuffer(ctx, compactSet_, 0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rows_);
  writeBuffer(ctx, compactSet_, 1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, counts_);
  writeBuffer(ctx, compactSet_, 2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, pairs_);

  accLayout_ = createPipelineLayout(ctx, accSet_.layout, sizeof(gpu::AccumulatePush), VK_SHADER_STAGE_COMPUTE_BIT);
  compactLayout_ =
      createPipelineLayout(ctx, compactSet_.layout, sizeof(gpu::CompactPush), VK_SHADER_STAGE_COMPUTE_BIT);
  if (useFloat) {
    accPipeline_ =
        createComputePipeline(ctx, accLayout_, k_ff_accumulate_float_comp, sizeof(k_ff_accumulate_float_comp));
    compactPipeline_ =
        createComputePipeline(ctx, compactLayout_, k_ff_compact_float_comp, sizeof(k_ff_compact_float_comp));
  } else {
    accPipeline_ = pixelFaces_ ? createComputePipeline(ctx, accLayout_, k_ff_accumulate_pixels_comp,
                                                       sizeof(k_ff_accumulate_pixels_comp))
                               : createComputePipeline(ctx, accLayout_, k_ff_accumulate_comp, sizeof(k_ff_accumulate_comp));
    compactPipeline_ = samples_ > 1 ? createComputePipeline(ctx, compactLayout_, k_ff_compact_samples_comp,
                                                            sizeof(k_ff_compact_samples_comp))
                                    : createComputePipeline(ctx, compactLayout_, k_ff_compact_comp,
                                                            sizeof(k_ff_compact_comp));
  }

  // Dense rows start at zero (0.0f is all zero bits too); compaction clears what it reads, so they stay zero between batches.
  Submission s = createSubmission(ctx);
  begin(ctx, s);
  vkCmdFillBuffer(s.cmd, rows_.buffer, 0, VK_WHOLE_SIZE, 0);
  submitAndWait(ctx, s);
}

FormFactorKernels::~FormFactorKernels() { vkDeviceWaitIdle(ctx_.device); }

void FormFactorKernels::record(VkCommandBuffer cmd, uint32_t shooters, const Timestamps* ts, uint32_t mark) {
  RAD_DCHECK(shooters > 0 && shooters <= maxShooters_ && shooters % samples_ == 0);
  // Item buffers were written as colour attachments; rows were last touched by compaction.
  barrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
          VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
          VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  const uint32_t layers = (pixelFaces_ ? pixelFaces_ : 5) * shooters;
  gpu::AccumulatePush ap{R_, numElements_, layers, pixelFaces_};
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, accPipeline_);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, accLayout_, 0, 1, &accSet_.set, 0, nullptr);
  vkCmdPushConstants(cmd, accLayout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(ap), &ap);
  uint32_t tiles = (R_ + FF_TILE - 1) / FF_TILE;
  if (pixelFaces_ || accumulation_ == Accumulation::Float) {
    vkCmdDispatch(cmd, tiles, tiles, layers);
  } else {  // ff_accumulate.comp: runs of FF_RUN pixels, 6 half layers per shooter
    const uint32_t runs = (R_ + FF_RUN - 1) / FF_RUN, rows = (R_ + 1) / 2;
    vkCmdDispatch(cmd, (runs + FF_TILE - 1) / FF_TILE, (rows + FF_TILE - 1) / FF_TILE, 6 * shooters);
  }
  if (ts) write(cmd, *ts, mark, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);

  vkCmdFillBuffer(cmd, counts_.buffer, 0, VK_WHOLE_SIZE, 0);
  barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
          VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
          VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  const uint32_t rows = shooters / samples_;
  gpu::CompactPush cp{numElements_, rows, samples_, 0};
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, compactPipeline_);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, compactLayout_, 0, 1, &compactSet_.set, 0,
                          nullptr);
  vkCmdPushConstants(cmd, compactLayout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(cp), &cp);
  uint32_t groups = std::min((numElements_ + FF_COMPACT_GROUP - 1) / FF_COMPACT_GROUP, 4096u);
  vkCmdDispatch(cmd, groups, rows, 1);
  barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
          VK_ACCESS_HOST_READ_BIT);
  if (ts) write(cmd, *ts, mark + 1, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
}

void FormFactorKernels::setWeights(const std::vector<uint64_t>& weights) {
  RAD_DCHECK(weights.size() * sizeof(uint64_t) == weights_.size);
  std::memcpy(weights_.mapped, weights.data(), weights.size() * sizeof(uint64_t));
}

void FormFactorKernels::readRows(std::span<SparseRow> rows) const {
  invalidate(ctx_, counts_);
  invalidate(ctx_, pairs_);
  const uint32_t* counts = static_cast<const uint32_t*>(counts_.mapped);
  const uint32_t* words = static_cast<const uint32_t*>(pairs_.mapped);
  for (uint32_t s = 0; s < rows.size(); ++s) {
    const uint32_t n = std::min(counts[s], numElements_);
    entries_.resize(n);
    if (samples_ == 1) {  // (element, factor bits)
      const uint32_t* p = words + 2 * uint64_t(s) * numElements_;
      for (uint32_t i = 0; i < n; ++i) {
        float f;
        std::memcpy(&f, &p[2 * i + 1], sizeof f);
        entries_[i] = {p[2 * i], f};
      }
    } else {  // (element, fixed-point sum of the samples' rounded rows: low, high)
      const uint32_t* p = words + 3 * uint64_t(s) * numElements_;
      for (uint32_t i = 0; i < n; ++i) {
        const uint64_t sum = p[3 * i + 1] | uint64_t(p[3 * i + 2]) << 32;
        entries_[i] = {p[3 * i], float(double(sum) / kFixedPointOne / samples_)};
      }
    }
    putInOrder(entries_, rows[s]);
  }
}

void FormFactorKernels::putInOrder(std::vector<std::pair<uint32_t, float>>& entries, SparseRow& row) const {
  // Entries arrive in any order, each element at most once. A row that covers a good part of
  // the elements is put in order by scattering into a dense array and sweeping it (linear in
  // the element count); a sparse one by sorting.
  const size_t n = entries.size();
  row.element.resize(n);
  row.factor.resize(n);
  const double sortCost = n > 1 ? double(n) * std::log2(double(n)) : 0.0;
  if (sortCost > 2.0 * numElements_) {
    scatter_.assign(numElements_, 0u);
    for (uint32_t i = 0; i < n; ++i) scatter_[entries[i].first] = i + 1;
    size_t k = 0;
    for (uint32_t e = 0; e < numElements_ && k < n; ++e)
      if (scatter_[e]) {
        row.element[k] = e;
        row.factor[k] = entries[scatter_[e] - 1].second;
        ++k;
      }
    return;
  }
  std::sort(entries.begin(), entries.end(), [](auto& a, auto& b) { return a.first < b.first; });
  for (size_t i = 0; i < n; ++i) {
    row.element[i] = entries[i].first;
    row.factor[i] = entries[i].second;
  }
}

}  // namespace rad::vk
