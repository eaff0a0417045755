#include "hemicube_source.h"
#include "base/clock.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "formfactor/hemicube.h"
#include "hemicube_frag.spv.h"
#include "hemicube_skirt_vert.spv.h"
#include "hemicube_vert.spv.h"
#include "shaders/raster_layout.h"
#include "vk_check.h"

namespace rad {

namespace {

struct Vertex {
  float x, y, z;
  uint32_t element;
};

struct SkirtVertex {
  float x, y, z;
  uint32_t element;
  glm::vec4 front, side;
};

// splitmix64: a well-mixed angle from each request's seed, independent of batch boundaries.
double angleFromSeed(uint64_t seed) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return double(z >> 11) * (1.0 / 9007199254740992.0) * 2.0 * M_PI;
}

}  // namespace

static_assert(RASTER_NO_ELEMENT == kNoElement, "item-buffer sentinel differs between C++ and GLSL");

uint32_t hemicubesPerSubmission(uint32_t batch, double secondsPerHemicube, double targetSeconds, uint32_t probe) {
  batch = std::max(batch, 1u);
  if (!(secondsPerHemicube > 0.0) || !std::isfinite(secondsPerHemicube))
    return std::clamp(probe, 1u, batch);
  double n = std::floor(targetSeconds / secondsPerHemicube);
  if (!(n >= 1.0)) return 1;  // one hemicube alone is over the target: it cannot be split further
  return n >= double(batch) ? batch : uint32_t(n);
}

std::vector<Skirt> hemicubeSkirts(const Geometry& g, double depth) {
  // Boundary edges: used by one element only (a surface's elements share its grid vertices,
  // surfaces share none), directed as their element runs (counter-clockwise).
  struct Edge {
    uint32_t a, b, element;
  };
  std::unordered_map<uint64_t, std::pair<uint32_t, Edge>> uses;  // key (min, max)
  for (uint32_t e = 0; e < g.elements.size(); ++e) {
    const Element& el = g.elements[e];
    if (!(el.area > 0.0)) continue;
    for (uint32_t k = 0; k < el.vertexCount; ++k) {
      uint32_t a = el.vertex[k], b = el.vertex[(k + 1) % el.vertexCount];
      uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      ++uses.try_emplace(key, 0u, Edge{a, b, e}).first->second.first;
    }
  }
  std::vector<Edge> edges;
  for (const auto& [key, use] : uses)
    if (use.first == 1) edges.push_back(use.second);
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  // Straight runs: an edge continues the one ending where it starts when that vertex has one
  // boundary edge in and one out, the two are collinear and their elements face alike. One
  // skirt per run (a quad has four); it counts for the element in the middle of the run, which
  // misplaces along the edge only the few pixels that the skirt catches.
  std::unordered_map<uint32_t, std::vector<uint32_t>> from, to;
  for (uint32_t i = 0; i < edges.size(); ++i) {
    from[edges[i].a].push_back(i);
    to[edges[i].b].push_back(i);
  }
  auto next = [&](uint32_t i) -> int64_t {
    auto f = from.find(edges[i].b);
    if (f == from.end() || f->second.size() != 1 || to[edges[i].b].size() != 1) return -1;
    const Edge &x = edges[i], &y = edges[f->second[0]];
    glm::dvec3 dx = g.vertices[x.b] - g.vertices[x.a], dy = g.vertices[y.b] - g.vertices[y.a];
    bool straight = glm::dot(dx, dy) > 0 && glm::length(glm::cross(dx, dy)) <= 1e-9 * glm::length(dx) * glm::length(dy);
    bool alike = glm::dot(g.elements[x.element].normal, g.elements[y.element].normal) > 0.999;
    return straight && alike ? int64_t(f->second[0]) : -1;
  };
  std::vector<int64_t> succ(edges.size());
  std::vector<bool> hasPrev(edges.size(), false), used(edges.size(), false);
  for (uint32_t i = 0; i < edges.size(); ++i)
    if ((succ[i] = next(i)) >= 0) hasPrev[size_t(succ[i])] = true;
  std::vector<Skirt> out;
  // Skirts are at most a tenth of the smallest element along their run wide, so that a tiny
  // surface is not hidden behind its own, and at most 400 times as long as wide: long thin
  // skirts are rasterized with gaps of their own (lavapipe leaked again at about 1000:1).
  auto emit = [&](uint32_t first) -> int64_t {  // returns the edge after the run, or -1
    std::vector<uint32_t> run;
    double length = 0.0, w = depth;
    int64_t i = first;
    for (; i >= 0 && !used[size_t(i)]; i = succ[size_t(i)]) {
      const Edge& e = edges[size_t(i)];
      double l = glm::distance(g.vertices[e.a], g.vertices[e.b]);
      double wi = std::min(w, 0.1 * std::sqrt(g.elements[e.element].area));
      if (!run.empty() && length + l > 400.0 * wi) break;
      used[size_t(i)] = true;
      run.push_back(uint32_t(i));
      length += l;
      w = wi;
    }
    glm::dvec3 n(0.0);
    for (uint32_t k : run) n += g.elements[edges[k].element].normal;
    const glm::dvec3 &a = g.vertices[edges[run.front()].a], &b = g.vertices[edges[run.back()].b];
    glm::dvec3 in = glm::cross(n, b - a);
    if (glm::length(in) > 0 && glm::length(n) > 0) {
      n = glm::normalize(n);
      in = glm::normalize(in);
      // Slanted 45 degrees in under its own surface (the interior is to the left of a
      // counter-clockwise edge: n x edge), so it is never coplanar with a neighbour meeting it
      // at a right angle, and straddling the edge, so the seam lies inside the skirt, not on an
      // edge of it; overhanging both ends, so that the skirts along an edge and around a corner
      // overlap.
      glm::dvec3 slant = glm::normalize(in - n);
      glm::dvec3 along = w * glm::normalize(b - a), a0 = a - along, b0 = b + along;
      out.push_back({{a0 - w * slant, b0 - w * slant, b0 + w * slant, a0 + w * slant},
                     edges[run[run.size() / 2]].element,
                     glm::dvec4(n, -glm::dot(n, a)),
                     glm::dvec4(in, -glm::dot(in, a))});
    }
    return i >= 0 && !used[size_t(i)] ? i : -1;
  };
  for (uint32_t i = 0; i < edges.size(); ++i)
    if (!hasPrev[i])
      for (int64_t at = i; at >= 0;) at = emit(uint32_t(at));
  for (uint32_t i = 0; i < edges.size(); ++i)  // loops with no start (none in practice)
    for (int64_t at = i; at >= 0 && !used[size_t(at)];) at = emit(uint32_t(at));
  return out;
}

