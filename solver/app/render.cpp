#include "render.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <unordered_map>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "base/error.h"
#include "base/input_file.h"
#include "camera_view.h"
#include "context.h"
#include "flags.h"
#include "output/output.h"
#include "output/render_data.h"
#include "scene/camera_json.h"
#include "vk_check.h"

namespace rad {

const char* const kRenderUsage = R"(usage: radiosity render BAKE_DIR [flags]

Draws the solution a bake saved in BAKE_DIR/render.bin again, without solving: from the bake's
camera or another, with one of the techniques of the seed thesis (docs/render.md):
  C     material colour (reflectance), unlit
  CA    emission / pi + reflectance x ambient (the solution's mean reflected radiance)
  CAD   CA + diffuse from the local lights: reflectance / pi x irradiance
  CAS   CA + normalized Phong specular: specular x (n + 2) / (2 pi) x max(0, r.v)^n x irradiance
  CADS  CA + diffuse + specular
  R     the radiosity solution (the bake's radiance.exr, bit for bit, from its camera; not
        lit, so --per-pixel and --per-vertex change nothing)
  RS    R + the Phong specular highlights, per pixel
The local lights are the scene's lights and each emitting surface's centroid (a point with a
cosine lobe, its power emission x area); no shadows. Writes render.exr (linear radiance, float
RGB) and render.png (tone-mapped sRGB) atomically into --out.

flags:
  --technique T          C, CA, CAD, CAS, CADS, R or RS (default R)
  --per-vertex           light at the vertices, interpolated (Gouraud; default but for RS)
  --per-pixel            light per pixel, normals interpolated (Phong; default for RS)
  --camera FILE          the "camera" of a JSON file (a scene file, or {"camera": {...}})
                         instead of the bake's
  --set camera.KEY=JSON  set a camera key, e.g. --set camera.width=1024
  --size WxH             camera.width and camera.height
  --exposure EV          tone map of render.png: scale radiance by 2^EV (default: chosen from
                         the image, as the bake's preview.png)
  --supersample S        samples per pixel along each axis, box-filtered (default 2, as the bake)
  --frames N             then draw N more frames (after the image, which warms up) and print
                         frames per second: wall clock per frame, each submitted and waited for,
                         and the device time between timestamps around the draw
  --device auto|cpu|gpu|N  Vulkan device, as for bake (default auto)
  --out DIR              output directory (default BAKE_DIR/render)
  --quiet                no device line on stderr
  --help                 this text

Exit codes: 0 ok; 1 runtime failure (device, I/O); 2 bad input or usage (also: no, a corrupt or
a foreign render.bin).
)";

namespace {

// One row per technique: its name, the shading terms, and whether it lights per pixel by default.
struct Technique {
  const char* name;
  uint32_t flags;
  bool perPixel;
};
constexpr Technique kTechniques[] = {
    {"C", RAD_SHADE_COLOUR, false},
    {"CA", RAD_SHADE_AMBIENT, false},
    {"CAD", RAD_SHADE_AMBIENT | RAD_SHADE_DIFFUSE, false},
    {"CAS", RAD_SHADE_AMBIENT | RAD_SHADE_SPECULAR, false},
    {"CADS", RAD_SHADE_AMBIENT | RAD_SHADE_DIFFUSE | RAD_SHADE_SPECULAR, false},
    {"R", RAD_SHADE_RADIOSITY, false},  // drawn by the bake's own camera view
    {"RS", RAD_SHADE_RADIOSITY | RAD_SHADE_SPECULAR, true},
};

const Technique& findTechnique(const std::string& name) {
  std::string names;
  for (const Technique& t : kTechniques) {
    if (name == t.name) return t;
    names += std::string(names.empty() ? "" : ", ") + t.name;
  }
  throw InputError("--technique: expected one of " + names + ", got '" + name + "'");
}

glm::vec4 v4(const glm::dvec3& v, double w) { return glm::vec4(glm::vec3(v), float(w)); }

// The local light sources: the scene's lights, then each emitter's centroid (docs/render.md).
std::vector<gpu::ViewLight> localLights(const RenderData& d) {
  std::vector<gpu::ViewLight> out;
  const double toIntensity = 1.0 / (4.0 * M_PI);  // a point light's flux spread over the sphere
  for (const Light& l : d.lights) {
    const glm::dvec3 dir = glm::length(l.direction) > 0 ? glm::normalize(l.direction) : glm::dvec3(0, 0, -1);
    if (l.type == LightType::Directional) {
      out.push_back({v4(glm::dvec3(0.0), RAD_LIGHT_DIRECTIONAL), v4(dir, 0), v4(l.irradiance, 0)});
    } else if (l.type == LightType::Spot) {
      const double outer = std::cos(glm::radians(l.cone_angle_deg));
      const double inner = std::cos(glm::radians(std::max(l.cone_angle_deg - l.falloff_angle_deg, 0.0)));
      out.push_back({v4(l.position, RAD_LIGHT_SPOT), v4(dir, outer),
                     v4(l.power * toIntensity, std::max(inner, outer + 1e-6))});
    } else {
      out.push_back({v4(l.position, RAD_LIGHT_POINT), v4(dir, -2.0), v4(l.power * toIntensity, 0)});
    }
  }
  for (const EmitterLight& e : d.emitters) {
    if (glm::length(e.normal) > 0)  // a flat emitter: I(theta) = power / pi x cos theta
      out.push_back({v4(e.centroid, RAD_LIGHT_LOBE), v4(e.normal, 0), v4(e.power / M_PI, 0)});
    else  // its normals cancel (closed and curved): as a point light of its power
      out.push_back({v4(e.centroid, RAD_LIGHT_POINT), v4(glm::dvec3(0, 0, -1), -2.0), v4(e.power * toIntensity, 0)});
  }
  return out;
}

}  // namespace

// A vertex that triangles of several materials share is split, so each triangle's attributes
// are its material's exactly.
LitView litView(const RenderData& d, uint32_t flags) {
  LitView v;
  v.diagonal = d.diagonal;
  v.lights = localLights(d);
  v.ambient = glm::vec3(d.ambient);
  v.flags = flags;
  std::unordered_map<uint64_t, uint32_t> index;
  const uint64_t materials = d.materials.size();
  for (size_t t = 0; t < d.triangleMaterial.size(); ++t) {
    const uint32_t m = d.triangleMaterial[t];
    const Material& mat = d.materials[m];
    for (int k = 0; k < 3; ++k) {
      const uint32_t vi = d.triangles[3 * t + k];
      auto [it, added] = index.try_emplace(vi * materials + m, uint32_t(index.size()));
      v.triangles.push_back(it->second);
      if (!added) continue;
      for (const glm::dvec3& x : {d.vertices[vi], d.normals[vi], d.radiance[vi], mat.reflectance, mat.specular})
        for (int c = 0; c < 3; ++c) v.vertices.push_back(float(x[c]));
      v.vertices.push_back(float(mat.shininess));
      for (int c = 0; c < 3; ++c) v.vertices.push_back(float(mat.emission[c] / M_PI));
    }
  }
  return v;
}

namespace {

// The camera: --camera FILE's "camera", else the bake's, then the --set camera.* overrides.
Camera chooseCamera(const RenderOptions& o, const RenderData& d, const std::string& binPath) {
  if (!o.cameraFile.empty()) {
    const nlohmann::ordered_json doc = parseJsonText(readInputFile(o.cameraFile), o.cameraFile);
    if (!doc.is_object() || !doc.contains("camera"))
      throw InputError(o.cameraFile + ": expected an object with a \"camera\" key (a scene file, or "
                                      "{\"camera\": {...}})");
    return parseCameraJson(nlohmann::json::parse(doc["camera"].dump()), o.cameraFile, o.overrides);
  }
  if (!d.camera && o.overrides.empty())
    throw InputError(binPath + ": the bake's scene has no camera; give --camera FILE or --set camera.KEY=JSON");
  return parseCameraJson(d.camera ? cameraJson(*d.camera) : nlohmann::json::object(), binPath, o.overrides);
}

// --exposure EV: radiance scaled by 2^EV before the tone curve; unset: chosen from the image.
double exposureScale(const std::optional<double>& ev) { return ev ? std::exp2(*ev) : 0.0; }

std::vector<std::string> writeImages(const std::string& dir, const ImageRGB& image, const std::optional<double>& ev) {
  namespace fs = std::filesystem;
  ensureWritableDirectory(dir);
  AtomicFile exr((fs::path(dir) / "render.exr").string());
  writeExr(exr, image);
  AtomicFile png((fs::path(dir) / "render.png").string());
  writePng(png, image.width, image.height, toneMapSrgb8(image, exposureScale(ev)));
  exr.commit();
  png.commit();
  return {exr.path(), png.path()};
}

}  // namespace

RenderResult runRender(const RenderOptions& o) {
  namespace fs = std::filesystem;
  const Technique& t = findTechnique(o.technique);
  const std::string binPath = (fs::path(o.bakeDir) / "render.bin").string();
  if (!fs::is_regular_file(binPath))
    throw InputError(binPath + ": no saved solution (expected the output directory of a bake)");
  const RenderData data = readRenderData(binPath);
  const Camera camera = chooseCamera(o, data, binPath);
  const bool perPixel = o.perPixel.value_or(t.perPixel);

  std::unique_ptr<vk::Context> ctx = vk::createContext(o.device);
  if (o.progress) std::fprintf(stderr, "device: %s\n", ctx->description().c_str());
  RenderResult r;
  r.deviceName = ctx->deviceName;
  const bool radiosityOnly = t.flags == RAD_SHADE_RADIOSITY;  // nothing lit: no variant
  r.technique = std::string(t.name) + (radiosityOnly ? "" : perPixel ? " per-pixel" : " per-vertex");
  r.width = camera.width, r.height = camera.height;
  ViewFrames frames{o.frames};
  // R is the bake's own camera view of the same data, so it reproduces radiance.exr exactly.
  const ImageRGB image =
      radiosityOnly
          ? renderCameraView(*ctx, viewGeometry(data), data.radiance, camera, o.supersample, &frames)
          : renderLitView(*ctx, litView(data, t.flags | (perPixel ? RAD_SHADE_PER_PIXEL : 0u)), camera, o.supersample,
                          &frames);
  r.secondsPerFrame = frames.secondsPerFrame;
  r.deviceSecondsPerFrame = frames.deviceSecondsPerFrame;
  try {
    r.files = writeImages(o.outDir.empty() ? (fs::path(o.bakeDir) / "render").string() : o.outDir, image,
                          o.exposureEv);
  } catch (const RuntimeError& e) {
    if (o.outDir.empty()) throw;
    throw InputError(std::string("--out: ") + e.what());
  }
  return r;
}

namespace {

long integerFlag(const std::string& flag, const std::string& v, long lo, long hi) {
  char* end = nullptr;
  long n = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end || n < lo || n > hi)
    throw InputError(flag + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "], got '" + v + "'");
  return n;
}

void sizeFlag(const std::string& v, std::vector<Override>& overrides) {
  const size_t x = v.find('x');
  if (x == std::string::npos) throw InputError("--size: expected WxH, e.g. 512x512, got '" + v + "'");
  overrides.emplace_back("camera.width", integerFlag("--size", v.substr(0, x), 1, 1 << 16));
  overrides.emplace_back("camera.height", integerFlag("--size", v.substr(x + 1), 1, 1 << 16));
}

// Returns false when --help was given (and printed).
bool parseRenderArgs(const std::vector<std::string>& args, RenderOptions& o) {
  auto value = [&](size_t& i) -> const std::string& { return takeFlagValue(args, i); };
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kRenderUsage, stdout);
      return false;
    } else if (a == "--technique") {
      o.technique = findTechnique(value(i)).name;
    } else if (a == "--per-pixel" || a == "--per-vertex") {
      o.perPixel = a == "--per-pixel";
    } else if (a == "--camera") {
      o.cameraFile = value(i);
    } else if (a == "--set") {
      const std::string& kv = value(i);
      const size_t eq = kv.find('=');
      if (eq == std::string::npos || !kv.starts_with("camera."))
        throw InputError("--set: expected camera.KEY=JSON, got '" + kv + "'");
      auto json = parseFlagValue(kv.substr(eq + 1));
      if (!json) throw InputError("--set " + kv.substr(0, eq) + ": expected a JSON value, got '" + kv.substr(eq + 1) + "'");
      o.overrides.emplace_back(kv.substr(0, eq), *json);
    } else if (a == "--size") {
      sizeFlag(value(i), o.overrides);
    } else if (a == "--exposure") {
      const std::string& v = value(i);
      char* end = nullptr;
      const double ev = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(std::abs(ev) <= 64)) throw InputError("--exposure: expected EV in [-64, 64], got '" + v + "'");
      o.exposureEv = ev;
    } else if (a == "--supersample") {
      o.supersample = int(integerFlag(a, value(i), 1, 8));
    } else if (a == "--frames") {
      o.frames = int(integerFlag(a, value(i), 1, 1000000));
    } else if (a == "--device") {
      o.device = value(i);
    } else if (a == "--out") {
      o.outDir = value(i);
    } else if (a == "--quiet" || a == "-q") {
      o.progress = false;
    } else if (!a.empty() && a[0] == '-') {
      throw InputError("render: unknown flag '" + a + "' (see radiosity render --help)");
    } else if (o.bakeDir.empty()) {
      o.bakeDir = a;
    } else {
      throw InputError("render: one bake directory expected, got a second: '" + a + "'");
    }
  }
  if (o.bakeDir.empty()) throw InputError("render: expected a bake's output directory (see radiosity render --help)");
  return true;
}

}  // namespace

int renderCommand(const std::vector<std::string>& args) {
  RenderOptions o;
  if (!parseRenderArgs(args, o)) return 0;
  const RenderResult r = runRender(o);
  std::printf("%s %dx%d", r.technique.c_str(), r.width, r.height);
  if (o.frames > 0) {
    std::printf(": %.1f frames/s (%.3f ms a frame over %d frames", 1.0 / r.secondsPerFrame, 1e3 * r.secondsPerFrame,
                o.frames);
    if (r.deviceSecondsPerFrame >= 0) std::printf(", %.3f ms of it drawing", 1e3 * r.deviceSecondsPerFrame);
    std::printf(") on %s", r.deviceName.c_str());
  }
  std::printf("\n");
  for (const std::string& f : r.files) std::printf("  %s\n", f.c_str());
  return 0;
}

}  // namespace rad
