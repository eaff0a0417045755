#include "hemicube_source.h"

#include <algorithm>
#include <cmath>

#include "base/clock.h"
#include "hemicube_frag.spv.h"
#include "hemicube_patch_frag.spv.h"
#include "hemicube_patch_vert.spv.h"
#include "hemicube_skirt_vert.spv.h"
#include "hemicube_vert.spv.h"
#include "shaders/raster_layout.h"
#include "vk_check.h"

namespace rad {

namespace {

// splitmix64: a well-mixed angle from each request's seed, independent of batch boundaries.
double angleFromSeed(uint64_t seed) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return double(z >> 11) * (1.0 / 9007199254740992.0) * 2.0 * M_PI;
}

}  // namespace

uint32_t HemicubeSource::maxResolution(const vk::Context& ctx) {
  return ctx.props.limits.maxImageDimension2D & ~1u;
}

HemicubeSource::HemicubeSource(const vk::Context& ctx, const Geometry& geometry, const HemicubeOptions& options)
    : ctx_(ctx), geo_(geometry), opt_(options), R_(options.resolution) {
  // Parsed first: a malformed RADIOSITY_FAULT_INJECT is reported before any device work.
  vk::FaultInjection fault = vk::faultInjectionFromEnvironment();
  if (R_ < 2 || R_ % 2 || R_ > maxResolution(ctx))
    throw InputError("hemicube resolution " + std::to_string(R_) + " is not an even number in [2, " +
                     std::to_string(maxResolution(ctx)) + "] (the device's image limit)");
  const uint32_t numElements = uint32_t(geo_.elements.size());
  BatchLimits limits;
  limits.resolution = R_;
  limits.elements = numElements;
  limits.itemBudgetBytes = opt_.itemBudgetBytes;
  limits.deviceLocalHeap = vk::largestDeviceLocalHeap(ctx);
  limits.maxImageArrayLayers = ctx.props.limits.maxImageArrayLayers;
  limits.maxRowsForBuffers = vk::FormFactorKernels::maxShootersFor(ctx, numElements);
  limits.requested = opt_.batch;
  batch_ = hemicubeBatch(limits);
  weights_ = fixedPointWeights(int(R_));
  const uint32_t layers = 5 * batch_;

  faces_ = vk::createBuffer(ctx, sizeof(gpu::FaceProjection) * layers, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                            vk::Memory::Upload);
  HemicubeMeshOptions mo;
  mo.skirtWidth = opt_.skirtWidth * geo_.diagonal;
  mo.cull = opt_.cull;
  mo.clusterTriangles = opt_.clusterTriangles;
  mo.backfaceCull = opt_.backfaceCull;
  mo.indexed = opt_.indexed;
  mo.patchDraw = opt_.patchDraw;
  mo.cullCommandBytes = opt_.cullCommandBytes;
  mo.occlusionCull = opt_.occlusionCull;
  mo.resolution = R_;
  mesh_ = std::make_unique<HemicubeMesh>(ctx, geo_, mo, layers, faces_);
  if (opt_.cull && ctx.indirectCulling) times_["cull_setup"] = mesh_->cullSetupSeconds();

  items_img_ = vk::createImage(ctx, VK_FORMAT_R32_UINT, R_, R_, layers,
                               VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_STORAGE_BIT |
                                   VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                               VK_IMAGE_ASPECT_COLOR_BIT);
  depth_ = vk::createImage(ctx, VK_FORMAT_D32_SFLOAT, R_, R_, layers, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                           VK_IMAGE_ASPECT_DEPTH_BIT);
  if (opt_.cpuAccumulate || opt_.keepItems)
    itemReadback_ = vk::createBuffer(ctx, vk::imageBytes(VK_FORMAT_R32_UINT, R_, R_, layers),
                                     VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::Memory::Readback);

  createPipelines();
  submission_ = vk::createSubmission(ctx);
  timestamps_ = vk::createTimestamps(ctx, kMarks);
  flushEvery_ = opt_.flushEvery.value_or(ctx.props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ? 4 : 0);
  if (flushEvery_ && batch_ > flushEvery_) flushMarks_ = vk::createTimestamps(ctx, (batch_ - 1) / flushEvery_);
  // The device sums a shooter's samples where they share a submission and the fixed-point
  // kernels compact the rows (the float kernels and the CPU path average on the host).
  const bool sumOnDevice = opt_.samples > 1 && batch_ >= opt_.samples && !opt_.cpuAccumulate && !opt_.floatAccumulate;
  kernels_ = std::make_unique<vk::FormFactorKernels>(
      ctx, R_, numElements, batch_, items_img_.view, weights_,
      opt_.floatAccumulate ? vk::Accumulation::Float : vk::Accumulation::FixedPoint, sumOnDevice ? opt_.samples : 1);

  vk::begin(ctx, submission_);
  vk::initLayout(submission_.cmd, items_img_, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL);
  vk::initLayout(submission_.cmd, depth_, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL);
  vk::submitAndWait(ctx, submission_);
  submission_.fault = std::move(fault);  // armed now: it counts the batches' submissions
}