FaultInjection parseFaultInjection(const char* spec) {
  FaultInjection f;
  if (!spec || !*spec) return f;
  f.spec = spec;
  const std::string text = spec;
  const struct {
    const char* key;
    VkResult result;
  } kinds[] = {{"device_lost_after_batches=", VK_ERROR_DEVICE_LOST},
               {"out_of_device_memory_after_batches=", VK_ERROR_OUT_OF_DEVICE_MEMORY}};
  for (const auto& k : kinds) {
    const std::string key = k.key;
    if (text.rfind(key, 0) != 0) continue;
    const std::string number = text.substr(key.size());
    if (!number.empty() && number.size() < 18 && number.find_first_not_of("0123456789") == std::string::npos) {
      f.afterSubmissions = std::stoll(number);
      f.result = k.result;
      return f;
    }
  }
  throw RuntimeError("RADIOSITY_FAULT_INJECT: expected device_lost_after_batches=N or "
                     "out_of_device_memory_after_batches=N, got '" + text + "'");
}

uint32_t HemicubeSource::maxResolution(const vk::Context& ctx) {
  return ctx.props.limits.maxImageDimension2D & ~1u;
}

HemicubeSource::HemicubeSource(const vk::Context& ctx, const Geometry& geometry, const HemicubeOptions& options)
    : ctx_(ctx), geo_(geometry), opt_(options), R_(options.resolution),
      fault_(parseFaultInjection(std::getenv("RADIOSITY_FAULT_INJECT"))) {
  if (R_ < 2 || R_ % 2 || R_ > maxResolution(ctx))
    throw InputError("hemicube resolution " + std::to_string(R_) + " is not an even number in [2, " +
                     std::to_string(maxResolution(ctx)) + "] (the device's image limit)");
  const uint32_t numElements = uint32_t(geo_.elements.size());
  // Batch: as many hemicubes as the item-buffer budget, the layer limit and the row buffers allow.
  uint64_t perShooter = uint64_t(R_) * R_ * 5 * 8;
  uint32_t fit = uint32_t(std::max<uint64_t>(1, opt_.itemBudgetBytes / perShooter));
  // Dense rows and their compact pairs take 16 bytes per element per shooter: at most half
  // of the largest device-local heap.
  const uint64_t heap = vk::largestDeviceLocalHeap(ctx);
  uint32_t memoryFit = heap ? uint32_t(std::clamp<uint64_t>(heap / 2 / (16 * uint64_t(std::max(numElements, 1u))), 1, 65535)) : 65535;
  fit = std::min({fit, ctx.props.limits.maxImageArrayLayers / 5, vk::FormFactorKernels::maxShootersFor(ctx, numElements),
                  memoryFit, opt_.batch ? opt_.batch : 32u});
  batch_ = std::max(fit, 1u);
  weights_ = fixedPointWeights(int(R_));

  std::vector<Vertex> verts;
  verts.reserve(geo_.triangleCount() * 3);
  for (size_t t = 0; t < geo_.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3& p = geo_.vertices[geo_.triangles[3 * t + k]];
      verts.push_back({float(p.x), float(p.y), float(p.z), geo_.triangleElement[t]});
    }
  vertexCount_ = uint32_t(verts.size());
  vertices_ = vk::uploadBuffer(ctx, verts.data(), verts.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  std::vector<SkirtVertex> skirtVerts;
  if (opt_.skirtDepth > 0)
    for (const Skirt& q : hemicubeSkirts(geo_, opt_.skirtDepth * geo_.diagonal))
      for (int k : {0, 1, 2, 0, 2, 3})
        skirtVerts.push_back({float(q.corner[k].x), float(q.corner[k].y), float(q.corner[k].z), q.element,
                              glm::vec4(q.front), glm::vec4(q.side)});
  skirtVertexCount_ = uint32_t(skirtVerts.size());
  if (skirtVertexCount_)
    skirtVertices_ = vk::uploadBuffer(ctx, skirtVerts.data(), skirtVerts.size() * sizeof(SkirtVertex),
                                      VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  faces_ = vk::createBuffer(ctx, sizeof(gpu::FaceProjection) * 5 * batch_, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                            vk::Memory::Upload);
  static_assert(sizeof(gpu::FaceProjection) == sizeof(gpu::CullView), "face projections double as cull views");
  if (opt_.cull && ctx.indirectCulling) {
    const double tCull = now();
    // Two lists, the triangles and the skirts, each cut into clusters at surface boundaries (a
    // cluster spanning a floor and a wall would have a box that most faces see). Clusters grow
    // past clusterTriangles where a list's draw commands for a batch (16 bytes per face and
    // cluster) would pass cullCommandBytes or the device's indirect draw count.
    const uint64_t fit = std::min<uint64_t>(ctx.props.limits.maxDrawIndirectCount,
                                            opt_.cullCommandBytes / (uint64_t(5) * batch_ * sizeof(gpu::DrawCommand)));
    auto clustersFitting = [&](std::span<const glm::vec3> pos, std::span<const uint32_t> group,
                               std::vector<gpu::CullCluster>& out) {
      for (uint64_t per = opt_.clusterTriangles; per <= 2 * group.size() + opt_.clusterTriangles; per *= 2) {
        out = vk::makeClusters(pos, group, uint32_t(std::min<uint64_t>(per, 1u << 30)));
        if (out.size() <= fit) return true;
      }
      return false;  // more surfaces than draws fit
    };
    std::vector<std::vector<gpu::CullCluster>> lists(2);
    std::vector<glm::vec3> pos;
    std::vector<uint32_t> group;
    pos.reserve(verts.size());
    for (const Vertex& v : verts) pos.push_back({v.x, v.y, v.z});
    for (size_t t = 0; t < geo_.triangleCount(); ++t) group.push_back(geo_.elements[geo_.triangleElement[t]].surface);
    bool fits = clustersFitting(pos, group, lists[kTriangleList]);
    pos.clear();
    group.clear();
    for (size_t i = 0; i < skirtVerts.size(); ++i) {
      pos.push_back({skirtVerts[i].x, skirtVerts[i].y, skirtVerts[i].z});
      if (i % 3 == 0) group.push_back(geo_.elements[skirtVerts[i].element].surface);
    }
    fits = fits && clustersFitting(pos, group, lists[kSkirtList]);
    if (fits) culler_ = std::make_unique<vk::ClusterCuller>(ctx, lists, 5 * batch_, faces_);
    times_["cull_setup"] = now() - tCull;  // host: clusters, their upload, the pipeline
  }
  const uint32_t layers = 5 * batch_;
  items_img_ = vk::createImage(ctx, VK_FORMAT_R32_UINT, R_, R_, layers,
                               VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_STORAGE_BIT |
                                   VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                               VK_IMAGE_ASPECT_COLOR_BIT);
  depth_ = vk::createImage(ctx, VK_FORMAT_D32_SFLOAT, R_, R_, layers, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                           VK_IMAGE_ASPECT_DEPTH_BIT);
  if (opt_.cpuAccumulate || opt_.keepItems)
    itemReadback_ = vk::createBuffer(ctx, vk::imageBytes(VK_FORMAT_R32_UINT, R_, R_, layers),
                                     VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::Memory::Readback);

  set_ = vk::createDescriptorSet(ctx, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, VK_SHADER_STAGE_VERTEX_BIT);
  vk::writeBuffer(ctx, set_, 0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, faces_);
  layout_ = vk::createPipelineLayout(ctx, set_.layout, 0, 0);
  vk::GraphicsPipelineDesc d;
  d.vertCode = k_hemicube_vert;
  d.vertBytes = sizeof(k_hemicube_vert);
  d.fragCode = k_hemicube_frag;
  d.fragBytes = sizeof(k_hemicube_frag);
  d.attributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32_UINT, 12}};
  d.stride = sizeof(Vertex);
  d.viewports = 2;
  d.colorFormat = VK_FORMAT_R32_UINT;
  pipeline_ = vk::createGraphicsPipeline(ctx, layout_, d);
  d.vertCode = k_hemicube_skirt_vert;
  d.vertBytes = sizeof(k_hemicube_skirt_vert);
  d.attributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                  {1, 0, VK_FORMAT_R32_UINT, 12},
                  {2, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 16},
                  {3, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 32}};
  d.stride = sizeof(SkirtVertex);
  skirtPipeline_ = vk::createGraphicsPipeline(ctx, layout_, d);

  submission_ = vk::createSubmission(ctx);
  timestamps_ = vk::createTimestamps(ctx, 5);
  kernels_ = std::make_unique<vk::FormFactorKernels>(
      ctx, R_, numElements, batch_, items_img_.view, weights_,
      opt_.floatAccumulate ? vk::Accumulation::Float : vk::Accumulation::FixedPoint);

  vk::begin(ctx, submission_);
  vk::initLayout(submission_.cmd, items_img_, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL);
  vk::initLayout(submission_.cmd, depth_, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL);
  vk::submitAndWait(ctx, submission_);
}

