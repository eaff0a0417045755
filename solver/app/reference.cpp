#include "reference.h"

#include "flags.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/parallel.h"
#include "base/version.h"
#include "output/output.h"
#include "reference/image_compare.h"
#include "reference/path_tracer.h"
#include "scene/scene.h"

namespace rad {

const char* const kReferenceUsage = R"(usage: radiosity reference SCENE.json [flags]

Renders the scene's camera view with an independent brute-force Monte Carlo path tracer on
Embree (Lambertian surfaces, the scene's emitters one-sided unless two_sided, next-event
estimation and BSDF sampling combined by MIS, Russian roulette; the scene's point, spot and
directional lights by next-event estimation with a shadow ray, in the bake's units),
box-filtered over each pixel, at the camera's width x height. Writes, each atomically, into the output directory:
  radiance.exr     mean radiance L per pixel, linear float RGB (the bake's convention, B/pi)
  noise.exr        standard error of that mean per pixel and channel
  surface_id.exr   R: index of the surface the pixel-centre ray sees (-1: background; the
                   order of "surfaces" in reference.json), G: fraction of the pixel's samples
                   that saw that surface (1: no edge in the pixel), B: 0
  preview.png      tone-mapped as the bake's preview
  reference.json   spp, seconds, rays, mean relative standard error of Y over lit pixels,
                   scene, seed, camera, surface names, light names
Same seed, same image, whatever the thread count.

flags:
  --spp N          samples per pixel (default 64); the noise falls as 1/sqrt(N)
  --out DIR        output directory (default out/reference/<scene file stem>)
  --seed S         random seed (default 1)
  --threads N      worker threads (default: all hardware threads)
  --roulette-depth D  Russian roulette from bounce D on (default 3)
  --set KEY=JSON   set any scene key by dotted path, e.g. --set camera.width=128
  --merge DIR      (repeated, instead of SCENE.json) pool references of the same scene and
                   camera rendered with different seeds into --out DIR, as one of their
                   summed spp: the way to add samples to a reference
  --downsample F   (with --merge) also average F x F pixels into one: the reference of the same
                   camera at 1/F of the width and height, with F^2 times the spp
  --quiet          no progress output
  --help           this text
)";

const char* const kCompareUsage = R"(usage: radiosity compare IMAGE.exr REFERENCE [--json OUT] [--error-png OUT] [--floor F]

Per-pixel luminance error of IMAGE.exr against REFERENCE: a directory written by radiosity
reference (radiance.exr, and when there, noise.exr, surface_id.exr, reference.json) or an EXR.
Y = 0.2126 R + 0.7152 G + 0.0722 B. Over lit pixels (the reference shows a surface there and
its Y is above F x the mean Y of surface pixels; F = 0.01 by default), e = (Y_img - Y_ref) /
Y_ref: prints RMS, 95th and 99th percentile (nearest rank) of |e|, the mean signed and the max;
the same over interior pixels (no edge inside the pixel); the reference's own noise in the
same terms; and, with a surface-id image, each surface's mean Y against the reference's.
Definitions: solver/reference/image_compare.h.

flags:
  --json OUT       also write the statistics as JSON
  --error-png OUT  write the relative error as a picture: blue darker, red brighter than the
                   reference, saturated at 20%; black where pixels do not count
  --floor F        the floor as a fraction of the mean (default 0.01)
  --help           this text
)";

namespace {

nlohmann::json parseValue(const std::string& flag, const std::string& text) {
  if (auto v = parseFlagValue(text)) return *v;
  throw InputError(flag + ": expected a JSON value, got '" + text + "'");
}

long long integer(const std::string& flag, const std::string& v, long long lo, long long hi) {
  char* end = nullptr;
  long long n = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end || n < lo || n > hi)
    throw InputError(flag + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" +
                     v + "'");
  return n;
}

bool isFile(const std::string& p) { return std::filesystem::is_regular_file(p); }

std::string dirFile(const std::string& dir, const char* name) { return (std::filesystem::path(dir) / name).string(); }

// A directory written by `radiosity reference`, back as an image and its reference.json, with
// every file a merge needs.
ReferenceImage readReferenceDir(const std::string& dir, nlohmann::ordered_json& meta) {
  for (const char* f : {"radiance.exr", "noise.exr", "noise_y.exr", "surface_id.exr", "reference.json"})
    if (!isFile(dirFile(dir, f))) throw InputError(dir + ": no " + f + " (not a reference directory?)");
  ReferenceDir d = loadReferenceDir(dir);
  meta = std::move(d.meta);
  if (d.image.spp < 1) throw InputError(dir + "/reference.json: no spp");
  return std::move(d.image);
}

void writeReferenceDir(const std::string& outDir, const ReferenceImage& img, const nlohmann::ordered_json& j) {
  ensureWritableDirectory(outDir);
  ImageRGB noiseY;
  noiseY.width = img.radiance.width, noiseY.height = img.radiance.height;
  noiseY.rgb.resize(img.luminanceStdError.size() * 3);
  for (size_t i = 0; i < img.luminanceStdError.size(); ++i)
    noiseY.rgb[3 * i] = noiseY.rgb[3 * i + 1] = noiseY.rgb[3 * i + 2] = img.luminanceStdError[i];
  auto exr = [&](const char* name, const ImageRGB& im) {
    AtomicFile f(dirFile(outDir, name));
    writeExr(f, im);
    f.commit();
  };
  exr("radiance.exr", img.radiance);
  exr("noise.exr", img.stdError);
  exr("noise_y.exr", noiseY);
  exr("surface_id.exr", surfaceIdsAsImage(img.surfaces));
  {
    AtomicFile f(dirFile(outDir, "preview.png"));
    writePng(f, img.radiance.width, img.radiance.height, toneMapSrgb8(img.radiance));
    f.commit();
  }
  writeTextAtomic(dirFile(outDir, "reference.json"), j.dump(2) + "\n");
}

nlohmann::ordered_json fileDocs() {
  return {{"radiance.exr", "mean L per pixel, linear float RGB"},
          {"noise.exr", "standard error of the mean per pixel and channel"},
          {"noise_y.exr", "standard error of the mean of Y per pixel (all three channels)"},
          {"surface_id.exr", "R: surface index (-1 background), G: coverage, B: 0"},
          {"preview.png", "tone-mapped sRGB"}};
}

struct ReferenceArgs {
  std::string scenePath, outDir;
  std::vector<std::string> mergeDirs;
  int downsample = 1;
  std::vector<Override> overrides;
  ReferenceOptions opt;
  bool quiet = false;
  bool help = false;  // --help was given (and printed); nothing after it was read
};

ReferenceArgs parseReferenceArgs(const std::vector<std::string>& args) {
  ReferenceArgs r;
  ReferenceOptions& opt = r.opt;
  auto value = [&](size_t& i) -> const std::string& { return takeFlagValue(args, i); };
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kReferenceUsage, stdout);
      r.help = true;
      return r;
    } else if (a == "--spp") {
      opt.spp = int(integer(a, value(i), 1, 1 << 24));
    } else if (a == "--seed") {
      opt.seed = uint64_t(integer(a, value(i), 0, (1ll << 62)));
    } else if (a == "--roulette-depth") {
      opt.rouletteDepth = int(integer(a, value(i), 0, 256));
    } else if (a == "--threads") {
      opt.threads = unsigned(integer(a, value(i), 1, 4096));
    } else if (a == "--out") {
      r.outDir = value(i);
    } else if (a == "--merge") {
      r.mergeDirs.push_back(value(i));
    } else if (a == "--downsample") {
      r.downsample = int(integer(a, value(i), 1, 64));
    } else if (a == "--set") {
      const std::string& kv = value(i);
      size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) throw InputError("--set: expected KEY=JSON, got '" + kv + "'");
      r.overrides.emplace_back(kv.substr(0, eq), parseValue("--set " + kv.substr(0, eq), kv.substr(eq + 1)));
    } else if (a == "--quiet" || a == "-q") {
      r.quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      throw InputError("reference: unknown flag '" + a + "' (see radiosity reference --help)");
    } else if (r.scenePath.empty()) {
      r.scenePath = a;
    } else {
      throw InputError("reference: one scene file expected, got a second: '" + a + "'");
    }
  }
  return r;
}

