#include "audit.h"
#include "base/clock.h"
#include "base/parallel.h"

#include "bake.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <limits>
#include <memory>
#include <thread>

#include <glm/geometric.hpp>

#include "context.h"
#include "formfactor/embree_scene.h"
#include "formfactor/hidden_elements.h"
#include "base/error.h"
#include "mesh/geometry.h"
#include "formfactor/hemicube.h"
#include "hemicube_source.h"
#include "output/output.h"
#include "vk_check.h"

namespace rad {

const char* toString(MismatchKind k) {
  switch (k) {
    case MismatchKind::Neighbour: return "neighbour";
    case MismatchKind::Other: return "other";
    case MismatchKind::RasterOnly: return "raster_only";
    case MismatchKind::RayOnly: return "ray_only";
    case MismatchKind::NearPlane: return "near_plane";
    case MismatchKind::Count: break;
  }
  return "?";
}

namespace {

constexpr size_t kKinds = size_t(MismatchKind::Count);

struct FaceCounts {
  uint64_t pixels = 0, mismatched = 0;
  double weight = 0.0;
  uint64_t kindPixels[kKinds] = {};
  double kindWeight[kKinds] = {};
  // (element, weight) of each mismatch other than between neighbours: the raster's element, or
  // the ray's where the raster has none (the leaks debug view).
  std::vector<std::pair<uint32_t, double>> harmful;
};

// One face of one hemicube: a ray from the eye through each pixel centre, along the direction
// the vertex shader's projection maps to that centre (solver/formfactor/hemicube.h): top face
// n + x t + y b; side face F + x X + z n, X = cross(-n, F), z = 1 - (2 row + 1)/R. The
// direction's component along the face's forward axis is 1, so the hit's t is its depth.
FaceCounts auditFace(const EmbreeScene& embree, const Geometry& geo, const HemicubeFrame& f, int face, int R,
                     const uint32_t* items, const std::vector<uint64_t>& weights, double nearPlane) {
  const glm::dvec3 forward[kHemicubeFaces] = {f.n, f.t, f.b, -f.t, -f.b};
  const glm::dvec3 F = forward[face];
  const glm::dvec3 X = face == 0 ? f.t : glm::cross(-f.n, F);
  const int rows = face == 0 ? R : R / 2;
  FaceCounts out;
  std::vector<WorldRay> rays(R);
  std::vector<uint32_t> hit(R);
  std::vector<float> dist(R);
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < R; ++col) {
      double x = -1.0 + (2.0 * col + 1.0) / R;
      glm::dvec3 d = face == 0 ? f.n + x * f.t + (-1.0 + (2.0 * row + 1.0) / R) * f.b
                               : F + x * X + (1.0 - (2.0 * row + 1.0) / R) * f.n;
      rays[col] = {f.eye, d, std::numeric_limits<double>::infinity()};
    }
    embree.firstHit(rays, hit, RayBatching::Packet16, dist);
    for (int col = 0; col < R; ++col) {
      const uint32_t raster = items[size_t(row) * R + col], ray = hit[col];
      const double w = double(weights[weightIndex(R, face, col, row)]) / kFixedPointOne;
      ++out.pixels;
      out.weight += w;
      if (raster == ray) continue;
      MismatchKind kind;
      if (dist[col] < nearPlane) kind = MismatchKind::NearPlane;
      else if (raster == kNoElement) kind = MismatchKind::RayOnly;
      else if (ray == kNoElement) kind = MismatchKind::RasterOnly;
      else if (raster < geo.elements.size() && geo.elements[raster].surface == geo.elements[ray].surface)
        kind = MismatchKind::Neighbour;
      else kind = MismatchKind::Other;
      ++out.mismatched;
      ++out.kindPixels[size_t(kind)];
      out.kindWeight[size_t(kind)] += w;
      if (kind != MismatchKind::Neighbour) out.harmful.push_back({raster != kNoElement ? raster : ray, w});
    }
  }
  return out;
}

nlohmann::json kindsJson(const uint64_t* pixels, const double* weight, uint64_t totalPixels, double totalWeight) {
  nlohmann::json j = nlohmann::json::object();
  for (size_t k = 0; k < kKinds; ++k)
    j[toString(MismatchKind(k))] = {{"pixels", pixels[k]},
                                    {"pixel_fraction", totalPixels ? double(pixels[k]) / totalPixels : 0.0},
                                    {"weight_fraction", totalWeight > 0 ? weight[k] / totalWeight : 0.0}};
  return j;
}