HemicubeSource::~HemicubeSource() {
  vkDeviceWaitIdle(ctx_.device);
  kernels_.reset();
  culler_.reset();
  vk::destroy(ctx_, timestamps_);
  vk::destroy(ctx_, submission_);
  vkDestroyPipeline(ctx_.device, pipeline_, nullptr);
  vkDestroyPipeline(ctx_.device, skirtPipeline_, nullptr);
  vkDestroyPipelineLayout(ctx_.device, layout_, nullptr);
  vk::destroy(ctx_, set_);
  vk::destroy(ctx_, items_img_);
  vk::destroy(ctx_, depth_);
  vk::destroy(ctx_, vertices_);
  vk::destroy(ctx_, skirtVertices_);
  vk::destroy(ctx_, faces_);
  vk::destroy(ctx_, itemReadback_);
}

size_t HemicubeSource::deviceBytes() const {
  return vertices_.size + skirtVertices_.size + faces_.size + itemReadback_.size +
         2 * vk::imageBytes(VK_FORMAT_R32_UINT, R_, R_, 5 * batch_) + kernels_->deviceBytes() +
         (culler_ ? culler_->deviceBytes() : 0);
}

Counters HemicubeSource::counters() const {
  return {{"triangles_drawn", trianglesDrawn_}, {"triangles_unculled", trianglesUnculled_}};
}