void HemicubeSource::createPipelines() {
  // The patch draw's pipeline only where some patch is drawn whole: elsewhere the plain one.
  const bool patches = mesh_->patchDrawCount() > 0;
  std::vector<VkDescriptorType> types(patches ? 2 : 1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
  set_ = vk::createDescriptorSet(ctx_, types, VK_SHADER_STAGE_VERTEX_BIT);
  vk::writeBuffer(ctx_, set_, 0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, faces_);
  if (patches) vk::writeBuffer(ctx_, set_, 1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, mesh_->patchDraws());
  layout_ = vk::createPipelineLayout(ctx_, set_.layout, 0, 0);
  ItemShaders shaders{k_hemicube_vert,      sizeof(k_hemicube_vert), k_hemicube_skirt_vert,
                      sizeof(k_hemicube_skirt_vert), k_hemicube_frag, sizeof(k_hemicube_frag)};
  if (patches) {
    shaders.tri = k_hemicube_patch_vert;
    shaders.triBytes = sizeof(k_hemicube_patch_vert);
    shaders.triFrag = k_hemicube_patch_frag;
    shaders.triFragBytes = sizeof(k_hemicube_patch_frag);
  }
  ItemPipelines p = createItemPipelines(ctx_, layout_, shaders);
  pipeline_ = std::move(p.triangles);
  skirtPipeline_ = std::move(p.skirts);
}

// Submissions wait for their fence, but a throw between submit and wait can leave one running.
HemicubeSource::~HemicubeSource() { vkDeviceWaitIdle(ctx_.device); }

size_t HemicubeSource::deviceBytes() const {
  return mesh_->deviceBytes() + faces_.size + itemReadback_.size +
         2 * vk::imageBytes(VK_FORMAT_R32_UINT, R_, R_, 5 * batch_) + kernels_->deviceBytes();
}

Counters HemicubeSource::counters() const {
  return {{"triangles_drawn", trianglesDrawn_}, {"triangles_unculled", trianglesUnculled_},
          {"draw_commands", drawCommands_}, {"patches_drawn_whole", mesh_->patchDrawCount()},
          {"clusters_occluded", clustersOccluded_}};
}

HemicubeFrame HemicubeSource::frameFor(const ShooterRequest& r, uint32_t sample) const {
  const Patch& p = geo_.patches[r.patch];
  glm::dvec3 at = shootingPoint_.empty() ? p.centroid : shootingPoint_[r.patch];
  const bool grid = opt_.samples > 1 && (partlyHidden_.empty() || !partlyHidden_[r.patch]);
  if (grid) {
    // Cell centres of an mu x mv grid over the patch's parameter square, the first `samples`.
    uint32_t mu = uint32_t(std::ceil(std::sqrt(double(opt_.samples))));
    uint32_t mv = (opt_.samples + mu - 1) / mu;
    double u = (sample % mu + 0.5) / mu, v = (sample / mu + 0.5) / mv;
    const glm::dvec3* c = p.corner;
    if (p.cornerCount == 4) {
      at = (1 - u) * (1 - v) * c[0] + u * (1 - v) * c[1] + u * v * c[2] + (1 - u) * v * c[3];
    } else {  // square to triangle, area-preserving
      double su = std::sqrt(u);
      at = (1 - su) * c[0] + su * (1 - v) * c[1] + su * v * c[2];
    }
  }
  return makeFrame(at, p.normal, opt_.offset * geo_.diagonal, angleFromSeed(r.seed * 1024 + sample));
}

void HemicubeSource::computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) {
  const uint32_t S = opt_.samples;
  std::vector<HemicubeFrame> frames;
  frames.reserve(shooters.size() * S);
  for (const ShooterRequest& r : shooters)
    for (uint32_t k = 0; k < S; ++k) frames.push_back(frameFor(r, k));
  const bool onHost = S > 1 && !deviceSumsSamples();
  std::vector<SparseRow> sampleRows(onHost ? frames.size() : 0);
  std::span<SparseRow> out = onHost ? std::span<SparseRow>(sampleRows) : rows;
  const uint32_t perRow = deviceSumsSamples() ? S : 1;  // hemicubes per row of `out`
  if (opt_.keepItems) items_.clear();
  // Submissions of at most batch_ hemicubes, fewer where the measured time per hemicube says a
  // full batch would run longer than opt_.submissionSeconds. Each hemicube's row depends only
  // on its own frame, so where the batch is cut changes no result.
  for (size_t first = 0; first < frames.size();) {
    size_t cap = hemicubesPerSubmission(batch_, perRow, secondsPerHemicube_, opt_.submissionSeconds);
    size_t n = std::min(cap, frames.size() - first);
    renderBatch(std::span<const HemicubeFrame>(frames).subspan(first, n), out.subspan(first / perRow, n / perRow));
    first += n;
  }
  if (onHost) averageSamples(sampleRows, rows);
}

