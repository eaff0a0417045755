// The radiosity command: subcommands wire the floors together.
#include <algorithm>
#include <csignal>
#include <cmath>
#include <unistd.h>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "audit.h"
#include "flags.h"
#include "base/version.h"
#include "bake.h"
#include "bench.h"
#include "debug_views.h"
#include "reference.h"
#include "render.h"
#include "base/error.h"
#include "base/process_memory.h"
#include "base/stop.h"
#include "scene/override_check.h"
#include "vk_check.h"

namespace {

// The process's stop request (base/stop.h): loading and meshing poll it too, not only shooting.
std::atomic<int>& g_stop = rad::stopRequest();

// The command line as given, for run.json.
std::string g_commandLine;

void onSignal(int sig) {
  // Said at once (write(2) is async-signal-safe), since the batch in flight may take a while.
  static const char kStopping[] =
      "\nradiosity: stopping after the batch in flight and writing the state reached (before the solve: nothing); "
      "a second signal ends it at once\n";
  if (g_stop.exchange(sig) == 0 && ::write(STDERR_FILENO, kStopping, sizeof kStopping - 1) < 0) {
    // nothing to do: the stop request stands
  }
  std::signal(sig, SIG_DFL);  // a second signal ends the process at once
}

const char* kUsage = R"(radiosity: bakes diffuse global illumination (radiosity) with Vulkan hemicubes

usage:
  radiosity bake SCENE.json [flags]   progressive-refinement bake of a scene
  radiosity audit SCENE.json [flags]  visibility audit: hemicube item buffers against Embree rays
  radiosity bench EXPERIMENT.json     benchmark sweep: what accuracy costs in time (bench/README.md)
  radiosity reference SCENE.json      path-traced reference image of the camera view (Embree)
  radiosity render BAKE_DIR [flags]   draws a bake's saved solution again: another camera, a
                                      technique of the thesis (C, CA, CAD, CAS, CADS) or R, RS
  radiosity compare IMAGE.exr REF     per-pixel luminance error of an image against a reference
  radiosity --help                    this text
  radiosity --version                 the version
  radiosity COMMAND --help            a command's flags

Exit codes: 0 ok; 1 runtime failure (device, I/O, interrupted, non-finite radiosity, an audit
over --fail-above); 2 bad input or usage (also: another bake holds the output directory); 3 a
bake stopped at max_shots with --require-converged.
)";

const char* kBakeUsage = R"(usage: radiosity bake SCENE.json [flags]

Bakes SCENE.json (format: docs/scene-format.md) and writes, each atomically, into the output
directory: radiance.exr (camera view, linear radiance B/pi, float RGB), preview.png (tone-mapped
sRGB), baked.glb and baked.ply (the baked mesh with per-vertex colour and radiance B/pi),
surfaces.csv (per surface name: area, mean radiosity B, element count), convergence.csv
(per shot: seconds, unshot fraction), run.json (settings, device, counts, timings, what
refinement did, the effect plan, what the lights delivered), render.bin (the solution as shown, for radiosity render), convergence.png (unshot fraction against seconds and shots, drawn by
gnuplot). The images need a "camera" in the scene. Progress goes to stderr: the stage, unshot
fraction and tolerance, progress on a log scale, the time left at the measured rate and
hemicubes per second, and the effect plan ("effects: interreflection yes, occlusion no,
..."): effects the scene cannot show (no reflective surface lit, nothing that can block
anything) are not simulated. The first Ctrl-C stops after the batch in flight and writes the state
reached; a second ends the bake at once. With --lightmap also lightmap.exr, lightmap.png and
baked_lightmap.glb; with --debug-view, debug_NAME.png and debug_shots.csv.
By default (solver.refinement "adaptive") the emitters' rows and every near field are ray-cast
and images and meshes show a display mesh refined where the direct light changes, the direct
light evaluated at its vertices; --set solver.refinement=uniform is the plain per-element bake.
A scene's point, spot and directional lights are shot first through item buffers on the device
(solver.light_method "raster", at solver.light_resolution); "raycast" uses shadow rays instead.

