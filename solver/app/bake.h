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

#include "formfactor/form_factors.h"
#include "mesh/geometry.h"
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
  bool ambient = false;     // add the ambient term to the images
  bool writeOutputs = true;
  const std::atomic<int>* stopSignal = nullptr;  // non-zero: stop after the shot in flight
};

// Per surface name, in order of first appearance: total area, area-weighted mean B, elements.
struct SurfaceSummary {
  std::string name;
  double area = 0.0;
  double B[3] = {0, 0, 0};
  uint64_t elements = 0;
};

struct BakeResult {
  nlohmann::json run;  // what run.json holds
  bool converged = false;
  bool interrupted = false;
  std::string outDir;
  std::vector<std::string> files;  // written, final paths
  // The solution, for experiments that compare runs.
  std::vector<glm::dvec3> elementB;
  std::vector<double> elementArea;
  std::vector<SurfaceSummary> surfaces;
};

// The form-factor source that scene.solver.form_factors names, on `ctx`.
std::unique_ptr<FormFactorSource> makeFormFactorSource(const vk::Context& ctx, const Scene& scene,
                                                      const Geometry& geo);

// The output directory: `outDir`, or out/<scene file stem> when empty. With `check`, it is
// created and probed for writing before any work, failing as InputError naming --out.
std::string resolveOutDir(const std::string& scenePath, const std::string& outDir, bool check);

// Throws InputError (exit 2) or RuntimeError (exit 1). Outputs are written atomically: on a
// failure before the end, earlier results in the directory are left as they were.
BakeResult runBake(const BakeOptions& options);

}  // namespace rad
