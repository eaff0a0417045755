// The scene model: what a scene JSON file says, validated, with every default filled in.
// The format is documented in docs/scene-format.md.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>  // complete type: Override's default arguments need it (clang)

#include "scene/methods.h"

namespace rad {

struct Material {
  std::string name;
  glm::dvec3 reflectance{0.0};  // diffuse albedo per channel, in [0, 1)
  glm::dvec3 emission{0.0};     // radiant exitance, W/m^2 (pi times emitted radiance)
  // Phong highlight, view-dependent: only renders show it; the radiosity solution stays diffuse.
  glm::dvec3 specular{0.0};  // RGB in [0, 1]
  double shininess = 0.0;    // Phong exponent; 0 with specular 0
};

// A light that is not a surface ("lights" in the scene file): shot first, like an emitter,
// through item buffers (a cube of six faces around a point or spot light, one orthographic
// buffer along a directional light), its power counted in the unshot-power bookkeeping.
enum class LightType { Point, Spot, Directional };
struct Light {
  std::string name;
  LightType type = LightType::Point;
  glm::dvec3 position{0.0};           // point, spot: scene units
  glm::dvec3 direction{0.0, 0.0, -1.0};  // spot, directional: the way the light travels, unit
  glm::dvec3 power{0.0};              // point, spot: radiant flux, W per channel (a spot light:
                                      // the flux a point light of the same intensity would emit)
  glm::dvec3 irradiance{0.0};         // directional: W/m^2 on a surface facing it
  double cone_angle_deg = 45.0;       // spot: half-angle where its intensity reaches zero
  double falloff_angle_deg = 5.0;     // spot: width of the smooth edge inside the cone
  std::string jsonPath;               // "/lights/0", for messages
};

// A planar convex piece of a surface that is not a polygon (a mesh face, a piece of a
// primitive), in world space, counter-clockwise seen from the front.
struct Facet {
  std::vector<glm::dvec3> polygon;  // 3 or 4 vertices
  uint32_t material = 0;
  // > 0: the facet's element grid is planned from this length in both directions, the same
  // for every facet of the surface, so that neighbouring facets cut their shared edges alike
  // (no T-vertices). 0: planned from its own edges, like a polygon (box faces).
  double planLength = 0.0;
};

struct Surface {
  std::string name;
  uint32_t material = 0;            // index into Scene::materials
  std::vector<glm::dvec3> polygon;  // type "polygon": convex, counter-clockwise seen from the front
  std::string jsonPath;             // e.g. "/surfaces/3", for messages about this surface
  std::string type = "polygon";     // "polygon", "mesh", "box", "sphere" or "torus"
  std::vector<Facet> facets;        // every other type: its facets, transformed
  bool twoSided = false;            // meshed twice, the second copy reversed (geometry.h)
};

struct Camera {
  glm::dvec3 position{0.0};
  glm::dvec3 look_at{0.0, 0.0, 1.0};
  glm::dvec3 up{0.0, 1.0, 0.0};
  double fov_y_deg = 45.0;
  int width = 512;
  int height = 512;
};

struct RaycastSettings {
  int shadow_rays = 16;  // stratified points on the shooter per receiver, for visibility
};

struct HybridSettings {
  // Receivers closer to the shooter than near_field x the shooter's diameter (or touching it)
  // take the ray-cast factor instead of the hemicube's.
  double near_field = 1.0;
};

// solver.refinement: "uniform" is one value per element, shown as grid-vertex averages (the bake
// as it was); "adaptive" (solve/adaptive_display.h) ray-casts the emitters' rows and the near
// field (the hybrid), and shows a display mesh refined where the direct light changes, with
// the direct light evaluated at its vertices.
enum class Refinement { Adaptive, Uniform };

struct AdaptiveSettings {
  int max_depth = 2;        // display cells down to element_size / 2^max_depth
  double tolerance = 0.02;  // relative interpolation error that splits a display cell
  int shadow_rays = 16;     // per emitter patch and display vertex
  int penumbra_rays = 256;  // again, where those find the patch partly hidden
  // The near field of the hybrid rows the adaptive bake shoots with (hybrid.near_field's
  // meaning): 2, not 1, because a patch beside a shadow has elements that differ a lot, and
  // its hemicube, shot from the centre with the patch's mean, misplaces their light on the
  // receivers between one and two diameters away (the Cornell box's short block front face,
  // lit only by the half-shadowed floor in front of it: +3% in its middle at 1; p99 6.6% -> 5.85%).
  double near_field = 2.0;
  // The near field gathered at contacts from the neighbours' display cells (solve/contact_gather.h),
  // in element sizes; 0: off. Off by default: at 4 the Cornell box's bright strip at the short
  // block's base halves and the image's RMS falls (1.39% -> 1.24%), but p99 rises a little
  // (5.76% -> 5.84%) and the refine stage costs about 0.5 s more on lavapipe (bench/RESULTS.md).
  double contact_reach = 0.0;
  // With contact_reach: rays per display vertex near a contact for the far part's visibility
  // (solve/contact_gather.h, ContactVisibility); 0: none.
  int contact_rays = 0;
  // With contact_reach: that far part by source instead, shadow rays to this many points per far
  // patch (solve/contact_gather.h, ContactVisibility::sources); 0: none. In place of contact_rays.
  int contact_sources = 0;
};

// The largest solver.hemicube_resolution a scene may ask for (an item buffer of 5 x 8192^2 ids
// is 1.3 GB per hemicube); the device may allow less (HemicubeSource::maxResolution).
inline constexpr int kMaxHemicubeResolution = 8192;

struct SolverSettings {
  FormFactorMethod form_factors = FormFactorMethod::Hemicube;  // scene/methods.h
  int hemicube_resolution = 128;          // R: the top face is R x R, sides R x R/2; even
  int hemicube_samples = 1;   // hemicubes per shooter, at stratified points on it, averaged
  bool hemicube_culling = true;  // faces draw only the triangle clusters in their frustum
  bool hemicube_occlusion_culling = false;  // and not those wholly behind a large convex polygon
  bool hemicube_patch_draw = true;  // planar grid patches drawn as 2 triangles, element per fragment
  // Shadow rays that a large convex occluder blocks for sure are not cast (formfactor/occluders.h)
  bool shadow_ray_culling = true;
  std::string accumulation = "device";  // "device" (compute shader) or "cpu" (read item buffers back)
  // The lights' first shots: "raster" (item buffers on the device, raster/light_source.h) or
  // "raycast" (shadow rays, formfactor/light_irradiance.h); light_resolution: the cube face /
  // orthographic view side of "raster".
  std::string light_method = "raster";
  int light_resolution = 512;
  RaycastSettings raycast;
  HybridSettings hybrid;
  Refinement refinement = Refinement::Adaptive;
  AdaptiveSettings adaptive;
  double patch_size = 0.0;    // shooter edge length; 0 in JSON is not allowed, the default
  double element_size = 0.0;  // is derived from the scene size (see resolveDefaults)
  double tolerance = 1e-3;    // stop when unshot power / emitted power < tolerance
  int64_t max_shots = 200000;
  double matrix_budget_mb = 512.0;  // memory for cached sparse form-factor rows
  uint64_t seed = 1;                // random hemicube rotations; same seed, same result
  int batch = 0;                    // hemicubes per device batch; 0 = chosen from device limits
  // Facets of a mesh or primitive meeting at more than this angle get separate vertices, so
  // per-vertex radiosity does not blur across the edge.
  double crease_angle_deg = 30.0;
  // "auto": effects the scene cannot show are not simulated (scene/effect_plan.h); "all": every
  // one is, to check that a skip changes nothing and to measure what it saves.
  std::string effects = "auto";
};

struct Scene {
  std::string file;  // as given by the user, for messages
  std::vector<Material> materials;
  std::vector<Surface> surfaces;
  std::vector<Light> lights;
  std::optional<Camera> camera;
  SolverSettings solver;
  bool patchSizeGiven = false;    // false: patch_size was derived from the scene's size
  bool elementSizeGiven = false;  // false: element_size was derived from patch_size
  std::vector<std::string> warnings;  // "/surfaces/2/mesh/file: 3 degenerate faces skipped"
  std::vector<std::string> inputFiles;  // the scene file and each OBJ file read, as opened
};

// One override of a scene key by dotted path ("solver.hemicube_resolution"), applied to the
// JSON document before validation, so flags and experiment sweeps are checked like the file.
using Override = std::pair<std::string, nlohmann::json>;

// Reads, parses and validates a scene file. Throws InputError naming the file, the JSON path
// and what was expected; unknown keys are errors.
Scene loadScene(const std::string& path, const std::vector<Override>& overrides = {});
Scene parseScene(const std::string& text, const std::string& file,
                 const std::vector<Override>& overrides = {});

// Parses JSON text as scene and experiment files are parsed: objects keep the file's key order,
// a duplicate key is an error naming its JSON path, a syntax error names line and column.
// Throws InputError naming `file`.
nlohmann::ordered_json parseJsonText(const std::string& text, const std::string& file);

// The settings after defaults, as written to run.json.
nlohmann::json settingsJson(const Scene& scene);

// One row of a settings table, as docs/scene-format.md and tests/fuzz/scene.dict show it
// (tests/solver/scene_format_test.cpp checks that they do).
struct SettingDoc {
  std::string key;           // dotted, below its object: "raycast.shadow_rays", "box.size"
  std::string type;          // "integer", "3 numbers"
  std::string unit;          // "MiB", "degrees", "" for counts and ratios
  std::string range;         // "even, in [2, 8192]"
  std::string defaultValue;  // "`128`", or how it is derived
  std::string meaning;
  std::vector<std::string> values;  // a string setting's choices
};
std::vector<SettingDoc> solverSettingDocs();  // the keys of "solver"
std::vector<SettingDoc> cameraSettingDocs();  // the keys of "camera"
std::vector<SettingDoc> shapeSettingDocs();   // the keys of "box", "sphere" and "torus"
std::vector<SettingDoc> lightSettingDocs();   // the keys of a light (scene/lights.cpp)

}  // namespace rad
