#include "bake.h"
#include "base/clock.h"
#include "base/version.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <iterator>
#include <sstream>
#include <string_view>
#include <unistd.h>

#include <glm/geometric.hpp>

#include "camera_view.h"
#include "context.h"
#include "mesh/diagnostics.h"
#include "base/error.h"
#include "mesh/geometry.h"
#include "hemicube_source.h"
#include "formfactor/direct_first_source.h"
#include "formfactor/hybrid_source.h"
#include "formfactor/light_irradiance.h"
#include "output/mesh_export.h"
#include "output/output.h"
#include "output/output_set.h"
#include "scene/methods.h"
#include "solve/adaptive_display.h"
#include "solve/progressive.h"
#include "formfactor/raycast_source.h"
#include "vk_check.h"

#include "git_revision.h"  // generated at build time: cmake/GitRevision.cmake

namespace rad {

namespace {

std::unique_ptr<FormFactorSource> makeHemicube(const vk::Context& ctx, const Scene& scene, const Geometry& geo, bool) {
  const SolverSettings& s = scene.solver;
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

// The ray caster runs on the CPU (Embree); the device still draws the camera view.
// occlusion false (the effect plan: nothing can block anything): no shadow rays.
std::unique_ptr<RaycastSource> makeRaycastSource(const Scene& scene, const Geometry& geo, bool occlusion) {
  RaycastOptions ro;
  ro.shadowRays = scene.solver.raycast.shadow_rays;
  ro.occlusion = occlusion;
  return std::make_unique<RaycastSource>(geo, ro);
}

std::unique_ptr<FormFactorSource> makeRaycast(const vk::Context&, const Scene& scene, const Geometry& geo,
                                              bool occlusion) {
  return makeRaycastSource(scene, geo, occlusion);
}

std::unique_ptr<FormFactorSource> makeHybrid(const vk::Context& ctx, const Scene& scene, const Geometry& geo,
                                             bool occlusion) {
  return std::make_unique<HybridSource>(makeHemicube(ctx, scene, geo, occlusion), makeRaycastSource(scene, geo, occlusion), geo,
                                        scene.solver.hybrid.near_field);
}

// One row per method of scene/methods.h, in its order.
struct SourceFactory {
  FormFactorMethod method;
  std::unique_ptr<FormFactorSource> (*make)(const vk::Context&, const Scene&, const Geometry&, bool occlusion);
};
constexpr SourceFactory kSourceFactories[] = {
    {FormFactorMethod::Hemicube, makeHemicube},
    {FormFactorMethod::Raycast, makeRaycast},
    {FormFactorMethod::Hybrid, makeHybrid},
};
constexpr bool factoriesMatchMethods() {
  if (std::size(kSourceFactories) != std::size(kFormFactorMethods)) return false;
  for (size_t i = 0; i < std::size(kSourceFactories); ++i)
    if (kSourceFactories[i].method != kFormFactorMethods[i].method) return false;
  return true;
}
static_assert(factoriesMatchMethods(), "one factory row per form-factor method, in scene/methods.h's order");

}  // namespace

std::unique_ptr<FormFactorSource> makeFormFactorSource(const vk::Context& ctx, const Scene& scene,
                                                      const Geometry& geo, bool occlusion) {
  FormFactorMethod method = scene.solver.form_factors;
  const bool adaptive = scene.solver.refinement == Refinement::Adaptive;
  // The adaptive bake (formfactor/direct_first_source.h): the emitters' rows from the ray caster,
  // the rest from the chosen method, hemicube rows with their near field ray-cast (the hybrid).
  if (adaptive && method == FormFactorMethod::Hemicube) method = FormFactorMethod::Hybrid;
  for (const SourceFactory& f : kSourceFactories) {
    if (f.method != method) continue;
    std::unique_ptr<FormFactorSource> source = f.make(ctx, scene, geo, occlusion);
    if (!adaptive) return source;
    return std::make_unique<DirectFirstSource>(scene, geo, std::move(source), makeRaycastSource(scene, geo, occlusion));
  }
  throw InputError(locate(scene.file, "/solver/form_factors", "unknown form-factor method"));
}

namespace {

// Live convergence on stderr: redrawn in place on a terminal, one line a second otherwise.
class ProgressPrinter {
 public:
  // rows: what the source computes (methodInfo's rowName).
  ProgressPrinter(bool enabled, std::string_view rows)
      : enabled_(enabled), tty_(isatty(fileno(stderr))), rows_(rows) {}
  void operator()(const Progress& p) {
    if (!enabled_) return;
    double t = now();
    double every = tty_ ? 0.1 : 1.0;
    if (!p.final && t - last_ < every) return;
    last_ = t;
    double rate = p.seconds > 0 ? double(p.rowsComputed) / p.seconds : 0.0;
    std::fprintf(stderr, "%sshot %lld  unshot %.3e  %s %llu (%.0f/s)  %.1f s%s", tty_ ? "\r\033[K" : "",
                 (long long)p.shots, p.unshotFraction, rows_.c_str(), (unsigned long long)p.rowsComputed, rate, p.seconds,
                 tty_ && !p.final ? "" : "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_, tty_;
  std::string rows_;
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

void requireDrawableHemicube(const Scene& scene, const vk::Context& ctx) {
  const uint32_t R = uint32_t(scene.solver.hemicube_resolution), limit = HemicubeSource::maxResolution(ctx);
  if (R > limit)
    throw InputError(locate(scene.file, "/solver/hemicube_resolution",
                            "expected at most " + std::to_string(limit) + " (the device's image limit), got " +
                                std::to_string(R)));
}

}  // namespace

Prepared prepare(const PrepareOptions& o, StageClock& clock) {
  Prepared p;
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
  p.ctx = o.context;
  if (!p.ctx) {
    p.ownedContext = vk::createContext(o.device);
    p.ctx = p.ownedContext.get();
  }
  if (o.progress) std::fprintf(stderr, "device: %s\n", p.ctx->description().c_str());
  memory.deviceBufferRange = p.ctx->props.limits.maxStorageBufferRange;
  memory.deviceBytes = vk::largestDeviceLocalHeap(*p.ctx);
  checkElementBudget(scene, estimatedElements, memory);
  requireDrawableHemicube(scene, *p.ctx);
  clock.lap(BakeStage::Device);

  p.geo = buildGeometry(scene, maxElements(memory));
  p.effects = planEffects(scene);
  p.warnings = sceneWarnings(scene);
  for (const std::string& w : p.geo.warnings) p.warnings.push_back(scene.file + ": " + w);
  for (const std::string& w : p.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  clock.lap(BakeStage::Mesh);
  return p;
}

namespace {

// Every file a bake writes (none of them may be an input).
const std::vector<std::string> kBakeOutputNames = {"radiance.exr", "preview.png", "baked.glb", "baked.ply",
                                                   "surfaces.csv", "convergence.csv", "run.json"};

struct Solved {
  std::unique_ptr<FormFactorSource> source;
  Solution solution;
  glm::dvec3 ambient{0.0};  // the ambient term at the end (Cohen et al. 1988), with --ambient
  std::vector<std::string> warnings;  // what the solve found (lost emitters, openings, max_shots), printed
  std::unique_ptr<EmbreeScene> lightEmbree;  // for the lights, when the source has no ray caster
  std::unique_ptr<LightIrradiance> lights;   // null without lights
  std::vector<glm::dvec3> lightE;            // per element, what the lights' first shots delivered
  LightReport lightReport;
  std::vector<std::string> lightWarnings;    // lights that light nothing
};

// The lights' first shots (formfactor/light_irradiance.h), ray-cast on the source's Embree
// scene (the adaptive bake's) or one of their own.
void shootLights(const Prepared& p, Solved& s) {
  if (p.scene.lights.empty()) return;
  const double t0 = now();
  const EmbreeScene* embree = nullptr;
  if (const auto* direct = dynamic_cast<const DirectFirstSource*>(s.source.get())) embree = &direct->raycast().embree();
  if (!embree) embree = (s.lightEmbree = std::make_unique<EmbreeScene>(p.geo)).get();
  s.lights = std::make_unique<LightIrradiance>(p.scene, p.geo, *embree, p.effects.occlusion.simulated);
  s.lightE = s.lights->perElement();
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
  s.lightReport = {p.scene.lights.size(), s.lights->raysCast(), sent, 0.0, now() - t0};
}

// Laps SourceSetup and Solve.
Solved solve(const Prepared& p, const BakeOptions& o, StageClock& clock) {
  const Scene& scene = p.scene;
  Solved s;
  s.source = makeFormFactorSource(*p.ctx, scene, p.geo, p.effects.occlusion.simulated);
  clock.lap(BakeStage::SourceSetup);
  if (o.progress) {
    std::fprintf(stderr, "scene: %zu surfaces, %zu patches, %zu elements, %zu triangles; hemicube %d, batch %zu\n",
                 scene.surfaces.size(), p.geo.patches.size(), p.geo.elements.size(), p.geo.triangleCount(),
                 scene.solver.hemicube_resolution, s.source->preferredBatch());
    std::fprintf(stderr, "%s\n", effectSummary(p.effects).c_str());
  }
  shootLights(p, s);

  ProgressPrinter printer(o.progress, methodInfo(scene.solver.form_factors).rowName);
  SolveOptions so;
  so.tolerance = scene.solver.tolerance;
  so.maxShots = scene.solver.max_shots;
  so.budgetBytes = size_t(scene.solver.matrix_budget_mb * 1024.0 * 1024.0);
  so.seed = scene.solver.seed;
  so.onShot = [&](const Progress& pr) { printer(pr); };
  so.stop = o.stopSignal;
  so.lightIrradiance = s.lightE;
  so.interreflection = p.effects.interreflection.simulated;
  ProgressiveSolver solver(scene, p.geo, *s.source, so);
  s.solution = solver.solve();
  if (o.ambient) s.ambient = solver.ambient();
  clock.lap(BakeStage::Solve);
  const Solution& sol = s.solution;
  s.warnings = s.lightWarnings;
  s.warnings.insert(s.warnings.end(), sol.warnings.begin(), sol.warnings.end());
  s.lightReport.received = sol.lightPower;
  if (sol.reason == StopReason::MaxShots)
    s.warnings.push_back(locate(scene.file, "/solver/max_shots",
                                "stopped at max_shots " + std::to_string(sol.shots) + " before the tolerance " +
                                    fmt(scene.solver.tolerance) + " (unshot fraction " + fmt(sol.unshotFraction) +
                                    "): not converged"));
  for (const std::string& w : s.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return s;
}

struct Presented {
  std::optional<AdaptiveDisplay> adaptive;  // the refined display mesh (solver.refinement "adaptive")
  const Geometry* geo = nullptr;    // what the images and meshes show: the grid, or adaptive's mesh
  std::vector<glm::dvec3> vertexL;  // radiance L = B / pi per vertex of *geo
  ImageRGB image;                   // the camera view; empty without a camera or outputs
  RefinementReport refinement;
};

AdaptiveDisplayOptions adaptiveOptions(const Scene& scene, const Geometry& geo) {
  AdaptiveDisplayOptions ao;
  ao.maxDepth = scene.solver.adaptive.max_depth;
  ao.tolerance = scene.solver.adaptive.tolerance;
  ao.shadowRays = scene.solver.adaptive.shadow_rays;
  ao.seed = scene.solver.seed;
  // Hemicube rows resolve receivers down to a few pixels' footprint at a typical shooter
  // distance (a quarter of the scene's diagonal): 1.5 diagonal / R, 11 mm for the Cornell box at
  // R = 128. Ray-cast rows have no such limit.
  if (scene.solver.form_factors != FormFactorMethod::Raycast)
    ao.indirectSmoothing = 1.5 * geo.diagonal / double(scene.solver.hemicube_resolution);
  ao.elementSize = scene.solver.element_size;
  return ao;
}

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

// Images show radiance L = B / pi, per vertex, optionally with the ambient estimate of the
// light not yet shot. Laps RenderView.
Presented present(const Prepared& p, const BakeOptions& o, const Solved& s, StageClock& clock) {
  std::vector<glm::dvec3> shown = s.solution.B;
  if (o.ambient)
    for (size_t i = 0; i < shown.size(); ++i)
      shown[i] += p.scene.materials[p.geo.elements[i].material].reflectance * s.ambient;
  Presented out;
  out.geo = &p.geo;
  if (const auto* direct = dynamic_cast<const DirectFirstSource*>(s.source.get())) {
    AdaptiveDisplayOptions ao = adaptiveOptions(p.scene, p.geo);
    ao.lights = s.lights.get();
    ao.occlusion = p.effects.occlusion.simulated;
    std::vector<glm::dvec3> direct0 = direct->directIrradiance();
    for (size_t i = 0; i < s.lightE.size(); ++i) direct0[i] += s.lightE[i];
    out.adaptive = buildAdaptiveDisplay(p.scene, p.geo, direct->raycast().embree(), shown, direct0, direct->hidden(), ao);
    out.refinement = refinementReport(p.scene, p.geo, *out.adaptive, *direct, ao);
    out.vertexL = out.adaptive->radiosity;
    out.geo = &out.adaptive->mesh.geometry;
    clock.lap(BakeStage::Refine);
  } else {
    out.vertexL = vertexAverage(p.geo, shown);
  }
  for (auto& v : out.vertexL) v /= M_PI;
  if (p.scene.camera && o.writeOutputs) out.image = renderCameraView(*p.ctx, *out.geo, out.vertexL, *p.scene.camera);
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
  r.settings = settingsJson(scene);
  r.settings["ambient_in_images"] = o.ambient;
  r.device = {ctx.deviceName, vk::typeName(ctx.props.deviceType), ctx.driverName, ctx.driverInfo, ctx.deviceIndex};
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
  for (const auto& [n, count] : source.counters()) out.counters.set(n, count);

  r.timings.rows = sol.rowSeconds;
  r.timings.shooting = sol.shootSeconds;
  for (const auto& [stage, seconds] : source.stageTimes()) r.timings.source.set(stage, seconds);
}

// Writes every output file into the output set's stage (output/output_set.h), each complete
// before the set is swapped in as a whole, so a reader sees the old set or the new one and a
// failure leaves the old one as it was. Laps Write before run.json, which holds it. Returns the
// final paths.
std::vector<std::string> writeFiles(const Prepared& p, const Solved& s, const Presented& view, BakeResult& result,
                                    StageClock& clock, OutputSet& outputs) {
  namespace fs = std::filesystem;
  const Scene& scene = p.scene;
  auto path = [&](const char* name) { return outputs.stagePath(name); };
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
    writeExr(*files.back(), view.image);
    files.push_back(std::make_unique<AtomicFile>(path("preview.png")));
    writePng(*files.back(), view.image.width, view.image.height, toneMapSrgb8(view.image));
  }
  // Meshes for viewers (solver/output/mesh_export.h), coloured as preview.png when there is one.
  const ToneMap meshToneMap = scene.camera ? chooseToneMap(view.image) : toneMapForVertices(view.vertexL);
  files.push_back(std::make_unique<AtomicFile>(path("baked.glb")));
  writeGlb(*files.back(), scene, *view.geo, view.vertexL, meshToneMap);
  files.push_back(std::make_unique<AtomicFile>(path("baked.ply")));
  writePly(*files.back(), *view.geo, view.vertexL);
  text("surfaces.csv", surfacesCsv(result.surfaces));
  text("convergence.csv", convergenceCsv(s.solution.history));
  BakeTimings& t = result.report.timings;
  t.stages.set(BakeStage::Write, clock.sinceLap());
  t.total = clock.sinceStart();
  text("run.json", toJson(result.report).dump(2) + "\n");
  std::vector<std::string> written;
  for (auto& f : files) {
    f->commit();
    written.push_back(outputs.finalPath(fs::path(f->path()).filename().string()));
  }
  outputs.commit();
  return written;
}

}  // namespace

BakeResult runBake(const BakeOptions& o) {
  BakeResult result;
  StageClock clock(result.report.timings.stages);
  // The output directory is locked before any work and replaced as a set (output/output_set.h).
  std::optional<OutputSet> outputs;
  if (o.writeOutputs) outputs.emplace(resolveOutDir(o.scenePath, o.outDir, false));
  const Prepared p = prepare({o.scenePath, o.overrides, o.device, o.context, o.outDir, false, o.progress}, clock);
  if (outputs) outputs->checkInputs(p.scene.inputFiles, kBakeOutputNames);
  result.outDir = p.outDir;
  const Solved s = solve(p, o, clock);
  result.converged = s.solution.reason == StopReason::Converged;
  result.interrupted = s.solution.reason == StopReason::Interrupted;
  result.surfaces = summarize(p.scene, p.geo, s.solution.B);
  result.elementB = s.solution.B;
  for (const Element& e : p.geo.elements) result.elementArea.push_back(e.area);
  const Presented view = present(p, o, s, clock);
  fillReport(result.report, p, o, s);
  result.report.refinement = view.refinement;
  if (outputs) result.files = writeFiles(p, s, view, result, clock, *outputs);
  result.report.timings.total = clock.sinceStart();
  return result;
}

}  // namespace rad