Every bake also writes state.bin, the solver's state, which --resume goes on from.

flags (each also as --flag=value):
  --device auto|cpu|gpu|N  Vulkan device: auto prefers a discrete GPU, then an integrated one,
                           then the CPU driver (lavapipe); cpu and gpu insist; N picks by index
                           (default auto)
  --out DIR                output directory (default out/<scene file stem>)
  --resume DIR             go on from DIR/state.bin (an earlier bake of this scene, e.g. with a
                           larger --tolerance, or one interrupted): neither the shots it made nor
                           the form-factor rows it kept are made again, so it costs only what the
                           new tolerance adds; refused (exit 2) when the scene, mesh, form-factor
                           settings or the radiosity version differ, or the file is truncated or
                           corrupt
  --form-factors hemicube|raycast|hybrid
                           solver.form_factors: hemicube (one device render of 5 faces per
                           shooter: cheapest on a GPU, R^2 pixels whatever the scene), raycast
                           (Embree on the CPU: elements x raycast.shadow_rays rays per shooter,
                           exact factors, slow for large meshes), hybrid (hemicube plus the
                           shooter's near field ray-cast: a little more than hemicube); the
                           adaptive default turns hemicube into hybrid and ray-casts emitters
  --samples S              hemicubes per shooter, solver.hemicube_samples (S times the hemicube
                           cost, less hemicube noise)
  --hemicube R             hemicube resolution, solver.hemicube_resolution (even)
  --patch-size X           shooter patch edge, solver.patch_size (scene units)
  --element-size X         receiver element edge, solver.element_size (scene units)
  --tolerance T            stop when unshot / emitted power < T, solver.tolerance
  --max-shots N            stop after N shots, solver.max_shots
  --seed S                 seed of the random hemicube rotations, solver.seed
  --batch B                hemicubes per device batch, solver.batch (0 = automatic)
  --matrix-budget-mb MB    memory for cached form-factor rows, solver.matrix_budget_mb
  --set KEY=JSON           set any scene key by dotted path, e.g. --set camera.width=256
  --accumulate device|cpu|device_float
                           sum delta form factors in a compute shader with fixed-point atomics
                           (device, default: deterministic), read the item buffers back and sum
                           them on the CPU (cpu), or with float atomics (device_float: order-
                           dependent, to measure what determinism costs)
  --ambient                add the ambient term (Cohen et al. 1988) to the images
  --exposure EV            exposure compensation in stops: linear radiance x 2^EV before the
                           view transform (default 0), for preview.png, snapshots and baked.glb
  --fixed-exposure         exposure 2^EV alone instead of one chosen from the image (log-average
                           luminance to 0.18), so previews of two bakes compare; Reinhard's white
                           point is then 4 (two stops above display white)
  --view-transform reinhard|pbr_neutral
                           radiance to display: extended Reinhard on luminance (default; white
                           point from the image) or Khronos PBR Neutral; run.json "display"
                           records the exposure and transform used
  --snapshot-every S       rewrite preview.png in the output directory every S seconds during
                           the solve (each complete, renamed into place), so an image viewer that
                           reloads shows the bake converge; 0: none (default: 2 when stderr is a
                           terminal, else 0; spaced out further when one takes over S/9, so
                           they take at most a tenth of the solve; at most one per batch of
                           hemicubes, since they are taken between shots). Snapshots show the
                           per-element vertex averages of the current solution (the uniform
                           display), at one sample per pixel; the adaptive display is built at
                           the end. The final files are the same with or without them; a failed
                           bake puts the old files back.
  --snapshot-exr           snapshots of radiance.exr too
  --lightmap               also write the lightmap atlas: lightmap.exr (linear radiance B/pi,
                           float RGB; one chart per planar surface piece, texels element_size /
                           2^solver.adaptive.max_depth, gutters dilated), lightmap.png (tone-mapped
                           as preview.png) and baked_lightmap.glb (the mesh with TEXCOORD_1
                           showing the atlas); run.json "lightmap" lists the charts
  --debug-view V[,V...]    false-colour camera views, debug_V.png each (needs a camera):
                           elements, patches (the grids, edges dark), shots (how often each patch
                           shot, also debug_shots.csv), leaks (where the visibility audit finds
                           raster and rays disagreeing, 64 shooters); repeatable
  --require-converged      exit 3 when the bake stops at max_shots before the tolerance (the
                           outputs are written either way; run.json says "converged": false)
  --quiet                  print nothing but errors (no progress, warnings or summary; run.json
                           holds the warnings)
  --help                   this text

Compiled pipelines are cached in $XDG_CACHE_HOME/radiosity (else ~/.cache/radiosity), one
file per device and driver; a corrupt or stale file is ignored with a note.
RADIOSITY_PIPELINE_CACHE=0 turns the cache off. On a GPU, rows are made on a worker thread
while the solver shoots, a batch in 4 slices after the shooter's row, with the same result bit
for bit; RADIOSITY_OVERLAP=N takes N slices (1-64), 0 (the default on a CPU device) makes each
batch at once before its first shot. RADIOSITY_VALIDATION=1 turns on the Khronos validation
layer (Debian: vulkan-validationlayers), which prints what it finds to stdout.

Exit codes: 0 ok; 1 runtime failure (device, I/O, interrupted, non-finite radiosity); 2 bad
input or usage (also: another bake holds --out); 3 not converged with --require-converged.
)";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

