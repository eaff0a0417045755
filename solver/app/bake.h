// A whole bake: scene file -> geometry -> device -> progressive solve -> output files.
// Shared by the `radiosity bake` command and bench/.
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "bake_report.h"
#include "formfactor/form_factors.h"
#include "mesh/geometry.h"
#include "output/output.h"
#include "scene/scene.h"

namespace rad::vk {
struct Context;
}

namespace rad {

struct BakeOptions {
  std::string scenePath;
  std::vector<Override> overrides;  // from flags ("solver.hemicube_resolution" = 256, ...)
  std::string device = "auto";
  // An open device to bake on, shared by several bakes in one process (bench/); null: open
  // `device` for this bake. NVIDIA's driver refuses new instances after ~30 create/destroy
  // cycles in one process (vkCreateInstance -> VK_ERROR_INCOMPATIBLE_DRIVER), so a sweep must
  // not open one per run.
  vk::Context* context = nullptr;
  std::string outDir;       // empty: out/<scene file stem>
  bool progress = true;     // live convergence on stderr
  bool quiet = false;       // print nothing but errors (no progress, no warnings: run.json has them)
  bool ambient = false;     // add the ambient term to the images
  bool writeOutputs = true;
  bool renderImage = false;  // render the camera view into BakeResult::image even without outputs
  bool lightmap = false;                // lightmap.exr, lightmap.png, baked_lightmap.glb (output/lightmap.h)
  std::vector<std::string> debugViews;  // debug_NAME.png each (app/debug_views.h); needs a camera
  const std::atomic<int>* stopSignal = nullptr;  // non-zero: stop after the shot in flight
  DisplayOptions display;       // exposure and view transform of preview.png and baked.glb
  // Seconds between snapshots of preview.png during the solve (watch.h); 0: none; negative:
  // every 2 s when stderr is a terminal and progress is on, else none.
  double snapshotEvery = -1.0;
  bool snapshotExr = false;     // snapshots of radiance.exr too
  // Non-empty: go on from DIR/state.bin (solve/solver_state.h) instead of from the emission.
  std::string resumeDir;
  std::string commandLine;  // for run.json: the command as given
};

// Per surface name, in order of first appearance: total area, area-weighted mean B, elements.
struct SurfaceSummary {
  std::string name;
  double area = 0.0;
  double B[3] = {0, 0, 0};
  uint64_t elements = 0;
};

struct BakeResult {
  BakeReport report;  // what run.json holds: toJson(report)
  bool converged = false;
  bool interrupted = false;
  std::string outDir;
  std::vector<std::string> files;  // written, final paths
  // The solution, for experiments that compare runs.
  std::vector<glm::dvec3> elementB;
  std::vector<double> elementArea;
  std::vector<SurfaceSummary> surfaces;
  ImageRGB image;  // the camera view (radiance.exr); empty without a camera, or without outputs
                   // and renderImage
};

// Times steps one after another: lap(stage) records the seconds since the previous lap.
class StageClock {
 public:
  explicit StageClock(ByKey<BakeStage, double>& stages);
  void lap(BakeStage stage);
  double sinceLap() const;
  double sinceStart() const;

 private:
  ByKey<BakeStage, double>& stages_;
  double start_, last_;
};

// The first step of a bake, shared with the audit so that both accept exactly the same scenes:
// the scene loaded and validated, with light to bake; representable in float; a mesh that
// fits host and device memory (refused from the counts, before it is made); a hemicube the
// device can draw; the device open; the mesh built; its warnings printed.
struct PrepareOptions {
  std::string scenePath;
  std::vector<Override> overrides;
  std::string device = "auto";
  vk::Context* context = nullptr;  // as BakeOptions::context
  std::string outDir;              // empty: out/<scene file stem>
  bool checkOutDir = true;         // create and probe the output directory (resolveOutDir)
  bool progress = true;            // the device line on stderr
  bool quiet = false;              // no warnings on stderr either
};
struct Prepared {
  Scene scene;
  std::string outDir;
  std::unique_ptr<vk::Context> ownedContext;  // null when the caller lent one
  vk::Context* ctx = nullptr;
  Geometry geo;
  EffectPlan effects;                 // scene/effect_plan.h: what the scene calls for
  std::vector<std::string> warnings;  // "FILE: ...", printed already
  double deviceStartSeconds = 0.0;    // creating the context, on its thread (0: lent one)
  Prepared();
  Prepared(Prepared&&) noexcept;
  ~Prepared();  // vk::Context is incomplete here
};
// Laps Load, Device and Mesh on `clock`; the device starts on a thread meanwhile, so Device is
// the part of its start the loading and meshing did not hide.
Prepared prepare(const PrepareOptions& options, StageClock& clock);

// The form-factor source that scene.solver.form_factors names, on `ctx` (one factory row per
// method, solver/app/form_factor_sources.cpp).
// occlusion false (the effect plan found nothing can block anything): the ray casters cast no
// shadow rays.
std::unique_ptr<FormFactorSource> makeFormFactorSource(const vk::Context& ctx, const Scene& scene,
                                                      const Geometry& geo, bool occlusion = true);

// The output directory: `outDir`, or out/<scene file stem> when empty. With `check`, it is
// created and probed for writing before any work, failing as InputError naming --out.
std::string resolveOutDir(const std::string& scenePath, const std::string& outDir, bool check);

// Throws InputError (exit 2) or RuntimeError (exit 1). Outputs are written atomically: on a
// failure before the end, earlier results in the directory are left as they were.
BakeResult runBake(const BakeOptions& options);

}  // namespace rad