// reference --merge: the given reference directories, merged (and downsampled) into --out.
int mergeReferenceDirs(const ReferenceArgs& r) {
  if (!r.scenePath.empty()) throw InputError("reference --merge: takes reference directories, not a scene file");
  if (r.outDir.empty()) throw InputError("reference --merge: expected --out DIR");
  std::vector<ReferenceImage> parts;
  nlohmann::ordered_json meta, first;
  nlohmann::json sources = nlohmann::json::array();
  for (const std::string& d : r.mergeDirs) {
    parts.push_back(readReferenceDir(d, meta));
    if (first.empty()) first = meta;
    if (meta.value("scene", "") != first.value("scene", "") || meta["camera"] != first["camera"])
      throw InputError(d + ": another scene or camera than " + r.mergeDirs[0]);
    sources.push_back({{"dir", d}, {"spp", parts.back().spp}, {"seed", meta.value("seed", uint64_t(0))},
                       {"seconds", parts.back().seconds}});
  }
  const ReferenceImage img = downsampleReference(mergeReferences(parts), r.downsample);
  nlohmann::ordered_json j = first;
  if (r.downsample > 1) {
    j["camera"]["width"] = img.radiance.width;
    j["camera"]["height"] = img.radiance.height;
    j["downsampled"] = r.downsample;
  }
  j["spp"] = img.spp;
  j["seed"] = "merged";
  j["seconds"] = img.seconds;
  j["rays"] = img.rays;
  j["mean_relative_standard_error"] = img.meanRelativeStdError;
  j["lit_pixels"] = img.litPixels;
  j["merged_from"] = sources;
  writeReferenceDir(r.outDir, img, j);
  std::printf("reference: merged %zu references, %d spp, %.1f s of rendering, mean relative standard error %.3g%%\n",
              parts.size(), img.spp, img.seconds, 100 * img.meanRelativeStdError);
  return 0;
}