void HemicubeSource::averageSamples(std::span<const SparseRow> sampleRows, std::span<SparseRow> rows) const {
  // A dense sum over the elements a shooter's S rows touch. The device path
  // (ff_compact_samples.comp) gives the same bits.
  const uint32_t S = opt_.samples;
  std::vector<double> dense(geo_.elements.size(), 0.0);
  for (size_t s = 0; s < rows.size(); ++s) {
    std::vector<uint32_t> touched;
    for (uint32_t k = 0; k < S; ++k) {
      const SparseRow& r = sampleRows[s * S + k];
      for (size_t i = 0; i < r.element.size(); ++i) {
        if (dense[r.element[i]] == 0.0) touched.push_back(r.element[i]);
        dense[r.element[i]] += r.factor[i];
      }
    }
    std::sort(touched.begin(), touched.end());
    SparseRow& row = rows[s];
    row.element = touched;
    row.factor.resize(touched.size());
    for (size_t i = 0; i < touched.size(); ++i) {
      row.factor[i] = float(dense[touched[i]] / S);
      dense[touched[i]] = 0.0;
    }
  }
}

void HemicubeSource::writeFaces(std::span<const HemicubeFrame> frames) {
  auto* faces = static_cast<gpu::FaceProjection*>(faces_.mapped);
  for (size_t s = 0; s < frames.size(); ++s) {
    auto proj = faceProjections(frames[s], opt_.nearPlane * geo_.diagonal);
    std::copy(proj.begin(), proj.end(), faces + 5 * s);
    for (uint32_t k = 0; k < 5; ++k) mesh_->placeOccluders(uint32_t(5 * s + k), proj[k]);
  }
}

void HemicubeSource::recordRaster(VkCommandBuffer cmd, uint32_t n) {
  beginItemRendering(cmd, items_img_, depth_, R_, 5 * n);
  // Instance i draws face i % 5 of hemicube i / 5 into layer i: the top faces R x R, the side
  // faces R x R/2 (their upper halves).
  HemicubeMesh::ViewGroup groups[2] = {{{0, 0, float(R_), float(R_), 0, 1}, {{0, 0}, {R_, R_}}, {}},
                                       {{0, 0, float(R_), float(R_ / 2), 0, 1}, {{0, 0}, {R_, R_ / 2}}, {}}};
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_.set, 0, nullptr);
  // Runs of flushEvery_ hemicubes (all n without flushes), each flushed before the next is drawn.
  const uint32_t run = flushMarks_.enabled ? flushEvery_ : n;
  for (uint32_t first = 0, mark = 0; first < n; first += run) {
    for (HemicubeMesh::ViewGroup& g : groups) g.views.clear();
    for (uint32_t i = 5 * first; i < 5 * std::min(n, first + run); ++i) groups[i % 5 == 0 ? 0 : 1].views.push_back(i);
    mesh_->draw(cmd, pipeline_, skirtPipeline_, groups);
    if (first + run < n) {
      vk::write(cmd, flushMarks_, mark++, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);
      ++rasterFlushes_;
    }
  }
  vkCmdEndRendering(cmd);
}

