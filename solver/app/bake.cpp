#include "bake.h"
#include "base/clock.h"
#include "base/utc_time.h"
#include "base/parallel.h"
#include "base/process_memory.h"
#include "base/version.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <map>
#include <optional>
#include <iterator>
#include <sstream>
#include <string_view>
#include <unistd.h>

#include <glm/geometric.hpp>

#include "audit.h"
#include "camera_view.h"
#include "context.h"
#include "debug_views.h"
#include "mesh/diagnostics.h"
#include "base/error.h"
#include "mesh/geometry.h"
#include "hemicube_source.h"
#include "formfactor/direct_first_source.h"
#include "output/gnuplot.h"
#include "output/lightmap.h"
#include "formfactor/light_irradiance.h"
#include "light_source.h"
#include "output/mesh_export.h"
#include "output/output.h"
#include "output/output_set.h"
#include "output/render_data.h"
#include "pipeline_cache.h"
#include "scene/methods.h"
#include "solve/adaptive_display.h"
#include "solve/progressive.h"
#include "solve/solver_state.h"
#include "unique.h"
#include "vk_check.h"
#include "watch.h"

#include "git_revision.h"  // generated at build time: cmake/GitRevision.cmake

namespace rad {

namespace {

// RADIOSITY_OVERLAP: the slices a batch's rows after the shooter's are made in while the solver
// shoots (SolveOptions::overlap); 0 makes each batch at once before its first shot, as before
// rows could be in flight. The solution is the same bit for bit either way. Unset: 4 on a GPU;
// 0 on a CPU device (lavapipe), whose rasterizer already keeps every core busy, so the worker
// only competes with it (Cornell box, 2 cores: 20-30% slower with it, 2026-12-17).
unsigned rowsOverlap(bool cpuDevice) {
  const char* e = std::getenv("RADIOSITY_OVERLAP");
  if (!e) return cpuDevice ? 0 : 4;
  const std::string v = e;
  if (v.empty() || v.size() > 2 || !std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
      std::stoi(v) > 64)
    throw InputError("RADIOSITY_OVERLAP: expected 0 (off) or the slices of a batch, 1 to 64, got '" + v + "'");
  return unsigned(std::stoi(v));
}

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
    s << csvField(r.name) << ',' << fmt(r.area) << ',' << fmt(r.B[0]) << ',' << fmt(r.B[1]) << ',' << fmt(r.B[2]) << ','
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

StageClock::StageClock(ByKey<BakeStage, double>& stages) : stages_(stages), start_(now()), last_(start_) {}

void StageClock::lap(BakeStage stage) {
  const double n = now();
  stages_.set(stage, n - last_);
  last_ = n;
}

double StageClock::sinceLap() const { return now() - last_; }
double StageClock::sinceStart() const { return now() - start_; }

Prepared::Prepared() = default;
Prepared::Prepared(Prepared&&) noexcept = default;
Prepared::~Prepared() = default;

namespace {

void requireLight(const Scene& scene) {
  double emitted = 0.0;
  for (const Surface& s : scene.surfaces) {
    emitted += glm::length(scene.materials[s.material].emission);
    for (const Facet& f : s.facets) emitted += glm::length(scene.materials[f.material].emission);  // OBJ materials
  }
  for (const Light& l : scene.lights) emitted += glm::length(l.power) + glm::length(l.irradiance);
  if (!(emitted > 0.0))
    throw InputError(locate(scene.file, "/surfaces",
                            "no surface has a material with emission > 0 and no light has power or irradiance > 0: "
                            "there is no light to bake"));
}

void requireDrawableHemicube(const Scene& scene, const vk::Context& ctx, double elements) {
  const uint32_t R = uint32_t(scene.solver.hemicube_resolution), limit = HemicubeSource::maxResolution(ctx);
  if (R > limit)
    throw InputError(locate(scene.file, "/solver/hemicube_resolution",
                            "expected at most " + std::to_string(limit) + " (the device's image limit), got " +
                                std::to_string(R)));
  const uint32_t lightR = uint32_t(scene.solver.light_resolution);
  if (!scene.lights.empty() && scene.solver.light_method == "raster" && lightR > LightRaster::maxResolution(ctx))
    throw InputError(locate(scene.file, "/solver/light_resolution",
                            "expected at most " + std::to_string(LightRaster::maxResolution(ctx)) +
                                " (the device's image limit), got " + std::to_string(lightR)));
  // Refused before anything is allocated when even one shooter's buffers cannot fit.
  if (methodInfo(scene.solver.form_factors).needsDevice)
    checkHemicubeMinimum(scene, elements, vk::largestDeviceLocalHeap(ctx));
}

}  // namespace

namespace {

// Below this many elements meshing takes under a second, so the mesh is made while the device
// starts; a larger one waits for the device, whose memory may refuse it before any is made.
constexpr double kMeshWhileDeviceStarts = 1e6;

// The mesh, the effect plan and the warnings, checked against `memory`'s limits.
void meshScene(Prepared& p, const MemoryLimits& memory) {
  p.geo = buildGeometry(p.scene, maxElements(memory));
  p.effects = planEffects(p.scene);
  p.warnings = sceneWarnings(p.scene);
  for (const std::string& w : p.geo.warnings) p.warnings.push_back(p.scene.file + ": " + w);
}

}  // namespace

// The device (instance, physical and logical device: 0.14 s on an H100) starts on a thread while
// the scene is loaded and meshed; what only the device can tell (its memory, its image limits)
// is checked once it is there, and a failure to start it is reported before any meshing error,
// as when the two ran one after the other.
Prepared prepare(const PrepareOptions& o, StageClock& clock) {
  Prepared p;
  std::future<std::unique_ptr<vk::Context>> starting;
  if (!o.context)
    starting = std::async(std::launch::async, [device = o.device, &p] {
      const double t0 = now();
      std::unique_ptr<vk::Context> ctx = vk::createContext(device);
      p.deviceStartSeconds = now() - t0;
      return ctx;
    });
  p.scene = loadScene(o.scenePath, o.overrides);
  const Scene& scene = p.scene;
  requireLight(scene);
  p.outDir = resolveOutDir(o.scenePath, o.outDir, o.checkOutDir);
  clock.lap(BakeStage::Load);

  // A mesh too large for host or device memory is refused from the counts before anything is
  // allocated (solver/mesh/diagnostics.h): host memory first, device memory once the device is known.
  checkRepresentable(scene);
  MemoryLimits memory{availableHostMemory()};
  const double estimatedElements = estimateElementCount(scene);
  checkElementBudget(scene, estimatedElements, memory);
  auto deviceChecks = [&] {
    p.ctx = o.context;
    if (!p.ctx) {
      p.ownedContext = starting.get();
      p.ctx = p.ownedContext.get();
    }
    if (o.progress) std::fprintf(stderr, "device: %s\n", p.ctx->description().c_str());
    memory.deviceBufferRange = p.ctx->props.limits.maxStorageBufferRange;
    memory.deviceBytes = vk::largestDeviceLocalHeap(*p.ctx);
    checkElementBudget(scene, estimatedElements, memory);
    requireDrawableHemicube(scene, *p.ctx, estimatedElements);
  };
  const bool meshed = estimatedElements <= kMeshWhileDeviceStarts;
  if (meshed) {
    try {
      meshScene(p, memory);
    } catch (...) {
      deviceChecks();  // the device's errors first, as when it started before the mesh
      throw;
    }
    clock.lap(BakeStage::Mesh);
    deviceChecks();
    checkElementCount(scene, p.geo.elements.size(), maxElements(memory));
    clock.lap(BakeStage::Device);  // what was left of starting it once the mesh was made
  } else {
    deviceChecks();
    clock.lap(BakeStage::Device);
    meshScene(p, memory);
    clock.lap(BakeStage::Mesh);
  }
  if (!o.quiet)
    for (const std::string& w : p.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return p;
}

namespace {

// Every file a bake writes (none of them may be an input), with --lightmap and --debug-view too.
std::vector<std::string> bakeOutputNames() {
  std::vector<std::string> names = {"radiance.exr",    "preview.png",  "baked.glb",    "baked.ply",
                                    "surfaces.csv",    "convergence.csv", "convergence.png", "run.json",
                                    "render.bin",      "state.bin",    "lightmap.exr", "lightmap.png",
                                    "baked_lightmap.glb", "debug_shots.csv"};
  for (const std::string& v : debugViewNames()) names.push_back(debugViewFile(v));
  return names;
}

struct Solved {
  std::unique_ptr<FormFactorSource> source;
  Solution solution;
  glm::dvec3 ambient{0.0};  // the ambient term at the end (Cohen et al. 1988), with --ambient
  std::vector<std::string> warnings;  // what the solve found (lost emitters, openings, max_shots), printed
  double snapshotEvery = 0.0;
  uint64_t snapshots = 0;
  double snapshotSeconds = 0.0;
  SolverState state;                  // state.bin: where the solve ended, to resume from
  std::unique_ptr<EmbreeScene> lightEmbree;  // for the lights, when the source has no ray caster
  std::unique_ptr<LightIrradiance> lights;   // null without lights
  std::vector<glm::dvec3> lightE;            // per element, what the lights' first shots delivered
  LightReport lightReport;
  std::vector<std::string> lightWarnings;    // lights that light nothing
  // The adaptive display's direct light at the points that need no solution, made during the
  // solve (solve/adaptive_display.h); declared last, so its thread stops first.
  std::unique_ptr<DisplayDirectAhead> displayAhead;
};

AdaptiveDisplayOptions adaptiveOptions(const Scene& scene, const Geometry& geo) {
  AdaptiveDisplayOptions ao;
  ao.maxDepth = scene.solver.adaptive.max_depth;
  ao.tolerance = scene.solver.adaptive.tolerance;
  ao.shadowRays = scene.solver.adaptive.shadow_rays;
  ao.penumbraRays = scene.solver.adaptive.penumbra_rays;
  ao.seed = scene.solver.seed;
  // Hemicube rows resolve receivers down to a few pixels' footprint at a typical shooter
  // distance (a quarter of the scene's diagonal): 1.5 diagonal / R, 11 mm for the Cornell box at
  // R = 128, less for elements that catch nearly a pixel (indirectSmoothingLength: 8.4 mm at
  // 5 mm, none from 7.5 mm up). Ray-cast rows have no such limit.
  if (scene.solver.form_factors != FormFactorMethod::Raycast)
    ao.indirectSmoothing = indirectSmoothingLength(geo.diagonal, scene.solver.hemicube_resolution, scene.solver.element_size);
  ao.elementSize = scene.solver.element_size;
  ao.contactReach = scene.solver.adaptive.contact_reach;
  ao.contactRays = scene.solver.adaptive.contact_rays;
  ao.contactSources = scene.solver.adaptive.contact_sources;
  ao.occluderCulling = scene.solver.shadow_ray_culling;
  return ao;
}

// The display's options (present) with the lights the solve shot.
AdaptiveDisplayOptions displayOptions(const Prepared& p, const Solved& s) {
  AdaptiveDisplayOptions ao = adaptiveOptions(p.scene, p.geo);
  ao.lights = s.lights.get();
  ao.occlusion = p.effects.occlusion.simulated;
  return ao;
}

// The lights' first shots: item buffers on the device (raster/light_source.h) or shadow rays
// (formfactor/light_irradiance.h), as solver.light_method says. The ray caster is built either
// way, on the source's Embree scene (the adaptive bake's) or one of its own: the adaptive display
// evaluates the lights at its vertices with it.
void shootLights(const Prepared& p, Solved& s) {
  if (p.scene.lights.empty()) return;
  const double t0 = now();
  const EmbreeScene* embree = nullptr;
  if (const auto* direct = dynamic_cast<const DirectFirstSource*>(s.source.get())) embree = &direct->raycast().embree();
  if (!embree) embree = (s.lightEmbree = std::make_unique<EmbreeScene>(p.geo)).get();
  s.lights = std::make_unique<LightIrradiance>(p.scene, p.geo, *embree, p.effects.occlusion.simulated);
  const bool raster = p.scene.solver.light_method == "raster";
  uint64_t views = 0;
  if (raster) {
    LightRasterOptions lo;
    lo.resolution = uint32_t(p.scene.solver.light_resolution);
    LightRaster lights(*p.ctx, p.geo, lo);
    s.lightE = lights.perElement(p.scene.lights);
    views = lights.views();
  } else {
    s.lightE = s.lights->perElement();
  }
  for (size_t k : lightsReachingNothing(p.scene, p.geo)) {
    const Light& l = p.scene.lights[k];
    s.lightWarnings.push_back(locate(p.scene.file, l.jsonPath,
                                     "light '" + l.name + "' reaches the front of no surface (it faces away from "
                                     "every surface, or lies behind the walls): its light is lost"));
  }
  double received = 0.0;
  for (size_t i = 0; i < s.lightE.size(); ++i) received += (s.lightE[i].x + s.lightE[i].y + s.lightE[i].z) * p.geo.elements[i].area;
  const double sent = lightPower(p.scene, p.geo);
  if (!(received > 0.0) && sent > 0.0 && s.lightWarnings.empty())
    s.lightWarnings.push_back(locate(p.scene.file, "/lights",
                                     "the lights reach no surface: everything they shine on is shadowed or faces away "
                                     "(a room lit through a window needs an opening in its wall)"));
  s.lightReport = {p.scene.lights.size(), s.lights->raysCast(), sent, 0.0, now() - t0,
                   p.scene.solver.light_method, raster ? p.scene.solver.light_resolution : 0, views};
}

// The state of --resume DIR, read and checked as a file (before any work: a bad one is refused
// at once); its key is checked against the mesh once there is one (checkStateKey).
std::optional<SolverState> readResumeState(const BakeOptions& o) {
  if (o.resumeDir.empty()) return std::nullopt;
  const std::string path = (std::filesystem::path(o.resumeDir) / "state.bin").string();
  if (!std::filesystem::is_regular_file(path))
    throw InputError("--resume: " + path + ": no state file there (every bake writes state.bin into its output "
                     "directory; give that directory)");
  return readState(path, RADIOSITY_VERSION);
}

// Laps SourceSetup and Solve. Snapshots go into `outputs` (null: none).
Solved solve(const Prepared& p, const BakeOptions& o, const SolverState* resume, StageClock& clock,
             OutputSet* outputs) {
  const Scene& scene = p.scene;
  Solved s;
  s.source = makeFormFactorSource(*p.ctx, scene, p.geo, p.effects.occlusion.simulated);
  auto* direct = dynamic_cast<DirectFirstSource*>(s.source.get());
  if (direct && resume) direct->restoreEmitterRows(resume->directRows);
  clock.lap(BakeStage::SourceSetup);
  if (o.progress) {
    std::fprintf(stderr, "scene: %zu surfaces, %zu patches, %zu elements, %zu triangles; hemicube %d, batch %zu\n",
                 scene.surfaces.size(), p.geo.patches.size(), p.geo.elements.size(), p.geo.triangleCount(),
                 scene.solver.hemicube_resolution, s.source->preferredBatch());
    std::fprintf(stderr, "%s\n", effectSummary(p.effects).c_str());
  }
  shootLights(p, s);
  if (direct) s.displayAhead = std::make_unique<DisplayDirectAhead>(scene, p.geo, direct->raycast().embree(), direct->hidden(),
                                                              displayOptions(p, s));

  if (scene.solver.form_factors != FormFactorMethod::Raycast)
    if (std::string w = slowHemicubeWarning(scene.solver.hemicube_resolution,
                                            p.ctx->props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU);
        !w.empty()) {
      if (!o.quiet) std::fprintf(stderr, "warning: %s\n", w.c_str());
      s.warnings.push_back(w);
    }
  ProgressPrinter printer(o.progress, methodInfo(scene.solver.form_factors).rowName, scene.solver.tolerance);
  s.snapshotEvery = o.snapshotEvery >= 0.0 ? o.snapshotEvery : o.progress && isatty(fileno(stderr)) ? 2.0 : 0.0;
  Snapshots snapshots(*p.ctx, scene, p.geo, outputs, {s.snapshotEvery, o.snapshotExr, o.display, o.ambient});
  const ProgressiveSolver* running = nullptr;
  SolveOptions so;
  so.tolerance = scene.solver.tolerance;
  so.maxShots = scene.solver.max_shots;
  so.budgetBytes = size_t(scene.solver.matrix_budget_mb * 1024.0 * 1024.0);
  so.seed = scene.solver.seed;
  so.onShot = [&](const Progress& pr) {
    printer(pr);
    if (running && !pr.final) snapshots.afterShot(*running);
  };
  so.stop = o.stopSignal;
  so.resume = resume;
  so.lightIrradiance = s.lightE;
  so.interreflection = p.effects.interreflection.simulated;
  so.overlap = rowsOverlap(p.ctx && p.ctx->props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU);
  ProgressiveSolver solver(scene, p.geo, *s.source, so);
  running = &solver;
  s.solution = solver.solve();
  s.snapshots = snapshots.count();
  s.snapshotSeconds = snapshots.seconds();
  if (o.ambient) s.ambient = solver.ambient();
  if (o.writeOutputs) {  // the cached rows, moved: not for bench's runs, which write nothing
    s.state = solver.takeState(s.solution.reason);
    s.state.version = RADIOSITY_VERSION;
    s.state.scenePath = o.scenePath;
    s.state.keySettings = stateKeySettings(scene);
    s.state.meshHash = stateMeshHash(scene, p.geo);
    if (direct) s.state.directRows = direct->emitterRows();
  }
  clock.lap(BakeStage::Solve);
  const Solution& sol = s.solution;
  s.warnings.insert(s.warnings.end(), s.lightWarnings.begin(), s.lightWarnings.end());
  s.warnings.insert(s.warnings.end(), sol.warnings.begin(), sol.warnings.end());
  s.lightReport.received = sol.lightPower;
  if (sol.reason == StopReason::MaxShots)
    s.warnings.push_back(locate(scene.file, "/solver/max_shots",
                                "stopped at max_shots " + std::to_string(sol.shots) + " before the tolerance " +
                                    fmt(scene.solver.tolerance) + " (unshot fraction " + fmt(sol.unshotFraction) +
                                    "): not converged"));
  if (!o.quiet) {
    for (const std::string& w : sol.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    if (sol.reason == StopReason::MaxShots) std::fprintf(stderr, "warning: %s\n", s.warnings.back().c_str());
  }
  return s;
}

struct Presented {
  std::optional<AdaptiveDisplay> adaptive;  // the refined display mesh (solver.refinement "adaptive")
  const Geometry* geo = nullptr;    // what the images and meshes show: the grid, or adaptive's mesh
  std::vector<glm::dvec3> vertexL;  // radiance L = B / pi per vertex of *geo
  ImageRGB image;                   // the camera view; empty without a camera or outputs
  ToneMap toneMap;                  // of preview.png and baked.glb
  RefinementReport refinement;
  std::vector<std::pair<std::string, ImageRGB>> debugViews;  // --debug-view: name, image
  // --lightmap, adaptive: per display triangle on an element nothing can light, the solution's L
  // there (output/lightmap.h: the display interpolates light into them).
  std::vector<std::optional<glm::dvec3>> lightmapFlat;
};


// What refinement did, per surface name (faces that share a name add up, as in surfaces.csv).
RefinementReport refinementReport(const Scene& scene, const Geometry& geo, const AdaptiveDisplay& d,
                                  const DirectFirstSource& source, const AdaptiveDisplayOptions& ao) {
  RefinementReport r;
  r.mode = "adaptive";
  r.emitterPatches = source.emitterPatches();
  r.partlyHiddenPatches = source.partlyHiddenPatches();
  r.displayVertices = d.mesh.geometry.vertices.size();
  r.displayTriangles = d.mesh.geometry.triangleCount();
  r.directRays = d.directRays;
  r.evaluations = d.mesh.evaluations;
  r.indirectSmoothing = ao.indirectSmoothing;
  r.contact = ao.contactReach > 0.0;
  r.contactVertices = d.contact.vertices, r.contactFactors = d.contact.factors;
  r.contactVisibilityPoints = d.contact.visibilityPoints, r.contactSeconds = d.contact.seconds;
  r.elements = geo.elements.size();
  const std::vector<RefineCounts> counts = refineCountsPerSurface(geo, d.mesh);
  for (size_t i = 0; i < counts.size() && i < scene.surfaces.size(); ++i) {
    auto it = std::find_if(r.surfaces.begin(), r.surfaces.end(),
                           [&](const RefinementReport::Surface& s) { return s.name == scene.surfaces[i].name; });
    if (it == r.surfaces.end()) it = r.surfaces.insert(r.surfaces.end(), {scene.surfaces[i].name, 0, 0, 0});
    it->elements += counts[i].elements, it->splitElements += counts[i].splitElements, it->cells += counts[i].cells;
    r.splitElements += counts[i].splitElements, r.cells += counts[i].cells;
  }
  return r;
}

// The --debug-view images (app/debug_views.h); leaks runs the visibility audit on the bake's mesh.
std::vector<std::pair<std::string, ImageRGB>> renderDebugViews(const Prepared& p, const BakeOptions& o,
                                                                const Solved& s, const StageClock& clock) {
  std::vector<std::pair<std::string, ImageRGB>> out;
  std::optional<AuditResult> audit;
  if (std::find(o.debugViews.begin(), o.debugViews.end(), "leaks") != o.debugViews.end()) {
    AuditOptions ao;
    ao.progress = false;
    audit = auditPrepared(p, ao, clock);
  }
  const DebugInputs in{p.scene, p.geo, *p.ctx, s.solution.patchShots, audit ? &audit->elementMismatch : nullptr};
  for (const std::string& name : o.debugViews) out.emplace_back(name, renderDebugView(name, in));
  return out;
}

// Images show radiance L = B / pi, per vertex, optionally with the ambient estimate of the
// light not yet shot. Laps RenderView.
Presented present(const Prepared& p, const BakeOptions& o, const Solved& s, StageClock& clock) {
  std::vector<glm::dvec3> shown = s.solution.B;
  if (o.ambient) addAmbient(p.scene, p.geo, s.ambient, shown);
  Presented out;
  out.geo = &p.geo;
  if (const auto* direct = dynamic_cast<const DirectFirstSource*>(s.source.get())) {
    printStage(o.progress, "refine: the adaptive display mesh");
    const AdaptiveDisplayOptions ao = displayOptions(p, s);
    std::vector<glm::dvec3> direct0 = direct->directIrradiance();
    for (size_t i = 0; i < s.lightE.size(); ++i) direct0[i] += s.lightE[i];
    out.adaptive = buildAdaptiveDisplay(p.scene, p.geo, direct->raycast().embree(), shown, direct0, direct->hidden(), ao,
                                        s.displayAhead.get());
    out.refinement = refinementReport(p.scene, p.geo, *out.adaptive, *direct, ao);
    out.vertexL = out.adaptive->radiosity;
    out.geo = &out.adaptive->mesh.geometry;
    if (o.lightmap)
      for (uint32_t e : out.adaptive->mesh.sourceElement)
        out.lightmapFlat.push_back(direct->hidden()[e] ? std::optional<glm::dvec3>(shown[e] / M_PI) : std::nullopt);
    clock.lap(BakeStage::Refine);
  } else {
    out.vertexL = vertexAverage(p.geo, shown);
  }
  for (auto& v : out.vertexL) v /= M_PI;
  printStage(o.progress, "render: the camera view");
  if (p.scene.camera && (o.writeOutputs || o.renderImage)) out.image = renderCameraView(*p.ctx, *out.geo, out.vertexL, *p.scene.camera);
  out.toneMap = p.scene.camera ? chooseToneMap(out.image, o.display) : toneMapForVertices(out.vertexL, o.display);
  if (o.writeOutputs) out.debugViews = renderDebugViews(p, o, s, clock);
  clock.lap(BakeStage::RenderView);
  return out;
}

// Everything but the timings the clock keeps.
void fillReport(BakeReport& r, const Prepared& p, const BakeOptions& o, const Solved& s) {
  const Scene& scene = p.scene;
  const vk::Context& ctx = *p.ctx;
  const Solution& sol = s.solution;
  const FormFactorSource& source = *s.source;
  r.version = RADIOSITY_VERSION;
  r.gitRevision = RADIOSITY_GIT_REVISION;
  r.scenePath = o.scenePath;
  r.commandLine = o.commandLine;
  for (const std::string& f : scene.inputFiles) r.inputFiles.push_back(std::filesystem::absolute(f).lexically_normal().string());
  r.settings = settingsJson(scene);
  r.settings["ambient_in_images"] = o.ambient;
  r.settings["overlap"] = rowsOverlap(ctx.props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU);
  r.device = {ctx.deviceName, vk::typeName(ctx.props.deviceType), ctx.driverName, ctx.driverInfo, ctx.deviceIndex,
              ctx.pipelineCacheState};
  r.warnings = p.warnings;
  r.effects = p.effects;
  r.lights = s.lightReport;
  r.warnings.insert(r.warnings.end(), s.warnings.begin(), s.warnings.end());
  r.counts = {scene.surfaces.size(),  p.geo.patches.size(),  p.geo.elements.size(),
              p.geo.triangleCount(), p.geo.vertices.size(), source.preferredBatch()};

  BakeOutcome& out = r.result;
  out.converged = sol.reason == StopReason::Converged;
  out.stopReason = sol.reason;
  out.shots = sol.shots;
  out.rows = sol.rowsComputed;
  const double solveWall = r.timings.stages[BakeStage::Solve];
  out.rowsPerSecond = solveWall > 0 ? double(out.rows) / solveWall : 0.0;
  out.unshotFraction = sol.unshotFraction;
  out.emittedPower = sol.emittedPower;
  out.matrixBytes = sol.matrixBytes;
  out.matrixPeakBytes = sol.matrixPeakBytes;
  out.rowEvictions = sol.rowEvictions;
  out.method = scene.solver.form_factors;
  out.source = source.name();
  out.deviceBytes = source.deviceBytes();
  out.peakHostBytes = peakRssBytes();
  out.peakDeviceBytes = vk::peakDeviceMemoryBytes();
  for (const auto& [n, count] : source.counters()) out.counters.set(n, count);

  r.timings.rows = sol.rowSeconds;
  r.timings.deviceStart = p.deviceStartSeconds;
  r.timings.rowMaking = sol.rowMakingSeconds;
  r.timings.shooting = sol.shootSeconds;
  for (const auto& [stage, seconds] : source.stageTimes()) r.timings.source.set(stage, seconds);
}

// convergence.png at `path` (committed there), or a warning when gnuplot cannot draw it.
bool drawConvergence(const Solution& sol, const Scene& scene, const std::string& path,
                     std::vector<std::string>& warnings) {
  std::vector<double> seconds, unshot;
  for (const Progress& pr : sol.history) seconds.push_back(pr.seconds), unshot.push_back(pr.unshotFraction);
  AtomicFile png(path);
  const std::string title = std::filesystem::path(scene.file).filename().string() + ": " + toString(sol.reason) +
                            " after " + std::to_string(sol.shots) + " shots";
  if (drawConvergencePlot(png, seconds, unshot, scene.solver.tolerance, title)) return true;
  const std::string w = std::string("convergence.png not drawn: ") +
                        (gnuplot().available ? "gnuplot failed" : "gnuplot is not on the PATH") +
                        " (convergence.csv has the numbers)";
  std::fprintf(stderr, "warning: %s\n", w.c_str());
  warnings.push_back(w);
  return false;
}

DisplayReport displayReport(const BakeOptions& o, const Solved& s, const Presented& view) {
  DisplayReport d;
  d.ev = o.display.ev;
  d.fixedExposure = o.display.fixedExposure;
  d.viewTransform = toString(o.display.transform);
  d.exposure = view.toneMap.exposure;
  d.white = view.toneMap.white;
  d.snapshotEvery = s.snapshotEvery;
  d.snapshots = s.snapshots;
  d.snapshotSeconds = s.snapshotSeconds;
  return d;
}

// Runs the tasks on parallelFor's workers; the first exception (in task order) is rethrown
// once all have finished, so no task is left running on a failure.
void runAll(const std::vector<std::function<void()>>& tasks) {
  std::vector<std::exception_ptr> errors(tasks.size());
  parallelFor(tasks.size(), [&](size_t i) {
    try {
      tasks[i]();
    } catch (...) {
      errors[i] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

// Texels as fine as the display's finest cells: element_size / 2^adaptive.max_depth.
LightmapOptions lightmapOptions(const Scene& scene) {
  LightmapOptions lo;
  lo.texel = scene.solver.element_size / double(1 << std::clamp(scene.solver.adaptive.max_depth, 0, 16));
  return lo;
}

LightmapReport lightmapReport(const Scene& scene, const Lightmap& map) {
  LightmapReport r;
  r.width = map.image.width, r.height = map.image.height, r.texel = map.texel, r.gutter = map.gutter;
  for (const LightmapChart& c : map.charts) r.charts.push_back({scene.surfaces[c.surface].name, c.x, c.y, c.width, c.height});
  return r;
}

// Files being written into the output set's stage, each by its own task, which syncs it; they
// are committed (renamed in the stage) once all are written.
class StagedFiles {
 public:
  explicit StagedFiles(OutputSet& outputs) : outputs_(outputs) {}
  void add(const std::string& name, std::function<void(AtomicFile&)> write) {
    files_.push_back(std::make_unique<AtomicFile>(outputs_.stagePath(name)));
    tasks_.push_back([f = files_.back().get(), write = std::move(write)] {
      write(*f);
      f->sync();
    });
  }
  AtomicFile& file(const std::string& name) {  // written by the caller
    files_.push_back(std::make_unique<AtomicFile>(outputs_.stagePath(name)));
    return *files_.back();
  }
  void runAll() {
    rad::runAll(tasks_);
    tasks_.clear();
  }
  void append(StagedFiles&& other) {
    for (auto& f : other.files_) files_.push_back(std::move(f));
    other.files_.clear();
  }
  std::vector<std::string> commit() {
    std::vector<std::string> written;
    for (auto& f : files_) {
      f->commit();
      written.push_back(outputs_.finalPath(std::filesystem::path(f->path()).filename().string()));
    }
    return written;
  }

 private:
  OutputSet& outputs_;
  std::vector<std::unique_ptr<AtomicFile>> files_;
  std::vector<std::function<void()>> tasks_;
};

std::function<void(AtomicFile&)> textWriter(std::string body) {
  return [body = std::move(body)](AtomicFile& f) {
    std::ofstream os(f.tmpPath(), std::ios::binary);
    os << body;
    os.close();
    if (!os) throw RuntimeError(f.path() + ": cannot write: " + std::strerror(errno ? errno : EIO));
  };
}

// The files that need only the solve (surfaces.csv, convergence.csv, state.bin,
// convergence.png), written on a thread from the end of the solve, beside the adaptive display
// and the camera view: what they wait for (gnuplot, the disk) is off the critical path. The
// bytes are those of writing them after the display. The thread is joined by finish() or, on
// a failure elsewhere, by the destructor (files_ outlives done_), which removes the files.
class SolveFiles {
 public:
  SolveFiles(const Solved& s, const Scene& scene, const std::vector<SurfaceSummary>& surfaces, OutputSet& outputs)
      : files_(outputs) {
    files_.add("surfaces.csv", [&surfaces](AtomicFile& f) { textWriter(surfacesCsv(surfaces))(f); });
    files_.add("convergence.csv", [&s](AtomicFile& f) { textWriter(convergenceCsv(s.solution.history))(f); });
    files_.add("state.bin", [&s](AtomicFile& f) { textWriter(encodeState(s.state))(f); });
    const std::string png = outputs.stagePath("convergence.png");
    done_ = std::async(std::launch::async, [this, &s, &scene, png] {
      std::future<bool> plot = std::async(std::launch::async, [&, png] { return drawConvergence(s.solution, scene, png, warnings_); });
      files_.runAll();
      plotted_ = plot.get();
    });
  }
  // Waits for the files (rethrowing a writer's error), moves them into `into`; whether
  // convergence.png was drawn, and the warnings when it was not.
  bool finish(StagedFiles& into, std::vector<std::string>& warnings) {
    done_.get();
    into.append(std::move(files_));
    warnings.insert(warnings.end(), warnings_.begin(), warnings_.end());
    return plotted_;
  }

 private:
  StagedFiles files_;
  std::vector<std::string> warnings_;
  bool plotted_ = false;
  std::future<void> done_;
};

// Writes every output file into the output set's stage (output/output_set.h), each complete
// before the set is swapped in as a whole, so a reader sees the old set or the new one and a
// failure leaves the old one as it was. The writers are independent (each reads the solution
// and writes its own file), so they run in parallel, and with `solveFiles` (those begun at the
// end of the solve); the bytes are those of writing them one by one. Laps Write before
// run.json, which holds it. Returns the final paths.
std::vector<std::string> writeFiles(const Prepared& p, const BakeOptions& o, const Solved& s, const Presented& view,
                                    BakeResult& result, StageClock& clock, OutputSet& outputs, SolveFiles& solveFiles) {
  const Scene& scene = p.scene;
  StagedFiles files(outputs);
  if (scene.camera) {
    files.add("radiance.exr", [&](AtomicFile& f) { writeExr(f, view.image); });
    files.add("preview.png", [&](AtomicFile& f) {
      writePng(f, view.image.width, view.image.height, toneMapSrgb8(view.image, view.toneMap));
    });
  }
  // Meshes for viewers (solver/output/mesh_export.h), coloured as preview.png when there is one.
  files.add("baked.glb", [&](AtomicFile& f) { writeGlb(f, scene, *view.geo, view.vertexL, view.toneMap); });
  files.add("baked.ply", [&](AtomicFile& f) { writePly(f, *view.geo, view.vertexL); });
  // What `radiosity render` draws again (solver/output/render_data.h).
  files.add("render.bin", [&](AtomicFile& f) {
    writeRenderData(f, makeRenderData(scene, p.geo, *view.geo, view.vertexL, s.solution.B));
  });
  files.runAll();
  const bool plotted = solveFiles.finish(files, result.report.warnings);
  if (o.lightmap) {
    const LightmapFiles lm{files.file("lightmap.exr"), files.file("lightmap.png"), files.file("baked_lightmap.glb")};
    result.report.lightmap = lightmapReport(scene, writeLightmapFiles(lm, scene, *view.geo, view.vertexL, view.toneMap,
                                                                      lightmapOptions(scene), view.lightmapFlat));
  }
  for (const auto& [name, image] : view.debugViews)
    writePng(files.file(debugViewFile(name)), image.width, image.height, debugViewSrgb8(image));
  if (!view.debugViews.empty()) textWriter(patchShotsCsv(scene, p.geo, s.solution.patchShots))(files.file("debug_shots.csv"));
  BakeTimings& t = result.report.timings;
  t.stages.set(BakeStage::Write, clock.sinceLap());
  t.total = clock.sinceStart();
  textWriter(toJson(result.report).dump(2) + "\n")(files.file("run.json"));
  std::vector<std::string> written = files.commit();
  if (plotted) written.push_back(outputs.finalPath("convergence.png"));
  outputs.commit(bakeOutputNames());  // an earlier bake's lightmap or debug views, not made now, go
  return written;
}

}  // namespace

BakeResult runBake(const BakeOptions& o) {
  BakeResult result;
  result.report.startTimeUtc = utcNow();
  StageClock clock(result.report.timings.stages);
  vk::resetPeakDeviceMemory();
  // The output directory is locked before any work and replaced as a set (output/output_set.h).
  std::optional<OutputSet> outputs;
  if (o.writeOutputs) outputs.emplace(resolveOutDir(o.scenePath, o.outDir, false));
  const std::optional<SolverState> resume = readResumeState(o);
  const Prepared p = prepare({o.scenePath, o.overrides, o.device, o.context, o.outDir, false, o.progress, o.quiet}, clock);
  if (outputs) outputs->checkInputs(p.scene.inputFiles, bakeOutputNames());
  if (!o.debugViews.empty() && !p.scene.camera)
    throw InputError(locate(p.scene.file, "/camera", "--debug-view needs a camera, and the scene has none"));
  result.outDir = p.outDir;
  if (resume) {
    const std::string path =
        std::filesystem::absolute(std::filesystem::path(o.resumeDir) / "state.bin").lexically_normal().string();
    checkStateKey(*resume, path, stateKeySettings(p.scene), stateMeshHash(p.scene, p.geo), p.geo);
    result.report.resume = ResumeReport{path, resume->shots,
                                        resume->history.empty() ? 1.0 : resume->history.back().unshotFraction,
                                        resume->reason};
  }
  const Solved s = solve(p, o, resume ? &*resume : nullptr, clock, outputs ? &*outputs : nullptr);
  result.converged = s.solution.reason == StopReason::Converged;
  result.interrupted = s.solution.reason == StopReason::Interrupted;
  result.surfaces = summarize(p.scene, p.geo, s.solution.B);
  std::optional<SolveFiles> solveFiles;
  if (outputs) solveFiles.emplace(s, p.scene, result.surfaces, *outputs);
  result.elementB = s.solution.B;
  for (const Element& e : p.geo.elements) result.elementArea.push_back(e.area);
  Presented view = present(p, o, s, clock);
  fillReport(result.report, p, o, s);
  result.report.refinement = view.refinement;
  result.report.display = displayReport(o, s, view);
  printStage(o.progress, "write: the outputs");
  // Every pipeline is built by now; the cache file is written beside the outputs.
  std::future<void> cacheSaved = std::async(std::launch::async, [&] { vk::savePipelineCache(*p.ctx); });
  if (outputs) result.files = writeFiles(p, o, s, view, result, clock, *outputs, *solveFiles);
  cacheSaved.get();
  printStage(o.progress, nullptr);
  result.report.timings.total = clock.sinceStart();
  result.image = std::move(view.image);
  return result;
}

}  // namespace rad