// The item buffers of each batch of shooters against Embree rays, face by face in parallel,
// summed per shooter into `shooters` (indexed as `requests`).
struct Sampled {
  double rasterSeconds = 0.0, raySeconds = 0.0;
};
Sampled auditShooters(HemicubeSource& source, const EmbreeScene& embree, const Geometry& geo,
                      const HemicubeOptions& ho, const std::vector<ShooterRequest>& requests,
                      std::vector<AuditShooter>& shooters, std::vector<double>& elementMismatch) {
  const size_t N = requests.size();
  const int R = int(ho.resolution);
  const double nearPlane = ho.nearPlane * geo.diagonal;
  const size_t layer = size_t(R) * R;
  Sampled time;
  const size_t chunk = std::max<size_t>(1, source.preferredBatch());
  for (size_t first = 0; first < N; first += chunk) {
    std::span<const ShooterRequest> batch(requests.data() + first, std::min(chunk, N - first));
    std::vector<SparseRow> rows(batch.size());
    double t = now();
    source.computeRows(batch, rows);
    time.rasterSeconds += now() - t;
    t = now();
    // The item buffers kept are those of the call's hemicubes, shooter by shooter, sample by
    // sample; if the call needed several submissions, only the last ones' are audited.
    const std::vector<uint32_t>& items = source.lastItems();
    const size_t frames = batch.size() * ho.samples, kept = std::min(frames, items.size() / (5 * layer));
    std::vector<FaceCounts> counts(kept * kHemicubeFaces);
    parallelFor(counts.size(), [&](size_t task) {
      const size_t h = task / kHemicubeFaces, frame = frames - kept + h;
      const int face = int(task % kHemicubeFaces);
      HemicubeFrame f = source.frameFor(batch[frame / ho.samples], uint32_t(frame % ho.samples));
      counts[task] = auditFace(embree, geo, f, face, R, items.data() + (h * kHemicubeFaces + face) * layer,
                               source.weights(), nearPlane);
    });
    for (size_t task = 0; task < counts.size(); ++task) {
      const size_t frame = frames - kept + task / kHemicubeFaces;
      AuditShooter& s = shooters[first + frame / ho.samples];
      const FaceCounts& c = counts[task];
      for (const auto& [element, w] : c.harmful)
        if (element < elementMismatch.size()) elementMismatch[element] += w;
      if (task % kHemicubeFaces == 0) ++s.hemicubes;
      s.pixels += c.pixels;
      s.mismatchedPixels += c.mismatched;
      for (size_t k = 0; k < kKinds; ++k) {
        s.kindPixels[k] += c.kindPixels[k];
        s.kindWeight[k] += c.kindWeight[k];
        s.mismatchedWeight += c.kindWeight[k];
      }
    }
    time.raySeconds += now() - t;
  }
  return time;
}

// Every shooter's counts summed (each hemicube's weight sums to 1).
struct AuditTotals {
  uint64_t pixels = 0, mismatched = 0, hemicubes = 0, kindPixels[kKinds] = {};
  double weight = 0.0, kindWeight[kKinds] = {};
};
AuditTotals sumShooters(const std::vector<AuditShooter>& shooters) {
  AuditTotals t;
  for (const AuditShooter& s : shooters) {
    t.pixels += s.pixels;
    t.mismatched += s.mismatchedPixels;
    t.hemicubes += s.hemicubes;
    t.weight += s.mismatchedWeight;
    for (size_t m = 0; m < kKinds; ++m) {
      t.kindPixels[m] += s.kindPixels[m];
      t.kindWeight[m] += s.kindWeight[m];
    }
  }
  return t;
}

double shooterMismatch(const AuditShooter& s) { return s.hemicubes ? s.mismatchedWeight / s.hemicubes : 0.0; }

nlohmann::json shooterJson(const AuditShooter& s) {
  return nlohmann::json{{"patch", s.patch},
                        {"surface", s.surface},
                        {"hemicubes", s.hemicubes},
                        {"pixels", s.pixels},
                        {"mismatched_pixels", s.mismatchedPixels},
                        {"pixel_mismatch", s.pixels ? double(s.mismatchedPixels) / s.pixels : 0.0},
                        {"weight_mismatch", shooterMismatch(s)},
                        {"kinds", kindsJson(s.kindPixels, s.kindWeight, s.pixels, double(s.hemicubes))}};
}