void HemicubeSource::renderBatch(std::span<const HemicubeFrame> frames, std::span<SparseRow> rows) {
  const uint32_t n = uint32_t(frames.size());
  writeFaces(frames);
  VkCommandBuffer cmd = submission_.cmd;
  vk::begin(ctx_, submission_);
  vk::reset(cmd, timestamps_);
  vk::reset(cmd, flushMarks_);
  // The previous batch's kernels and copies read these images; wait for them before clearing.
  vk::barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT |
                       VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
              VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
              VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT |
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
              VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
  vk::write(cmd, timestamps_, kStart, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
  mesh_->cull(cmd, 5 * n);
  vk::write(cmd, timestamps_, kCulled, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
  recordRaster(cmd, n);
  vk::write(cmd, timestamps_, kRastered, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);

  if (!opt_.cpuAccumulate) kernels_->record(cmd, n, &timestamps_, kAccumulated);
  if (opt_.cpuAccumulate || opt_.keepItems) {
    vk::barrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    vk::copyImageToBuffer(cmd, items_img_, 5 * n, itemReadback_);
    if (opt_.cpuAccumulate) {
      vk::write(cmd, timestamps_, kAccumulated, VK_PIPELINE_STAGE_TRANSFER_BIT);
      vk::write(cmd, timestamps_, kCompacted, VK_PIPELINE_STAGE_TRANSFER_BIT);
    }
  }
  submit(n);
  const double t1 = now();
  readItems(n, rows, t1);
  if (!opt_.cpuAccumulate) {
    kernels_->readRows(rows);
    times_["readback_cpu"] += now() - t1;
  }
  hemicubes_ += n;
}

void HemicubeSource::submit(uint32_t n) {
  const double t0 = now();
  vk::submitAndWait(ctx_, submission_);  // where RADIOSITY_FAULT_INJECT strikes
  const double t1 = now();
  ++submissions_;
  times_["device_wait"] += t1 - t0;
  longestSubmission_ = std::max(longestSubmission_, t1 - t0);
  const double perHemicube = (t1 - t0) / n;
  secondsPerHemicube_ = secondsPerHemicube_ > 0.0 ? 0.5 * (secondsPerHemicube_ + perHemicube) : perHemicube;
  std::vector<double> iv = vk::intervals(ctx_, timestamps_);  // iv[m - 1]: the interval ending at mark m
  if (mesh_->culling()) times_["cull_gpu"] += iv[kCulled - 1];
  times_["raster_gpu"] += iv[kRastered - 1];
  if (opt_.cpuAccumulate) {
    times_["readback_gpu"] += iv[kAccumulated - 1];
  } else {
    times_["accumulate_gpu"] += iv[kAccumulated - 1];
    times_["compact_gpu"] += iv[kCompacted - 1];
  }
  trianglesUnculled_ += uint64_t(5) * n * mesh_->trianglesPerView();
  trianglesDrawn_ += mesh_->trianglesDrawn(5 * n);
  drawCommands_ += mesh_->drawCommands(5 * n);
  clustersOccluded_ += mesh_->clustersOccluded();
}

void HemicubeSource::readItems(uint32_t n, std::span<SparseRow> rows, double since) {
  if (!opt_.cpuAccumulate && !opt_.keepItems) return;
  vk::invalidate(ctx_, itemReadback_);
  const auto* src = static_cast<const uint32_t*>(itemReadback_.mapped);
  if (opt_.keepItems) items_.insert(items_.end(), src, src + size_t(5) * n * R_ * R_);
  if (!opt_.cpuAccumulate) return;
  const size_t N = geo_.elements.size();
  for (uint32_t s = 0; s < n; ++s) {
    dense_.assign(N, 0);
    accumulateItemBuffer(src + size_t(5) * s * R_ * R_, int(R_), weights_, dense_);
    SparseRow& row = rows[s];
    row.element.clear();
    row.factor.clear();
    for (size_t e = 0; e < N; ++e)
      if (dense_[e]) {
        row.element.push_back(uint32_t(e));
        row.factor.push_back(float(double(dense_[e]) / kFixedPointOne));
      }
  }
  times_["accumulate_cpu"] += now() - since;
}

}  // namespace rad