nlohmann::json parseValue(const std::string& flag, const std::string& text) {
  if (auto v = rad::parseFlagValue(text)) return *v;
  throw UsageError(flag + ": expected a JSON value (a number, string, true/false), got '" + text + "'");
}

const std::string& flagValue(const std::vector<std::string>& args, size_t& i) { return rad::takeFlagValue(args, i); }

// Flags that set scene keys: those in `keyed` (flag, dotted key), and --set KEY=JSON. Returns
// whether args[i] was one (and consumes its value).
bool takeSceneFlag(const std::vector<std::string>& args, size_t& i,
                   std::span<const std::pair<const char*, const char*>> keyed, std::vector<rad::Override>& out) {
  const std::string& a = args[i];
  for (auto [flag, key] : keyed)
    if (a == flag) {
      out.emplace_back(key, parseValue(a, flagValue(args, i)));
      rad::checkSolverOverride(out.back(), a);  // a bad value blames the flag, not the scene file
      return true;
    }
  if (a != "--set") return false;
  const std::string& kv = flagValue(args, i);
  size_t eq = kv.find('=');
  if (eq == std::string::npos || eq == 0) throw UsageError("--set: expected KEY=JSON, got '" + kv + "'");
  const std::string source = "--set " + kv.substr(0, eq);
  out.emplace_back(kv.substr(0, eq), parseValue(source, kv.substr(eq + 1)));
  rad::checkSolverOverride(out.back(), source);
  return true;
}

// The flags bake and audit share (--device, --out, --quiet) and their scene file, tried after a
// command's own flags: takes args[i], or throws for an unknown flag or a second scene file.
template <class Options>
void takeSharedFlag(const std::vector<std::string>& args, size_t& i, const std::string& command, Options& o) {
  const std::string& a = args[i];
  if (a == "--device") {
    o.device = flagValue(args, i);
  } else if (a == "--out") {
    o.outDir = flagValue(args, i);
  } else if (a == "--quiet" || a == "-q") {
    o.progress = false;
    if constexpr (requires { o.quiet; }) o.quiet = true;
  } else if (!a.empty() && a[0] == '-') {
    throw UsageError(command + ": unknown flag '" + a + "' (see radiosity " + command + " --help)");
  } else if (o.scenePath.empty()) {
    o.scenePath = a;
  } else {
    throw UsageError(command + ": one scene file expected, got a second: '" + a + "'");
  }
}