// What audit.json holds, but its timings.
nlohmann::json auditJson(const AuditOptions& o, const Prepared& p, const HemicubeOptions& ho, const AuditTotals& t,
                         const AuditResult& result) {
  const size_t N = result.shooters.size();
  std::vector<size_t> order(N);
  for (size_t k = 0; k < N; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return shooterMismatch(result.shooters[a]) > shooterMismatch(result.shooters[b]);
  });
  nlohmann::json rep;
  rep["scene"] = o.scenePath;
  rep["settings"] = settingsJson(p.scene);
  rep["device"] = {{"name", p.ctx->deviceName}, {"driver", p.ctx->driverName}, {"driver_info", p.ctx->driverInfo}};
  rep["hemicube"] = {{"resolution", ho.resolution},
                     {"samples", ho.samples},
                     {"offset_relative", ho.offset},
                     {"near_plane_relative", ho.nearPlane},
                     {"scene_diagonal", p.geo.diagonal}};
  rep["counts"] = {{"patches", p.geo.patches.size()}, {"elements", p.geo.elements.size()},
                   {"triangles", p.geo.triangleCount()}, {"shooters", N}, {"hemicubes", t.hemicubes},
                   {"pixels", t.pixels}, {"mismatched_pixels", t.mismatched}};
  rep["pixel_mismatch"] = result.pixelMismatch;
  rep["weight_mismatch"] = result.weightMismatch;
  rep["kinds"] = kindsJson(t.kindPixels, t.kindWeight, t.pixels, double(t.hemicubes));
  rep["weight_mismatch_not_neighbour"] = result.harmfulMismatch;
  rep["fail_above"] = o.failAbove >= 0.0 ? nlohmann::json(o.failAbove) : nlohmann::json(nullptr);
  rep["passed"] = result.passed;
  rep["worst"] = nlohmann::json::array();
  for (size_t k = 0; k < std::min<size_t>(N, size_t(std::max(0, o.worst))); ++k)
    rep["worst"].push_back(shooterJson(result.shooters[order[k]]));
  rep["shooters"] = nlohmann::json::array();
  for (const AuditShooter& s : result.shooters) rep["shooters"].push_back(shooterJson(s));
  return rep;
}

}  // namespace

AuditResult runAudit(const AuditOptions& o) {
  if (o.shooters < 1) throw InputError("--shooters: expected at least 1, got " + std::to_string(o.shooters));
  // The same checks and mesh as a bake (prepare): the audit accepts exactly the scenes bake does.
  BakeTimings unused;
  StageClock clock(unused.stages);
  const Prepared p = prepare({o.scenePath, o.overrides, o.device, nullptr, o.outDir, o.writeOutputs, o.progress},
                             clock);
  AuditResult result = auditPrepared(p, o, clock);
  if (o.writeOutputs) {
    std::string path = (std::filesystem::path(result.outDir) / "audit.json").string();
    writeTextAtomic(path, result.report.dump(2) + "\n");
    result.files.push_back(path);
  }
  return result;
}

AuditResult auditPrepared(const Prepared& p, const AuditOptions& o, const StageClock& clock) {
  AuditResult result;
  result.outDir = p.outDir;
  const Geometry& geo = p.geo;
  if (geo.patches.empty()) throw InputError(locate(p.scene.file, "/surfaces", "no patches to audit"));
  HemicubeOptions ho;
  ho.resolution = uint32_t(p.scene.solver.hemicube_resolution);
  ho.batch = uint32_t(p.scene.solver.batch);
  ho.samples = uint32_t(p.scene.solver.hemicube_samples);
  ho.keepItems = true;
  HemicubeSource source(*p.ctx, geo, ho);
  const double tSetup = clock.sinceStart();
  EmbreeScene embree(geo);
  // The adaptive bake's partly hidden patches shoot from their lit part (LitParts): their
  // hemicubes are audited where the bake renders them.
  if (p.scene.solver.refinement == Refinement::Adaptive) source.setLit(litParts(geo, embree));
  const double tEmbree = clock.sinceStart();

  // Shooters spread evenly over the patch list (which runs surface by surface).
  const size_t P = geo.patches.size(), N = std::min<size_t>(P, size_t(o.shooters));
  std::vector<ShooterRequest> requests;
  for (size_t k = 0; k < N; ++k)
    requests.push_back({uint32_t((k * P + P / 2) / N), p.scene.solver.seed * 0x100000001B3ull + k});
  result.shooters.resize(N);
  result.elementMismatch.assign(geo.elements.size(), 0.0);
  const Sampled time = auditShooters(source, embree, geo, ho, requests, result.shooters, result.elementMismatch);
  for (size_t k = 0; k < N; ++k) {
    AuditShooter& s = result.shooters[k];
    s.patch = requests[k].patch;
    s.surface = p.scene.surfaces[geo.patches[s.patch].surface].name;
  }

  const AuditTotals t = sumShooters(result.shooters);
  result.pixelMismatch = t.pixels ? double(t.mismatched) / t.pixels : 0.0;
  result.weightMismatch = t.hemicubes ? t.weight / t.hemicubes : 0.0;
  result.harmfulMismatch =
      t.hemicubes ? std::max(0.0, t.weight - t.kindWeight[size_t(MismatchKind::Neighbour)]) / t.hemicubes : 0.0;
  result.passed = !(o.failAbove >= 0.0) || result.harmfulMismatch <= o.failAbove;
  result.report = auditJson(o, p, ho, t, result);
  result.report["timings"] = {{"setup_s", tSetup}, {"embree_build_s", tEmbree - tSetup},
                              {"raster_s", time.rasterSeconds}, {"rays_s", time.raySeconds},
                              {"total_s", clock.sinceStart()}};
  return result;
}

}  // namespace rad
