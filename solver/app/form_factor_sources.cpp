// The form-factor source a bake shoots with (bake.h, makeFormFactorSource): one factory row per
// method of scene/methods.h, and the adaptive bake's chain over it (DirectFirstSource: the
// emitters ray-cast, the rest from the method, hemicube rows with their near field ray-cast).
#include "bake.h"

#include <iterator>
#include <memory>

#include "base/error.h"
#include "context.h"
#include "formfactor/direct_first_source.h"
#include "formfactor/hybrid_source.h"
#include "formfactor/raycast_source.h"
#include "formfactor/receiver_split.h"
#include "hemicube_source.h"
#include "scene/methods.h"

namespace rad {

namespace {

std::unique_ptr<FormFactorSource> makeHemicube(const vk::Context& ctx, const Scene& scene, const Geometry& geo, bool) {
  const SolverSettings& s = scene.solver;
  HemicubeOptions ho;
  ho.resolution = uint32_t(s.hemicube_resolution);
  ho.batch = uint32_t(s.batch);
  ho.samples = uint32_t(s.hemicube_samples);
  ho.cull = s.hemicube_culling;
  ho.occlusionCull = s.hemicube_occlusion_culling;
  ho.patchDraw = s.hemicube_patch_draw;
  ho.cpuAccumulate = s.accumulation == "cpu";
  ho.floatAccumulate = s.accumulation == "device_float";
  if (ho.floatAccumulate && !ctx.floatAtomics)
    throw InputError(locate(scene.file, "/solver/accumulation",
                            "'device_float' needs shaderBufferFloat32AtomicAdd, which " + ctx.deviceName +
                                " does not offer; use 'device'"));
  return std::make_unique<HemicubeSource>(ctx, geo, ho);
}

// On a CPU device (lavapipe) the rows ray-cast beside the draws share its cores: their threads
// yield to its (RaycastOptions::besideDeviceNice). Cornell box, 2 cores: 1-2% off the whole bake
// on a nearly idle machine, 4-5% beside another job (bench/RESULTS.md); a GPU leaves the cores to them.
int raysBesideDeviceNice(const vk::Context& ctx) { return ctx.props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ? 5 : 0; }

// The ray caster runs on the CPU (Embree); the device still draws the camera view.
// occlusion false (the effect plan: nothing can block anything): no shadow rays.
std::unique_ptr<RaycastSource> makeRaycastSource(const Scene& scene, const Geometry& geo, bool occlusion,
                                                 int besideDeviceNice = 0) {
  RaycastOptions ro;
  ro.besideDeviceNice = besideDeviceNice;
  ro.shadowRays = scene.solver.raycast.shadow_rays;
  // The adaptive bake resolves near receivers over the shooter's elements (SparseRow::nearAt).
  ro.elementWeights = scene.solver.refinement == Refinement::Adaptive;
  ro.occlusion = occlusion;
  ro.occluderCulling = scene.solver.shadow_ray_culling;
  return std::make_unique<RaycastSource>(geo, ro);
}

std::unique_ptr<FormFactorSource> makeRaycast(const vk::Context&, const Scene& scene, const Geometry& geo,
                                              bool occlusion) {
  return makeRaycastSource(scene, geo, occlusion);
}

std::unique_ptr<FormFactorSource> makeHybrid(const vk::Context& ctx, const Scene& scene, const Geometry& geo,
                                             bool occlusion) {
  const bool adaptive = scene.solver.refinement == Refinement::Adaptive;
  std::unique_ptr<FormFactorSource> hemicube = makeHemicube(ctx, scene, geo, occlusion);
  std::unique_ptr<RaycastSource> raycast = makeRaycastSource(scene, geo, occlusion, raysBesideDeviceNice(ctx));
  // The adaptive bake's elements smaller than a pixel take their share of the hemicube's
  // factor by analytic factors (formfactor/receiver_split.h).
  if (adaptive && splitsReceivers(geo.diagonal, scene.solver.hemicube_resolution, scene.solver.element_size))
    hemicube = std::make_unique<ReceiverSplitSource>(std::move(hemicube), geo, scene.solver.hemicube_resolution);
  return std::make_unique<HybridSource>(std::move(hemicube), std::move(raycast), geo,
                                        adaptive ? scene.solver.adaptive.near_field : scene.solver.hybrid.near_field);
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
    return std::make_unique<DirectFirstSource>(scene, geo, std::move(source),
                                               makeRaycastSource(scene, geo, occlusion, raysBesideDeviceNice(ctx)));
  }
  throw InputError(locate(scene.file, "/solver/form_factors", "unknown form-factor method"));
}

}  // namespace rad