double numberFlag(const std::string& flag, const std::string& v, double lo, double hi, const char* what) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !std::isfinite(x) || x < lo || x > hi)
    throw UsageError(flag + ": expected " + what + ", got '" + v + "'");
  return x;
}

// --exposure, --fixed-exposure, --view-transform, --snapshot-every, --snapshot-exr.
bool takeDisplayFlag(const std::vector<std::string>& args, size_t& i, rad::BakeOptions& o) {
  const std::string& a = args[i];
  if (a == "--exposure") {
    o.display.ev = numberFlag(a, flagValue(args, i), -64, 64, "a number of stops in [-64, 64]");
  } else if (a == "--fixed-exposure") {
    o.display.fixedExposure = true;
  } else if (a == "--view-transform") {
    const std::string& v = flagValue(args, i);
    std::string names;
    for (const rad::ViewTransformName& t : rad::kViewTransforms) {
      if (v == t.name) {
        o.display.transform = t.transform;
        return true;
      }
      names += std::string(names.empty() ? "" : " or ") + t.name;
    }
    throw UsageError("--view-transform: expected " + names + ", got '" + v + "'");
  } else if (a == "--snapshot-every") {
    o.snapshotEvery = numberFlag(a, flagValue(args, i), 0, 86400, "seconds in [0, 86400]");
  } else if (a == "--snapshot-exr") {
    o.snapshotExr = true;
  } else {
    return false;
  }
  return true;
}

int bake(const std::vector<std::string>& args) {
  rad::BakeOptions o;
  bool requireConverged = false;
  auto value = [&](size_t& i) -> const std::string& { return flagValue(args, i); };
  const std::pair<const char*, const char*> keyed[] = {
      {"--hemicube", "solver.hemicube_resolution"}, {"--patch-size", "solver.patch_size"},
      {"--element-size", "solver.element_size"},   {"--tolerance", "solver.tolerance"},
      {"--max-shots", "solver.max_shots"},         {"--seed", "solver.seed"},
      {"--batch", "solver.batch"},                 {"--matrix-budget-mb", "solver.matrix_budget_mb"},
      {"--form-factors", "solver.form_factors"},   {"--samples", "solver.hemicube_samples"}};
  for (size_t i = 0; i < args.size(); ++i) {
    if (takeSceneFlag(args, i, keyed, o.overrides)) continue;
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kBakeUsage, stdout);
      return 0;
    } else if (a == "--accumulate") {
      const std::string& v = value(i);
      if (v != "device" && v != "cpu" && v != "device_float")
        throw UsageError("--accumulate: expected device, cpu or device_float, got '" + v + "'");
      o.overrides.emplace_back("solver.accumulation", v);
    } else if (a == "--resume") {
      o.resumeDir = value(i);
    } else if (a == "--ambient") {
      o.ambient = true;
    } else if (takeDisplayFlag(args, i, o)) {
      continue;
    } else if (a == "--lightmap") {
      o.lightmap = true;
    } else if (a == "--debug-view") {
      std::string list = value(i) + ",";
      for (size_t at = 0, comma; (comma = list.find(',', at)) != std::string::npos; at = comma + 1) {
        const std::string v = list.substr(at, comma - at);
        if (!rad::isDebugView(v))
          throw UsageError("--debug-view: expected elements, patches, shots or leaks, got '" + v + "'");
        if (std::find(o.debugViews.begin(), o.debugViews.end(), v) == o.debugViews.end()) o.debugViews.push_back(v);
      }
    } else if (a == "--require-converged") {
      requireConverged = true;
    } else {
      takeSharedFlag(args, i, "bake", o);
    }
  }
  if (o.scenePath.empty()) throw UsageError("bake: expected a scene file (see radiosity bake --help)");
  o.stopSignal = &g_stop;
  o.commandLine = g_commandLine;
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  rad::BakeResult r = rad::runBake(o);
  const rad::BakeOutcome& res = r.report.result;
  const std::string_view rows = rad::methodInfo(res.method).rowName;
  if (!o.quiet) {
    std::printf("%s after %lld shots, %llu %.*s, %.2f s (unshot fraction %.3g)\n",
                r.interrupted ? "interrupted" : r.converged ? "converged" : "stopped at max_shots",
                (long long)res.shots, (unsigned long long)res.rows, int(rows.size()), rows.data(),
                r.report.timings.total, res.unshotFraction);
    std::printf("results in %s/\n", r.outDir.c_str());
    for (const std::string& f : r.files) std::printf("  %s\n", f.c_str());
  }
  if (r.interrupted) {
    std::fprintf(stderr, "radiosity: interrupted by signal %d; outputs hold the state reached (not converged)\n",
                 g_stop.load());
    return 1;
  }
  if (requireConverged && !r.converged) {
    std::fprintf(stderr, "radiosity: not converged (stopped at max_shots) and --require-converged was given\n");
    return 3;
  }
  return 0;
}