HemicubeFrame HemicubeSource::frameFor(const ShooterRequest& r, uint32_t sample) const {
  const Patch& p = geo_.patches[r.patch];
  glm::dvec3 at = p.centroid;
  if (opt_.samples > 1) {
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
  std::vector<SparseRow> sampleRows(S > 1 ? frames.size() : 0);
  std::span<SparseRow> out = S > 1 ? std::span<SparseRow>(sampleRows) : rows;
  if (opt_.keepItems) items_.clear();
  // Submissions of at most batch_ hemicubes, fewer where the measured time per hemicube says a
  // full batch would run longer than opt_.submissionSeconds. Each hemicube's row depends only
  // on its own frame, so where the batch is cut changes no result.
  for (size_t first = 0; first < frames.size();) {
    size_t cap = hemicubesPerSubmission(batch_, secondsPerHemicube_, opt_.submissionSeconds);
    size_t n = std::min(cap, frames.size() - first);
    renderBatch(std::span<const HemicubeFrame>(frames).subspan(first, n), out.subspan(first, n));
    first += n;
  }
  if (S == 1) return;
  // Average each shooter's S rows: a dense sum over the elements they touch.
  std::vector<double> dense(geo_.elements.size(), 0.0);
  for (size_t s = 0; s < shooters.size(); ++s) {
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

void HemicubeSource::renderBatch(std::span<const HemicubeFrame> frames, std::span<SparseRow> rows) {
  const uint32_t n = uint32_t(frames.size());
  auto* faces = static_cast<gpu::FaceProjection*>(faces_.mapped);
  for (uint32_t s = 0; s < n; ++s) {
    auto proj = faceProjections(frames[s], opt_.nearPlane * geo_.diagonal);
    for (int f = 0; f < 5; ++f)
      faces[5 * s + f] = {proj[f].eyeNear, proj[f].x, proj[f].y, proj[f].w};
  }

  VkCommandBuffer cmd = submission_.cmd;
  vk::begin(ctx_, submission_);
  vk::reset(cmd, timestamps_);
  // The previous batch's kernels and copies read these images; wait for them before clearing.
  vk::barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT |
                       VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
              VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
              VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT |
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
              VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
  vk::write(cmd, timestamps_, 0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
  if (culler_) culler_->record(cmd, 5 * n);
  vk::write(cmd, timestamps_, 1, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);

  VkRenderingAttachmentInfo color{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  color.imageView = items_img_.view;
  color.imageLayout = VK_IMAGE_LAYOUT_GENERAL;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  color.clearValue.color.uint32[0] = kNoElement;
  VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  depth.imageView = depth_.view;
  depth.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
  depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  depth.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  depth.clearValue.depthStencil.depth = 0.0f;  // reverse-Z: 0 is infinitely far
  VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
  ri.renderArea = {{0, 0}, {R_, R_}};
  ri.layerCount = 5 * n;
  ri.colorAttachmentCount = 1;
  ri.pColorAttachments = &color;
  ri.pDepthAttachment = &depth;
  vkCmdBeginRendering(cmd, &ri);
  VkViewport vps[2] = {{0, 0, float(R_), float(R_), 0, 1}, {0, 0, float(R_), float(R_ / 2), 0, 1}};
  VkRect2D sc[2] = {{{0, 0}, {R_, R_}}, {{0, 0}, {R_, R_ / 2}}};
  vkCmdSetViewport(cmd, 0, 2, vps);
  vkCmdSetScissor(cmd, 0, 2, sc);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_.set, 0, nullptr);
  VkDeviceSize offset = 0;
  // Instance i draws face i % 5 of hemicube i / 5 into layer i: all of them in one instanced
  // draw, or with culling one indirect draw per face of the clusters it may see. Either way a
  // layer receives its triangles in vertex-buffer order.
  auto drawAll = [&](VkPipeline pipeline, const vk::Buffer& vertices, uint32_t vertexCount, size_t list) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
    vkCmdBindVertexBuffers(cmd, 0, 1, &vertices.buffer, &offset);
    if (culler_)
      for (uint32_t v = 0; v < 5 * n; ++v) culler_->draw(cmd, list, v);
    else
      vkCmdDraw(cmd, vertexCount, 5 * n, 0, 0);
  };
  // Skirts first: the first drawn of two coincident triangles wins.
  if (skirtVertexCount_) drawAll(skirtPipeline_, skirtVertices_, skirtVertexCount_, kSkirtList);
  drawAll(pipeline_, vertices_, vertexCount_, kTriangleList);
  vkCmdEndRendering(cmd);
  vk::write(cmd, timestamps_, 2, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);

  const bool readItems = opt_.cpuAccumulate || opt_.keepItems;
  if (!opt_.cpuAccumulate) kernels_->record(cmd, n, &timestamps_, 3);
  if (readItems) {
    vk::barrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    vk::copyImageToBuffer(cmd, items_img_, 5 * n, itemReadback_);
    if (opt_.cpuAccumulate) {
      vk::write(cmd, timestamps_, 3, VK_PIPELINE_STAGE_TRANSFER_BIT);
      vk::write(cmd, timestamps_, 4, VK_PIPELINE_STAGE_TRANSFER_BIT);
    }
  }
  if (fault_.afterSubmissions >= 0 && submissions_ >= uint64_t(fault_.afterSubmissions)) {
    vkEndCommandBuffer(cmd);  // recorded, never submitted
    throw vk::DeviceError(std::string("vkQueueSubmit failed with ") + vk::resultName(fault_.result) + ": " +
                              (fault_.result == VK_ERROR_DEVICE_LOST ? "device lost" : "out of device memory") +
                              " (injected by RADIOSITY_FAULT_INJECT=" + fault_.spec + ")",
                          fault_.result);
  }
  double t0 = now();
  vk::submitAndWait(ctx_, submission_);
  double t1 = now();
  ++submissions_;
  times_["device_wait"] += t1 - t0;
  longestSubmission_ = std::max(longestSubmission_, t1 - t0);
  const double perHemicube = (t1 - t0) / n;
  secondsPerHemicube_ = secondsPerHemicube_ > 0.0 ? 0.5 * (secondsPerHemicube_ + perHemicube) : perHemicube;
  std::vector<double> iv = vk::intervals(ctx_, timestamps_);
  if (culler_) times_["cull_gpu"] += iv[0];
  times_["raster_gpu"] += iv[1];
  if (opt_.cpuAccumulate) {
    times_["readback_gpu"] += iv[2];
  } else {
    times_["accumulate_gpu"] += iv[2];
    times_["compact_gpu"] += iv[3];
  }
  const uint64_t all = uint64_t(5) * n * (geo_.triangleCount() + skirtVertexCount_ / 3);
  trianglesUnculled_ += all;
  trianglesDrawn_ += culler_ ? culler_->trianglesKept(kTriangleList) + culler_->trianglesKept(kSkirtList) : all;

  if (readItems) {
    vk::invalidate(ctx_, itemReadback_);
    const auto* src = static_cast<const uint32_t*>(itemReadback_.mapped);
    if (opt_.keepItems) items_.insert(items_.end(), src, src + size_t(5) * n * R_ * R_);
    if (opt_.cpuAccumulate) {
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
      times_["accumulate_cpu"] += now() - t1;
    }
  }
  if (!opt_.cpuAccumulate) {
    kernels_->readRows(n, rows);
    times_["readback_cpu"] += now() - t1;
  }
  hemicubes_ += n;
}

}  // namespace rad
