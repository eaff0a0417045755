#include "bake.h"
#include "base/clock.h"
#include "base/version.h"

#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <unistd.h>

#include <glm/geometric.hpp>

#include "camera_view.h"
#include "context.h"
#include "mesh/diagnostics.h"
#include "base/error.h"
#include "mesh/geometry.h"
#include "hemicube_source.h"
#include "formfactor/hybrid_source.h"
#include "output/mesh_export.h"
#include "output/output.h"
#include "output/output_set.h"
#include "solve/progressive.h"
#include "formfactor/raycast_source.h"
#include "vk_check.h"

#include "git_revision.h"  // generated at build time: cmake/GitRevision.cmake

namespace rad {

std::unique_ptr<FormFactorSource> makeFormFactorSource(const vk::Context& ctx, const Scene& scene,
                                                      const Geometry& geo) {
  const SolverSettings& s = scene.solver;
  switch (s.form_factors) {
    case FormFactorMethod::Raycast:
    case FormFactorMethod::Hybrid: {
    // The ray caster runs on the CPU (Embree); the device still draws the camera view.
    RaycastOptions ro;
    ro.shadowRays = s.raycast.shadow_rays;
    auto raycast = std::make_unique<RaycastSource>(geo, ro);
    if (s.form_factors == FormFactorMethod::Raycast) return raycast;
    Scene hemicube = scene;  // the hybrid's hemicube rows, built by the branch below
    hemicube.solver.form_factors = FormFactorMethod::Hemicube;
    return std::make_unique<HybridSource>(makeFormFactorSource(ctx, hemicube, geo), std::move(raycast), geo,
                                          s.hybrid.near_field);
    }
    case FormFactorMethod::Hemicube: {
    HemicubeOptions ho;
    ho.resolution = uint32_t(s.hemicube_resolution);
    ho.batch = uint32_t(s.batch);
    ho.samples = uint32_t(s.hemicube_samples);
    ho.cull = s.hemicube_culling;
    ho.cpuAccumulate = s.accumulation == "cpu";
    ho.floatAccumulate = s.accumulation == "device_float";
    if (ho.floatAccumulate && !ctx.floatAtomics)
      throw InputError(locate(scene.file, "/solver/accumulation",
                              "'device_float' needs shaderBufferFloat32AtomicAdd, which " + ctx.deviceName +
                                  " does not offer; use 'device'"));
    return std::make_unique<HemicubeSource>(ctx, geo, ho);
    }
  }
  throw InputError(locate(scene.file, "/solver/form_factors", "unknown form-factor method"));
}

namespace {

// Every file a bake writes (none of them may be an input).
const std::vector<std::string> kBakeOutputNames = {"radiance.exr", "preview.png", "baked.glb", "baked.ply",
                                                   "surfaces.csv", "convergence.csv", "run.json"};

// Live convergence on stderr: redrawn in place on a terminal, one line a second otherwise.
class ProgressPrinter {
 public:
  // rows: what the source computes, "hemicubes" or ray-cast "rows".
  ProgressPrinter(bool enabled, const char* rows) : enabled_(enabled), tty_(isatty(fileno(stderr))), rows_(rows) {}
  void operator()(const Progress& p) {
    if (!enabled_) return;
    double t = now();
    double every = tty_ ? 0.1 : 1.0;
    if (!p.final && t - last_ < every) return;
    last_ = t;
    double rate = p.seconds > 0 ? double(p.rowsComputed) / p.seconds : 0.0;
    std::fprintf(stderr, "%sshot %lld  unshot %.3e  %s %llu (%.0f/s)  %.1f s%s", tty_ ? "\r\033[K" : "",
                 (long long)p.shots, p.unshotFraction, rows_, (unsigned long long)p.rowsComputed, rate, p.seconds,
                 tty_ && !p.final ? "" : "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_, tty_;
  const char* rows_;
  double last_ = -1e30;
};

std::vector<SurfaceSummary> summarize(const Scene& scene, const Geometry& g, const std::vector<glm::dvec3>& B) {
  std::vector<SurfaceSummary> out;
  std::map<std::string, size_t> index;
  for (const Surface& s : scene.surfaces)
    if (index.try_emplace(s.name, out.size()).second) out.push_back({s.name});
  for (size_t i = 0; i < g.elements.size(); ++i) {
    const Element& e = g.elements[i];
    SurfaceSummary& s = out[index[scene.surfaces[e.surface].name]];
    s.area += e.area;
    for (int c = 0; c < 3; ++c) s.B[c] += e.area * B[i][c];
    ++s.elements;
  }
  for (auto& s : out)
    if (s.area > 0)
      for (double& b : s.B) b /= s.area;
  return out;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string surfacesCsv(const std::vector<SurfaceSummary>& rows) {
  std::ostringstream s;
  s << "surface,area,B_r,B_g,B_b,elements\n";
  for (const auto& r : rows) {
    // Quote names that need it (RFC 4180).
    std::string name = r.name;
    if (name.find_first_of(",\"\n") != std::string::npos) {
      std::string q = "\"";
      for (char ch : name) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      name = q + "\"";
    }
    s << name << ',' << fmt(r.area) << ',' << fmt(r.B[0]) << ',' << fmt(r.B[1]) << ',' << fmt(r.B[2]) << ','
      << r.elements << '\n';
  }
  return s.str();
}

std::string convergenceCsv(const std::vector<Progress>& history) {
  std::ostringstream s;
  s << "shot,seconds,unshot_fraction\n";
  for (const auto& p : history) s << p.shots << ',' << fmt(p.seconds) << ',' << fmt(p.unshotFraction) << '\n';
  return s.str();
}

}  // namespace

std::string resolveOutDir(const std::string& scenePath, const std::string& outDir, bool check) {
  std::string dir =
      outDir.empty() ? (std::filesystem::path("out") / std::filesystem::path(scenePath).stem()).string() : outDir;
  if (check) {
    try {
      ensureWritableDirectory(dir);
    } catch (const RuntimeError& e) {
      throw InputError(std::string("--out: ") + e.what());  // the user's flag: bad input, exit 2
    }
  }
  return dir;
}

BakeResult runBake(const BakeOptions& o) {
  BakeResult result;
  nlohmann::json timings;
  const double tStart = now();
  double t = tStart;
  auto lap = [&](const char* stage) {
    double n = now();
    timings[stage] = n - t;
    t = n;
  };

  // The output directory is locked before any work and replaced as a set (output/output_set.h).
  result.outDir = resolveOutDir(o.scenePath, o.outDir, false);
  std::optional<OutputSet> outputs;
  if (o.writeOutputs) outputs.emplace(result.outDir);
  Scene scene = loadScene(o.scenePath, o.overrides);
  if (outputs) outputs->checkInputs(scene.inputFiles, kBakeOutputNames);
  double emitted = 0.0;
  for (const Surface& s : scene.surfaces) {
    emitted += glm::length(scene.materials[s.material].emission);
    for (const Facet& f : s.facets) emitted += glm::length(scene.materials[f.material].emission);  // OBJ materials
  }
  if (!(emitted > 0.0))
    throw InputError(locate(scene.file, "/surfaces",
                            "no surface has a material with emission > 0: there is no light to bake"));
  lap("load_s");

  // A mesh too large for host or device memory is refused from the counts before anything is
  // allocated (solver/mesh/diagnostics.h): host memory first, device memory once the device is known.
  checkRepresentable(scene);
  MemoryLimits memory{availableHostMemory()};
  const double estimatedElements = estimateElementCount(scene);
  checkElementBudget(scene, estimatedElements, memory);

  std::unique_ptr<vk::Context> owned;
  vk::Context* ctx = o.context;
  if (!ctx) {
    owned = vk::createContext(o.device);
    ctx = owned.get();
  }
  if (o.progress) std::fprintf(stderr, "device: %s\n", ctx->description().c_str());
  memory.deviceBufferRange = ctx->props.limits.maxStorageBufferRange;
  for (uint32_t h = 0; h < ctx->memory.memoryHeapCount; ++h)
    if (ctx->memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      memory.deviceBytes = std::max<uint64_t>(memory.deviceBytes, ctx->memory.memoryHeaps[h].size);
  checkElementBudget(scene, estimatedElements, memory);
  const uint32_t R = uint32_t(scene.solver.hemicube_resolution);
  if (R > HemicubeSource::maxResolution(*ctx))
    throw InputError(locate(scene.file, "/solver/hemicube_resolution",
                            "expected at most " + std::to_string(HemicubeSource::maxResolution(*ctx)) +
                                " (the device's image limit), got " + std::to_string(R)));
  lap("device_s");

  Geometry geo = buildGeometry(scene, maxElements(memory));
  std::vector<std::string> warnings = sceneWarnings(scene);
  for (const std::string& w : geo.warnings) warnings.push_back(scene.file + ": " + w);
  for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  lap("mesh_s");

  std::unique_ptr<FormFactorSource> sourcePtr = makeFormFactorSource(*ctx, scene, geo);
  FormFactorSource& source = *sourcePtr;
  lap("source_setup_s");
  if (o.progress)
    std::fprintf(stderr, "scene: %zu surfaces, %zu patches, %zu elements, %zu triangles; hemicube %u, batch %zu\n",
                 scene.surfaces.size(), geo.patches.size(), geo.elements.size(), geo.triangleCount(), R,
                 source.preferredBatch());

  ProgressPrinter printer(o.progress, source.name() == "raycast" ? "rows" : "hemicubes");
  SolveOptions so;
  so.tolerance = scene.solver.tolerance;
  so.maxShots = scene.solver.max_shots;
  so.budgetBytes = size_t(scene.solver.matrix_budget_mb * 1024.0 * 1024.0);
  so.seed = scene.solver.seed;
  so.onShot = [&](const Progress& p) { printer(p); };
  so.stop = o.stopSignal;
  ProgressiveSolver solver(scene, geo, source, so);
  Solution sol = solver.solve();
  lap("solve_s");
  result.converged = sol.reason == StopReason::Converged;
  result.interrupted = sol.reason == StopReason::Interrupted;
  std::vector<std::string> solveWarnings = sol.warnings;
  if (sol.reason == StopReason::MaxShots)
    solveWarnings.push_back(locate(scene.file, "/solver/max_shots",
                                   "stopped at max_shots " + std::to_string(sol.shots) + " before the tolerance " +
                                       fmt(scene.solver.tolerance) + " (unshot fraction " + fmt(sol.unshotFraction) +
                                       "): not converged"));
  for (const std::string& w : solveWarnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  warnings.insert(warnings.end(), solveWarnings.begin(), solveWarnings.end());

  // Images show radiance L = B / pi, per vertex, optionally with the ambient estimate of the
  // light not yet shot.
  result.surfaces = summarize(scene, geo, sol.B);
  result.elementB = sol.B;
  for (const Element& e : geo.elements) result.elementArea.push_back(e.area);
  std::vector<glm::dvec3> shown = sol.B;
  if (o.ambient) {
    glm::dvec3 amb = solver.ambient();
    for (size_t i = 0; i < shown.size(); ++i) shown[i] += scene.materials[geo.elements[i].material].reflectance * amb;
  }
  std::vector<glm::dvec3> vertexL = vertexAverage(geo, shown);
  for (auto& v : vertexL) v /= M_PI;
  ImageRGB image;
  if (scene.camera && o.writeOutputs) image = renderCameraView(*ctx, geo, vertexL, *scene.camera);
  lap("render_view_s");

  nlohmann::json& run = result.run;
  run["radiosity_version"] = RADIOSITY_VERSION;
  run["git_revision"] = RADIOSITY_GIT_REVISION;
  run["scene"] = o.scenePath;
  run["settings"] = settingsJson(scene);
  run["settings"]["ambient_in_images"] = o.ambient;
  run["device"] = {{"name", ctx->deviceName},
                   {"type", vk::typeName(ctx->props.deviceType)},
                   {"driver", ctx->driverName},
                   {"driver_info", ctx->driverInfo},
                   {"index", ctx->deviceIndex}};
  run["warnings"] = warnings;
  run["counts"] = {{"surfaces", scene.surfaces.size()},
                   {"patches", geo.patches.size()},
                   {"elements", geo.elements.size()},
                   {"triangles", geo.triangleCount()},
                   {"vertices", geo.vertices.size()},
                   {"batch", source.preferredBatch()}};
  run["result"] = {{"converged", result.converged},
                   {"stop_reason", toString(sol.reason)},
                   {"shots", sol.shots},
                   {"hemicubes", sol.rowsComputed},
                   {"unshot_fraction", sol.unshotFraction},
                   {"emitted_power", sol.emittedPower},
                   {"matrix_bytes", sol.matrixBytes},
                   {"matrix_peak_bytes", sol.matrixPeakBytes},
                   {"row_evictions", sol.rowEvictions},
                   {"source", source.name()},
                   {"device_bytes", source.deviceBytes()}};
  timings["rows_s"] = sol.rowSeconds;
  timings["shooting_s"] = sol.shootSeconds;
  for (const auto& [stage, seconds] : source.stageTimes()) timings["stages"][stage + "_s"] = seconds;
  for (const auto& [name, count] : source.counters()) run["result"][name] = count;
  double solveWall = timings["solve_s"].get<double>();
  run["result"]["hemicubes_per_second"] = solveWall > 0 ? double(sol.rowsComputed) / solveWall : 0.0;
  run["timings"] = timings;

  if (o.writeOutputs) {
    namespace fs = std::filesystem;
    auto path = [&](const char* name) { return outputs->stagePath(name); };
    // Everything is written to temporary files first and renamed only when all are complete.
    std::vector<std::unique_ptr<AtomicFile>> files;
    auto text = [&](const char* name, const std::string& body) {
      files.push_back(std::make_unique<AtomicFile>(path(name)));
      std::ofstream f(files.back()->tmpPath(), std::ios::binary);
      f << body;
      f.close();
      if (!f) throw RuntimeError(path(name) + ": cannot write: " + std::strerror(errno ? errno : EIO));
    };
    if (scene.camera) {
      files.push_back(std::make_unique<AtomicFile>(path("radiance.exr")));
      writeExr(*files.back(), image);
      files.push_back(std::make_unique<AtomicFile>(path("preview.png")));
      writePng(*files.back(), image.width, image.height, toneMapSrgb8(image));
    }
    // Meshes for viewers (solver/output/mesh_export.h), coloured as preview.png when there is one.
    const ToneMap meshToneMap = scene.camera ? chooseToneMap(image) : toneMapForVertices(vertexL);
    files.push_back(std::make_unique<AtomicFile>(path("baked.glb")));
    writeGlb(*files.back(), scene, geo, vertexL, meshToneMap);
    files.push_back(std::make_unique<AtomicFile>(path("baked.ply")));
    writePly(*files.back(), geo, vertexL);
    text("surfaces.csv", surfacesCsv(result.surfaces));
    text("convergence.csv", convergenceCsv(sol.history));
    timings["write_s"] = now() - t;
    timings["total_s"] = now() - tStart;
    run["timings"] = timings;
    text("run.json", run.dump(2) + "\n");
    for (auto& f : files) {
      f->commit();
      result.files.push_back(outputs->finalPath(fs::path(f->path()).filename().string()));
    }
    outputs->commit();
  }
  timings["total_s"] = now() - tStart;
  run["timings"] = timings;
  return result;
}

}  // namespace rad