const char* kAuditUsage = R"(usage: radiosity audit SCENE.json [flags]

Visibility audit of the raster path: renders the hemicubes of a sample of shooters, casts one
Embree ray from the same eye through every pixel centre, and counts the pixels, and the
form-factor weight (each pixel's delta form factor; a hemisphere sums to 1), where the item
buffer names another element than the ray's first front-face hit. Mismatches are split into
kinds: neighbour (another element of the same surface: an edge between elements), other
(another surface), raster_only (the item buffer shows an element where the ray sees none or a
back face: a leak), ray_only (a hole) and near_plane (the ray's hit is nearer than the near
plane). Prints the totals and the worst shooters; writes audit.json (atomically) into the
output directory.

flags:
  --shooters N             shooters to audit, spread evenly over the patches (default 64)
  --worst N                shooters listed as the worst (default 10)
  --device auto|cpu|gpu|N  Vulkan device, as for bake (default auto)
  --out DIR                output directory (default out/<scene file stem>)
  --hemicube R             hemicube resolution, solver.hemicube_resolution (even)
  --patch-size X           shooter patch edge, solver.patch_size (scene units)
  --element-size X         receiver element edge, solver.element_size (scene units)
  --seed S                 seed of the random hemicube rotations, solver.seed
  --set KEY=JSON           set any scene key by dotted path, e.g. --set solver.hemicube_samples=4
  --fail-above F           fail (exit 1) when more than the fraction F in [0, 1] of the
                           form-factor weight is mismatched other than between neighbours
                           (e.g. 0.001); audit.json is written either way, with "passed"
  --quiet                  no progress output
  --help                   this text

Exit codes: 0 audited (and passed --fail-above, if given); 1 runtime failure or --fail-above
exceeded; 2 bad input or usage.
)";

