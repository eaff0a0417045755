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

}  // namespace

AuditResult runAudit(const AuditOptions& o) {
  AuditResult result;
  const double tStart = now();
  Scene scene = loadScene(o.scenePath, o.overrides);
  if (o.shooters < 1) throw InputError("--shooters: expected at least 1, got " + std::to_string(o.shooters));
  result.outDir = resolveOutDir(o.scenePath, o.outDir, o.writeOutputs);
  Geometry geo = buildGeometry(scene);
  for (const std::string& w : geo.warnings) std::fprintf(stderr, "warning: %s: %s\n", scene.file.c_str(), w.c_str());
  if (geo.patches.empty()) throw InputError(locate(scene.file, "/surfaces", "no patches to audit"));

  std::unique_ptr<vk::Context> ctx = vk::createContext(o.device);
  if (o.progress) std::fprintf(stderr, "device: %s\n", ctx->description().c_str());
  const uint32_t R = uint32_t(scene.solver.hemicube_resolution);
  if (R > HemicubeSource::maxResolution(*ctx))
    throw InputError(locate(scene.file, "/solver/hemicube_resolution",
                            "expected at most " + std::to_string(HemicubeSource::maxResolution(*ctx)) +
                                " (the device's image limit), got " + std::to_string(R)));
  HemicubeOptions ho;
  ho.resolution = R;
  ho.batch = uint32_t(scene.solver.batch);
  ho.samples = uint32_t(scene.solver.hemicube_samples);
  ho.keepItems = true;
  HemicubeSource source(*ctx, geo, ho);
  const double tSetup = now();
  EmbreeScene embree(geo);
  const double tEmbree = now();

  // Shooters spread evenly over the patch list (which runs surface by surface).
  const size_t P = geo.patches.size(), N = std::min<size_t>(P, size_t(o.shooters));
  std::vector<ShooterRequest> requests;
  for (size_t k = 0; k < N; ++k)
    requests.push_back({uint32_t((k * P + P / 2) / N), scene.solver.seed * 0x100000001B3ull + k});
  result.shooters.resize(N);
  const double nearPlane = ho.nearPlane * geo.diagonal;
  const size_t layer = size_t(R) * R;
  double rasterSeconds = 0.0, raySeconds = 0.0;
  const size_t chunk = std::max<size_t>(1, source.preferredBatch());
  for (size_t first = 0; first < N; first += chunk) {
    std::span<const ShooterRequest> batch(requests.data() + first, std::min(chunk, N - first));
    std::vector<SparseRow> rows(batch.size());
    double t = now();
    source.computeRows(batch, rows);
    rasterSeconds += now() - t;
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
      counts[task] = auditFace(embree, geo, f, face, int(R), items.data() + (h * kHemicubeFaces + face) * layer,
                               source.weights(), nearPlane);
    });
    for (size_t task = 0; task < counts.size(); ++task) {
      const size_t frame = frames - kept + task / kHemicubeFaces;
      AuditShooter& s = result.shooters[first + frame / ho.samples];
      const FaceCounts& c = counts[task];
      if (task % kHemicubeFaces == 0) ++s.hemicubes;
      s.pixels += c.pixels;
      s.mismatchedPixels += c.mismatched;
      for (size_t k = 0; k < kKinds; ++k) {
        s.kindPixels[k] += c.kindPixels[k];
        s.kindWeight[k] += c.kindWeight[k];
        s.mismatchedWeight += c.kindWeight[k];
      }
    }
    raySeconds += now() - t;
  }

  // Totals: every hemicube's weight sums to 1.
  uint64_t pixels = 0, mismatched = 0, hemicubes = 0, kindPixels[kKinds] = {};
  double weight = 0.0, kindWeight[kKinds] = {};
  for (size_t k = 0; k < N; ++k) {
    AuditShooter& s = result.shooters[k];
    s.patch = requests[k].patch;
    s.surface = scene.surfaces[geo.patches[s.patch].surface].name;
    pixels += s.pixels;
    mismatched += s.mismatchedPixels;
    hemicubes += s.hemicubes;
    weight += s.mismatchedWeight;
    for (size_t m = 0; m < kKinds; ++m) {
      kindPixels[m] += s.kindPixels[m];
      kindWeight[m] += s.kindWeight[m];
    }
  }
  result.pixelMismatch = pixels ? double(mismatched) / pixels : 0.0;
  result.weightMismatch = hemicubes ? weight / hemicubes : 0.0;
  result.harmfulMismatch =
      hemicubes ? std::max(0.0, weight - kindWeight[size_t(MismatchKind::Neighbour)]) / hemicubes : 0.0;
  result.passed = !(o.failAbove >= 0.0) || result.harmfulMismatch <= o.failAbove;

  std::vector<size_t> order(N);
  for (size_t k = 0; k < N; ++k) order[k] = k;
  auto frac = [&](const AuditShooter& s) { return s.hemicubes ? s.mismatchedWeight / s.hemicubes : 0.0; };
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return frac(result.shooters[a]) > frac(result.shooters[b]); });
  auto shooterJson = [&](const AuditShooter& s) {
    return nlohmann::json{{"patch", s.patch},
                          {"surface", s.surface},
                          {"hemicubes", s.hemicubes},
                          {"pixels", s.pixels},
                          {"mismatched_pixels", s.mismatchedPixels},
                          {"pixel_mismatch", s.pixels ? double(s.mismatchedPixels) / s.pixels : 0.0},
                          {"weight_mismatch", frac(s)},
                          {"kinds", kindsJson(s.kindPixels, s.kindWeight, s.pixels, double(s.hemicubes))}};
  };
  nlohmann::json& rep = result.report;
  rep["scene"] = o.scenePath;
  rep["settings"] = settingsJson(scene);
  rep["device"] = {{"name", ctx->deviceName}, {"driver", ctx->driverName}, {"driver_info", ctx->driverInfo}};
  rep["hemicube"] = {{"resolution", R},
                     {"samples", ho.samples},
                     {"offset_relative", ho.offset},
                     {"near_plane_relative", ho.nearPlane},
                     {"scene_diagonal", geo.diagonal}};
  rep["counts"] = {{"patches", P}, {"elements", geo.elements.size()}, {"triangles", geo.triangleCount()},
                   {"shooters", N}, {"hemicubes", hemicubes}, {"pixels", pixels},
                   {"mismatched_pixels", mismatched}};
  rep["pixel_mismatch"] = result.pixelMismatch;
  rep["weight_mismatch"] = result.weightMismatch;
  rep["kinds"] = kindsJson(kindPixels, kindWeight, pixels, double(hemicubes));
  rep["weight_mismatch_not_neighbour"] = result.harmfulMismatch;
  rep["fail_above"] = o.failAbove >= 0.0 ? nlohmann::json(o.failAbove) : nlohmann::json(nullptr);
  rep["passed"] = result.passed;
  rep["worst"] = nlohmann::json::array();
  for (size_t k = 0; k < std::min<size_t>(N, size_t(std::max(0, o.worst))); ++k)
    rep["worst"].push_back(shooterJson(result.shooters[order[k]]));
  rep["shooters"] = nlohmann::json::array();
  for (const AuditShooter& s : result.shooters) rep["shooters"].push_back(shooterJson(s));
  rep["timings"] = {{"setup_s", tSetup - tStart}, {"embree_build_s", tEmbree - tSetup},
                    {"raster_s", rasterSeconds}, {"rays_s", raySeconds}, {"total_s", now() - tStart}};

  if (o.writeOutputs) {
    std::string path = (std::filesystem::path(result.outDir) / "audit.json").string();
    writeTextAtomic(path, rep.dump(2) + "\n");
    result.files.push_back(path);
  }
  return result;
}

}  // namespace rad