// reference.json of a rendered reference.
nlohmann::ordered_json renderedJson(const Scene& scene, const std::string& scenePath, const ReferenceOptions& opt,
                                    const ReferenceImage& img) {
  const Camera& cam = *scene.camera;
  nlohmann::json surfaces = nlohmann::json::array();
  for (const Surface& s : scene.surfaces) surfaces.push_back(s.name);
  nlohmann::ordered_json j;
  j["version"] = RADIOSITY_VERSION;
  j["scene"] = scenePath;
  j["spp"] = img.spp;
  j["seed"] = opt.seed;
  j["roulette_depth"] = opt.rouletteDepth;
  j["threads"] = opt.threads ? opt.threads : hardwareThreads();
  j["seconds"] = img.seconds;
  j["rays"] = img.rays;
  j["mean_relative_standard_error"] = img.meanRelativeStdError;
  j["lit_pixels"] = img.litPixels;
  j["lit_definition"] = "surface pixel with Y above 0.01 x the mean Y of surface pixels; Y Rec. 709";
  j["camera"] = {{"position", {cam.position.x, cam.position.y, cam.position.z}},
                 {"look_at", {cam.look_at.x, cam.look_at.y, cam.look_at.z}},
                 {"up", {cam.up.x, cam.up.y, cam.up.z}},
                 {"fov_y_deg", cam.fov_y_deg},
                 {"width", cam.width},
                 {"height", cam.height}};
  j["surfaces"] = surfaces;
  nlohmann::json lights = nlohmann::json::array();
  for (const Light& l : scene.lights) lights.push_back(l.name);
  j["lights"] = lights;
  j["files"] = fileDocs();
  return j;
}

}  // namespace