int audit(const std::vector<std::string>& args) {
  rad::AuditOptions o;
  auto value = [&](size_t& i) -> const std::string& { return flagValue(args, i); };
  auto count = [&](size_t& i) {
    const std::string& flag = args[i];
    const std::string& v = value(i);
    char* end = nullptr;
    long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end || n < 1 || n > 1000000)
      throw UsageError(flag + ": expected an integer in [1, 1000000], got '" + v + "'");
    return int(n);
  };
  const std::pair<const char*, const char*> keyed[] = {{"--hemicube", "solver.hemicube_resolution"},
                                                       {"--patch-size", "solver.patch_size"},
                                                       {"--element-size", "solver.element_size"},
                                                       {"--seed", "solver.seed"}};
  for (size_t i = 0; i < args.size(); ++i) {
    if (takeSceneFlag(args, i, keyed, o.overrides)) continue;
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kAuditUsage, stdout);
      return 0;
    } else if (a == "--shooters") {
      o.shooters = count(i);
    } else if (a == "--worst") {
      o.worst = count(i);
    } else if (a == "--fail-above") {
      const std::string& v = value(i);
      char* end = nullptr;
      double f = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(f >= 0.0 && f <= 1.0))
        throw UsageError("--fail-above: expected a fraction in [0, 1], got '" + v + "'");
      o.failAbove = f;
    } else {
      takeSharedFlag(args, i, "audit", o);
    }
  }
  if (o.scenePath.empty()) throw UsageError("audit: expected a scene file (see radiosity audit --help)");
  rad::AuditResult r = rad::runAudit(o);
  const auto& c = r.report["counts"];
  std::printf("audit of %zu shooters (%llu hemicubes, R = %u) of %zu patches: %llu pixels\n",
              c["shooters"].get<size_t>(), (unsigned long long)c["hemicubes"].get<uint64_t>(),
              r.report["hemicube"]["resolution"].get<uint32_t>(), c["patches"].get<size_t>(),
              (unsigned long long)c["pixels"].get<uint64_t>());
  std::printf("mismatched: %.4f%% of pixels, %.4f%% of form-factor weight\n", 100 * r.pixelMismatch,
              100 * r.weightMismatch);
  for (auto& [kind, v] : r.report["kinds"].items())
    std::printf("  %-12s %9llu pixels  %.4f%% of weight\n", kind.c_str(),
                (unsigned long long)v["pixels"].get<uint64_t>(), 100 * v["weight_fraction"].get<double>());
  std::printf("worst shooters (share of their hemisphere mismatched):\n");
  for (const auto& w : r.report["worst"])
    std::printf("  patch %-6u %-20s %.4f%% of weight, %llu pixels\n", w["patch"].get<uint32_t>(),
                w["surface"].get<std::string>().c_str(), 100 * w["weight_mismatch"].get<double>(),
                (unsigned long long)w["mismatched_pixels"].get<uint64_t>());
  for (const std::string& f : r.files) std::printf("wrote %s\n", f.c_str());
  if (o.failAbove >= 0.0) {
    std::printf("%s: %.4f%% of form-factor weight mismatched other than between neighbours (limit %.4f%%)\n",
                r.passed ? "passed" : "FAILED", 100 * r.harmfulMismatch, 100 * o.failAbove);
    if (!r.passed) {
      std::fprintf(stderr, "radiosity: audit failed: %.4f%% of the form-factor weight mismatched other than between "
                   "neighbours, above --fail-above %.4f%% (per-shooter detail in audit.json)\n",
                   100 * r.harmfulMismatch, 100 * o.failAbove);
      return 1;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  rad::keepFreedMemory();
  for (int i = 0; i < argc; ++i) {
    const std::string a = i == 0 ? "radiosity" : argv[i];
    const bool quote = a.empty() || a.find_first_of(" \t\"'\\$") != std::string::npos;
    g_commandLine += (i ? " " : "") + (quote ? "'" + a + "'" : a);
  }
  const std::vector<std::string> args = rad::splitFlagValues({argv + 1, argv + argc});
  try {
    if (args.empty()) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (args[0] == "--version") {
      std::puts("radiosity " RADIOSITY_VERSION);
      return 0;
    }
    if (args[0] == "bake") return bake({args.begin() + 1, args.end()});
    if (args[0] == "audit") return audit({args.begin() + 1, args.end()});
    if (args[0] == "render") return rad::renderCommand({args.begin() + 1, args.end()});
    if (args[0] == "reference") return rad::referenceCommand({args.begin() + 1, args.end()});
    if (args[0] == "compare") return rad::compareCommand({args.begin() + 1, args.end()});
    if (args[0] == "bench") return rad::bench::command({args.begin() + 1, args.end()});
    throw UsageError("unknown command '" + args[0] + "' (see radiosity --help)");
  } catch (const UsageError& e) {
    std::fprintf(stderr, "radiosity: %s\n", e.what());
    return 2;
  } catch (const rad::InputError& e) {
    std::fprintf(stderr, "radiosity: %s\n", e.what());
    return 2;
  } catch (const rad::vk::DeviceError& e) {
    std::fprintf(stderr, "radiosity: device failure: %s\nEarlier outputs were left as they were.\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "radiosity: %s\n", e.what());
    return 1;
  }
}