int referenceCommand(const std::vector<std::string>& args) {
  ReferenceArgs r = parseReferenceArgs(args);
  if (r.help) return 0;
  if (r.downsample > 1 && r.mergeDirs.empty()) throw InputError("--downsample: only with --merge");
  if (!r.mergeDirs.empty()) return mergeReferenceDirs(r);
  if (r.scenePath.empty()) throw InputError("reference: expected a scene file (see radiosity reference --help)");
  const Scene scene = loadScene(r.scenePath, r.overrides);
  std::string outDir = r.outDir;
  if (outDir.empty()) outDir = "out/reference/" + std::filesystem::path(r.scenePath).stem().string();
  ensureWritableDirectory(outDir);
  ReferenceOptions& opt = r.opt;
  if (!r.quiet) {
    for (const std::string& w : scene.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    opt.progress = [](double f) { std::fprintf(stderr, "\rreference: %3d%%", int(f * 100 + 0.5)); };
  }
  const ReferenceImage img = renderReference(scene, opt);
  if (!r.quiet) std::fputc('\n', stderr);

  writeReferenceDir(outDir, img, renderedJson(scene, r.scenePath, opt, img));
  const Camera& cam = *scene.camera;
  std::printf("reference: %dx%d, %d spp, %.1f s (%.2f Mrays/s), mean relative standard error %.3g%% over %zu lit pixels\n",
              cam.width, cam.height, img.spp, img.seconds, img.rays / std::max(img.seconds, 1e-9) * 1e-6,
              100 * img.meanRelativeStdError, img.litPixels);
  std::printf("results in %s/\n", outDir.c_str());
  return 0;
}

namespace {

struct CompareArgs {
  std::string imagePath, refPath, jsonOut, errorPng;
  CompareInputs in;  // --floor; the rest is filled in from the reference
  bool help = false;  // --help was given (and printed); nothing after it was read
};

CompareArgs parseCompareArgs(const std::vector<std::string>& args) {
  CompareArgs c;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw InputError(a + ": expected a value");
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kCompareUsage, stdout);
      c.help = true;
      return c;
    } else if (a == "--json") {
      c.jsonOut = value();
    } else if (a == "--error-png") {
      c.errorPng = value();
    } else if (a == "--floor") {
      const std::string& v = value();
      char* end = nullptr;
      double f = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(f >= 0.0 && f < 1.0)) throw InputError("--floor: expected a fraction in [0, 1), got '" + v + "'");
      c.in.floorFraction = f;
    } else if (!a.empty() && a[0] == '-') {
      throw InputError("compare: unknown flag '" + a + "' (see radiosity compare --help)");
    } else if (c.imagePath.empty()) {
      c.imagePath = a;
    } else if (c.refPath.empty()) {
      c.refPath = a;
    } else {
      throw InputError("compare: expected IMAGE.exr and REFERENCE, got a third: '" + a + "'");
    }
  }
  return c;
}

void printCompare(const CompareResult& r, const CompareInputs& in, const CompareArgs& c) {
  std::printf("%s against %s: %dx%d, floor %.4g (%.3g x mean Y %.4g)\n", c.imagePath.c_str(), c.refPath.c_str(),
              r.width, r.height, r.floor, r.floorFraction, r.referenceMeanY);
  auto line = [&](const char* what, const ErrorStats& s) {
    std::printf("  %-9s %7zu px  rms %6.2f%%  p95 %6.2f%%  p99 %6.2f%%  mean %+6.2f%%  max %6.1f%%", what, s.pixels,
                100 * s.rms, 100 * s.p95, 100 * s.p99, 100 * s.meanSigned, 100 * s.max);
    if (s.referenceNoiseRms > 0)
      std::printf("  (reference noise rms %.2f%%; noise-corrected rms %.2f%%)", 100 * s.referenceNoiseRms,
                  100 * s.noiseCorrectedRms);
    std::printf("\n");
  };
  line("all", r.all);
  if (in.ids) line("interior", r.interior);
  if (!r.surfaces.empty()) {
    std::printf("  per surface (mean Y over its lit interior pixels):\n");
    for (const SurfaceError& s : r.surfaces)
      std::printf("    %-20s %7zu px  image %.5g  reference %.5g  %+6.2f%%\n", s.name.c_str(), s.pixels, s.meanImage,
                  s.meanReference, 100 * s.relError);
  }
}

}  // namespace

int compareCommand(const std::vector<std::string>& args) {
  CompareArgs c = parseCompareArgs(args);
  if (c.help) return 0;
  CompareInputs& in = c.in;
  if (c.refPath.empty()) throw InputError("compare: expected IMAGE.exr and REFERENCE (see radiosity compare --help)");
  if (!isFile(c.imagePath)) throw InputError("compare: no such file '" + c.imagePath + "'");
  ReferenceDir refDir;
  if (std::filesystem::is_directory(c.refPath)) {
    refDir = loadReferenceDir(c.refPath);
    const double floorFraction = in.floorFraction;
    in = refDir.inputs(floorFraction);
  } else {
    if (!isFile(c.refPath)) throw InputError("compare: no such file '" + c.refPath + "'");
    refDir.image.radiance = readExr(c.refPath);
  }
  const ImageRGB image = readExr(c.imagePath);
  const ImageRGB& ref = refDir.image.radiance;
  const CompareResult r = compareImages(image, ref, in);
  printCompare(r, in, c);
  if (!c.errorPng.empty()) {
    AtomicFile f(c.errorPng);
    writePng(f, r.width, r.height, errorPictureRgb8(r));
    f.commit();
  }
  if (!c.jsonOut.empty()) {
    nlohmann::json j = compareJson(r);
    j["image"] = c.imagePath;
    j["reference"] = c.refPath;
    writeTextAtomic(c.jsonOut, j.dump(2) + "\n");
  }
  return 0;
}

}  // namespace rad
