// Scene loading: parse the JSON (keeping where a syntax error is), apply overrides, then check
// every key through a small helper layer that carries the JSON pointer of the value at hand,
// so that each message names the file, the path, what was expected and what was found.
#include "scene/scene.h"
#include "scene/camera_json.h"
#include "scene/override_check.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <span>
#include <string_view>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/input_file.h"
#include "base/stop.h"
#include "scene/lights.h"
#include "scene/obj_import.h"
#include "scene/scene_json.h"
#include "scene/setting_table.h"
#include "scene/shapes.h"

namespace rad {
namespace {

using namespace scene_json;

// The values "solver.accumulation" accepts (solver.form_factors: scene/methods.h).
constexpr std::string_view kAccumulations[] = {"device", "cpu", "device_float"};

constexpr int kSceneVersion = 1;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr int64_t kMaxShots = int64_t(1) << 53;
constexpr double kMaxBudgetMb = 0x1p40;
static_assert(kMaxBudgetMb * 1024 * 1024 <= double(std::numeric_limits<size_t>::max()),
              "the largest matrix budget must fit a size_t in bytes (bake.cpp)");
// Vertices per polygon (docs/scene-format.md): validation is quadratic in them.
constexpr size_t kMaxPolygonVertices = 10000;

// ---- The JSON document, as text -----------------------------------------------------------

// Builds the document as nlohmann's own parser does, but keeps the byte offset of an error
// (its number-overflow exception for 1e400 has none) and refuses duplicate keys, which it
// would silently resolve to one of the two.
class StrictJsonDomBuilder : public nlohmann::detail::json_sax_dom_parser<Json> {
  using Base = nlohmann::detail::json_sax_dom_parser<Json>;
  struct Level {
    explicit Level(bool isObject) : object(isObject) {}
    bool object;
    size_t count = 0;  // arrays: elements begun so far
    std::string key;   // objects: the key being read
    std::set<std::string> keys;
  };
  std::vector<Level> levels_;

  void begin() {
    if (!levels_.empty() && !levels_.back().object) ++levels_.back().count;
  }

 public:
  using Base::Base;
  size_t errorByte = 0;
  std::string error;          // nlohmann's message, when the text is not valid JSON
  std::string duplicatePath;  // the pointer of a repeated key

  bool null() { return begin(), Base::null(); }
  bool boolean(bool v) { return begin(), Base::boolean(v); }
  bool number_integer(number_integer_t v) { return begin(), Base::number_integer(v); }
  bool number_unsigned(number_unsigned_t v) { return begin(), Base::number_unsigned(v); }
  bool number_float(number_float_t v, const string_t& s) { return begin(), Base::number_float(v, s); }
  bool string(string_t& v) { return begin(), Base::string(v); }
  bool binary(binary_t& v) { return begin(), Base::binary(v); }
  bool start_object(size_t n) {
    begin();
    levels_.emplace_back(true);
    return Base::start_object(n);
  }
  bool start_array(size_t n) {
    begin();
    levels_.emplace_back(false);
    return Base::start_array(n);
  }
  bool end_object() { return levels_.pop_back(), Base::end_object(); }
  bool end_array() { return levels_.pop_back(), Base::end_array(); }
  bool key(string_t& k) {
    Level& level = levels_.back();
    level.key = k;
    if (!level.keys.insert(k).second) {
      for (const Level& l : levels_)
        duplicatePath += "/" + (l.object ? escapeKey(l.key) : std::to_string(l.count - 1));
      return false;
    }
    return Base::key(k);
  }
  template <class Exception>
  bool parse_error(size_t byte, const std::string&, const Exception& e) {
    errorByte = byte;
    error = e.what();
    return false;
  }
};

Json parseJson(const std::string& text, const std::string& file) {
  Json doc;
  StrictJsonDomBuilder builder(doc);
  if (Json::sax_parse(text, &builder)) return doc;
  if (!builder.duplicatePath.empty())
    throw InputError(locate(file, builder.duplicatePath, "duplicate key"));
  // "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error ..." ->
  // "syntax error ..."; the line and column are ours, counted from the byte offset.
  std::string what = builder.error;
  if (size_t p = what.find("] "); p != std::string::npos) what.erase(0, p + 2);
  if (what.starts_with("parse error"))
    if (size_t p = what.find(": "); p != std::string::npos) what.erase(0, p + 2);
  size_t at = std::min(builder.errorByte > 0 ? builder.errorByte - 1 : 0, text.size());
  size_t line = 1 + std::count(text.begin(), text.begin() + at, '\n');
  size_t lineStart = text.rfind('\n', at == 0 ? 0 : at - 1);
  size_t column = lineStart == std::string::npos || at == 0 ? at + 1 : at - lineStart;
  throw InputError(file + ": line " + std::to_string(line) + ", column " + std::to_string(column) +
                   ": " + what);
}

void applyOverride(Json& doc, const Override& override, const std::string& file) {
  const std::string& path = override.first;
  auto fail = [&](const std::string& pointer, const std::string& why) {
    throw InputError(locate(file, pointer, "override '" + path + "': " + why));
  };
  Json* node = &doc;
  std::string pointer;
  size_t start = 0;
  while (true) {
    size_t dot = path.find('.', start);
    std::string key = path.substr(start, dot == std::string::npos ? dot : dot - start);
    if (key.empty()) fail(pointer, path.empty() ? "empty key path" : "empty key in the path");
    if (node->is_null()) *node = Json::object();
    if (!node->is_object())
      fail(pointer, "'" + path.substr(0, start - 1) + "' is " + kind(*node) + ", not an object");
    pointer += "/" + escapeKey(key);
    if (dot == std::string::npos) {
      (*node)[key] = Json(override.second);
      return;
    }
    node = &(*node)[key];
    start = dot + 1;
  }
}

// ---- The scene's rules ---------------------------------------------------------------------

Material parseMaterial(const Node& n, const std::string& name) {
  if (name.empty()) n.fail("material names must not be empty");
  expectKeys(n, {"reflectance", "emission", "specular", "shininess"}, {"reflectance"});
  Material m;
  m.name = name;
  m.reflectance = vec3(n["reflectance"], "a number in [0, 1)", [](double x) { return x >= 0 && x < 1; });
  if (auto e = n.find("emission"))
    m.emission = vec3(*e, "a finite number >= 0", [](double x) { return x >= 0; });
  // The Phong highlight of renders (`radiosity render`); the solve never sees it.
  if (auto s = n.find("specular"))
    m.specular = vec3(*s, "a number in [0, 1]", [](double x) { return x >= 0 && x <= 1; });
  if (auto s = n.find("shininess"))
    m.shininess = number(*s, "a finite number >= 0", [](double x) { return x >= 0; });
  return m;
}

// Convex, planar within 2% of its size, not folded, counter-clockwise around its Newell
// normal, and the normal taken from its first three vertices agrees with that.
void checkPolygon(const Node& n, const std::vector<glm::dvec3>& p) {
  const size_t count = p.size();
  // The checks below are quadratic in the vertex count (the diameter); bounded first.
  if (count > kMaxPolygonVertices)
    n.fail("a polygon may have at most " + std::to_string(kMaxPolygonVertices) + " vertices, this one has " +
           std::to_string(count) + " (use a \"mesh\" or a primitive for a finely curved outline)");
  auto at = [&](size_t i) { return n[i]; };
  double size = 0.0;  // diameter
  for (size_t i = 0; i < count; ++i)
    for (size_t j = i + 1; j < count; ++j) size = std::max(size, glm::distance(p[i], p[j]));
  for (size_t i = 1; i < count; ++i)
    if (glm::distance(p[i], p[i - 1]) <= 1e-9 * size)
      at(i).fail("vertex " + std::to_string(i) + " repeats vertex " + std::to_string(i - 1));
  if (glm::distance(p[count - 1], p[0]) <= 1e-9 * size)
    at(count - 1).fail("the last vertex repeats vertex 0 (polygons close themselves; do not repeat the first vertex)");

  glm::dvec3 center(0.0);
  for (const glm::dvec3& v : p) center += v / double(count);
  glm::dvec3 newell(0.0);  // twice the area times the normal, for a planar polygon
  for (size_t i = 0; i < count; ++i) newell += glm::cross(p[i] - center, p[(i + 1) % count] - center);
  if (0.5 * glm::length(newell) < 1e-12 * size * size)
    n.fail("polygon has zero area (its vertices are collinear, or it folds so that its parts cancel)");
  const glm::dvec3 normal = glm::normalize(newell);

  const double planeTolerance = 0.02 * size;
  for (size_t i = 0; i < count; ++i) {
    double off = std::abs(glm::dot(p[i] - center, normal));
    if (off > planeTolerance)
      at(i).fail("polygon is not planar: vertex " + std::to_string(i) + " is " + approx(off) +
                 " from its plane (at most " + approx(planeTolerance) + ", 2% of its size, allowed)");
  }

  double turning = 0.0;  // total exterior angle: 2 pi for a simple convex polygon
  for (size_t i = 0; i < count; ++i) {
    glm::dvec3 in = p[i] - p[(i + count - 1) % count], out = p[(i + 1) % count] - p[i];
    double sine = glm::dot(glm::cross(in, out), normal) / (glm::length(in) * glm::length(out));
    double cosine = glm::dot(in, out) / (glm::length(in) * glm::length(out));
    // A turn of nearly 180 degrees is a fold only when the angle is below what the zero-area
    // rule (1e-12 of the size squared) allows: a sliver triangle with a 1e-6 rad corner is valid.
    if (sine < -1e-6 || (sine < 1e-12 && cosine < 0))
      at(i).fail("polygon is not convex or is folded: it turns against the polygon's direction at vertex " +
                 std::to_string(i) + " (polygons must be convex, counter-clockwise seen from the front)");
    turning += std::atan2(std::max(sine, 0.0), cosine);
  }
  if (turning > 2 * std::numbers::pi + 1e-3)
    n.fail("polygon winds around more than once (it crosses itself)");

  glm::dvec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
  glm::dvec3 first = glm::cross(e1, e2);
  if (glm::length(first) <= 1e-12 * glm::length(e1) * glm::length(e2))
    at(1).fail("vertices 0, 1 and 2 are collinear, but the surface normal is taken from them: "
               "start the polygon at a corner");
  if (glm::dot(first, normal) <= 0)
    n.fail("polygon is folded: the normal of vertices 0, 1, 2 points against the polygon's");
}

// Names reach surfaces.csv, glTF node names and messages. A control character (a NUL, a
// newline, an escape sequence) would reach them raw or cut them short, so it is refused rather
// than escaped: what the file says is then what every output shows.
void checkName(const Node& at, const std::string& name, const std::string& what) {
  if (auto i = controlCharacter(name)) {
    char code[8];
    std::snprintf(code, sizeof code, "U+%04X", unsigned(static_cast<unsigned char>(name[*i])));
    at.fail(what + " " + quoteName(name) + " has a control character (" + code + " at byte " + std::to_string(*i) +
            "); names must be printable");
  }
}

uint32_t lookupMaterial(const Node& material, const std::map<std::string, uint32_t>& materials) {
  std::string name = string(material, false);
  auto it = materials.find(name);
  if (it == materials.end()) {
    std::string known;
    for (const auto& [k, v] : materials) known += (known.empty() ? "'" : ", '") + k + "'";
    material.fail("unknown material " + quoteName(name) + " (the materials are " + known + ")");
  }
  return it->second;
}

// The keys that say what a surface is; a surface has exactly one.
constexpr const char* kShapeKeys[] = {"polygon", "mesh", "box", "sphere", "torus"};

// A primitive waiting for the patch size, which may depend on every surface's extent.
struct PendingShape {
  size_t surface;
  ShapeSpec spec;
};

std::string directoryOf(const std::string& file) {
  std::filesystem::path dir = std::filesystem::path(file).parent_path();
  return dir.string();
}

Surface parseSurface(const Node& n, const std::map<std::string, uint32_t>& materials, Scene& scene,
                     std::vector<PendingShape>& pending) {
  expectKeys(n, {"name", "material", "polygon", "mesh", "box", "sphere", "torus", "transform", "two_sided"},
             {"name", "material"});
  Surface s;
  s.jsonPath = n.path;
  s.name = string(n["name"]);
  checkName(n["name"], s.name, "surface name");
  s.material = lookupMaterial(n["material"], materials);
  const char* shape = nullptr;
  for (const char* key : kShapeKeys) {
    if (!n.value.contains(key)) continue;
    if (shape) n[key].fail(std::string("a surface has one shape, but this one has both '") + shape + "' and '" + key + "'");
    shape = key;
  }
  if (!shape) n.fail("missing the surface's shape: one of the keys 'polygon', 'mesh', 'box', 'sphere', 'torus'");
  s.type = shape;
  glm::dmat4 transform(1.0);
  if (auto t = n.find("transform")) transform = parseTransform(*t);
  if (auto t = n.find("two_sided")) {
    if (!t->value.is_boolean()) t->fail("expected true or false, got " + kind(t->value));
    s.twoSided = t->value.get<bool>();
  }

  if (s.type == "polygon") {
    Node polygon = n["polygon"];
    if (!polygon.value.is_array())
      polygon.fail("expected an array of at least 3 points, got " + kind(polygon.value));
    if (polygon.value.size() < 3)
      polygon.fail("expected an array of at least 3 points, got " + std::to_string(polygon.value.size()));
    for (size_t i = 0; i < polygon.value.size(); ++i) s.polygon.push_back(applyTransform(transform, vec3(polygon[i])));
    if (mirrors(transform)) std::reverse(s.polygon.begin() + 1, s.polygon.end());
    checkPolygon(polygon, s.polygon);
  } else if (s.type == "mesh") {
    Node mesh = n["mesh"];
    expectKeys(mesh, {"file", "materials"}, {"file"});
    ObjImport o;
    o.sceneFile = scene.file;
    o.jsonPath = mesh.path + "/file";
    o.shownName = string(mesh["file"]);
    o.material = s.material;
    o.transform = transform;
    if (auto m = mesh.find("materials")) {
      expectObject(*m);
      for (const auto& [name, value] : m->value.items()) o.byName[name] = lookupMaterial((*m)[name], materials);
    }
    std::filesystem::path file(o.shownName);
    if (file.is_relative()) file = std::filesystem::path(directoryOf(scene.file)) / file;
    o.firstNewMaterial = uint32_t(scene.materials.size());
    ObjMesh imported = importObj(file.string(), o);
    scene.inputFiles.push_back(file.string());
    scene.inputFiles.insert(scene.inputFiles.end(), imported.inputFiles.begin(), imported.inputFiles.end());
    scene.materials.insert(scene.materials.end(), imported.materials.begin(), imported.materials.end());
    s.facets = std::move(imported.facets);
    scene.warnings.insert(scene.warnings.end(), imported.warnings.begin(), imported.warnings.end());
  } else {
    ShapeSpec spec = parseShape(n[s.type], s.type, s.material, transform);
    if (!spec.faceMaterialNames.empty())  // box "materials": the faces it names, the others the surface's
      for (const char* face : kBoxFaces)
        spec.faceMaterials.push_back(spec.faceMaterialNames.count(face)
                                         ? lookupMaterial(n[s.type]["materials"][face], materials)
                                         : s.material);
    pending.push_back({scene.surfaces.size(), std::move(spec)});
  }
  return s;
}

// The camera's keys, once: parsing, the unknown-key check, settingsJson and the docs table.
const std::vector<Setting<Camera>>& cameraTable() {
  using C = Camera;
  using R = Rows<C>;
  static const std::vector<Setting<C>> table = {
      R::reals3("position", member(&C::position), Reals{}, "where the camera is"),
      R::reals3("look_at", member(&C::look_at), Reals{}, "the point at the centre of the image", {},
                ", different from `position`"),
      R::reals3("up", member(&C::up), Reals{}, "the direction that maps to the top of the image", {},
                ", not parallel to the view direction"),
      R::real("fov_y_deg", member(&C::fov_y_deg), Reals{0.0, 180.0, true, true, "degrees"},
              "vertical field of view"),
      R::integer("width", member(&C::width), Integers<int>{1, 16384, "pixels"}, "image width"),
      R::integer("height", member(&C::height), Integers<int>{1, 16384, "pixels"}, "image height"),
  };
  return table;
}

Camera parseCamera(const Node& n) {
  Camera c;
  parseSettings<Camera>(n, cameraTable(), c);

  Node lookAt = n.find("look_at").value_or(n);
  if (c.look_at == c.position)
    lookAt.fail("look_at " + show(c.look_at) + " must differ from position " + show(c.position));
  Node up = n.find("up").value_or(n);
  glm::dvec3 view = glm::normalize(c.look_at - c.position);
  if (glm::length(c.up) == 0 || glm::length(glm::cross(view, glm::normalize(c.up))) < 1e-6)
    up.fail("up " + show(c.up) + (n.value.contains("up") ? "" : " (the default)") +
            " is parallel to the view direction " + show(view));
  return c;
}

// The adaptive bake's settings (solver.adaptive), in the solver table after `refinement`.
std::vector<Setting<SolverSettings>> adaptiveRows() {
  using S = SolverSettings;
  using R = Rows<S>;
  return {
        R::integer("adaptive.max_depth", member(&S::adaptive, &AdaptiveSettings::max_depth), Integers<int>{0, 8, "levels"},
                   "`adaptive`: display cells are split down to `element_size` / 2^max_depth; the quads of a "
                   "curved surface always are, for its indirect light to show as a smooth (C1) curve"),
        R::real("adaptive.tolerance", member(&S::adaptive, &AdaptiveSettings::tolerance),
                Reals{0.0, 1.0, true, false, ""},
                "`adaptive`: a display cell splits where the direct light at its edge midpoints or centre differs "
                "from what interpolating its corners shows by more than this fraction"),
        R::integer("adaptive.shadow_rays", member(&S::adaptive, &AdaptiveSettings::shadow_rays),
                   Integers<int>{1, 65536, "rays"},
                   "`adaptive`: shadow rays per emitter patch for the direct light at each display vertex"),
        R::integer("adaptive.penumbra_rays", member(&S::adaptive, &AdaptiveSettings::penumbra_rays),
                   Integers<int>{0, 65536, "rays"},
                   "`adaptive`: where `adaptive.shadow_rays` find an emitter patch partly hidden (a penumbra), "
                   "the display vertex's direct light from it is cast again with this many rays, so the "
                   "penumbra shows no steps of 1/`shadow_rays` (none when not more than `shadow_rays`)"),
        R::real("adaptive.near_field", member(&S::adaptive, &AdaptiveSettings::near_field),
                Reals{0.0, kInfinity, false, false, "shooter diameters"},
                "`adaptive`: the near field of the hybrid rows the adaptive bake shoots with, in place of "
                "`hybrid.near_field` (same meaning)"),
        R::real("adaptive.contact_reach", member(&S::adaptive, &AdaptiveSettings::contact_reach),
                Reals{0.0, kInfinity, false, false, "element sizes"},
                "`adaptive`: where a surface touches or nearly touches another facing it (a block on the floor), "
                "each display vertex within this reach gathers the other's display cells' light with exact "
                "factors (the cells in front of its plane), in place of their elements' means, the amount kept "
                "as the solve has it, and elements at the contact take the finest display cells; 0: off"),
        R::integer("adaptive.contact_rays", member(&S::adaptive, &AdaptiveSettings::contact_rays),
                   Integers<int>{0, 65536, "rays"},
                   "`adaptive`, with `adaptive.contact_reach`: at display vertices on elements within one "
                   "element size of a contact, the light from beyond the reach is cast with this many fixed "
                   "rays (k x k, k the square root rounded down), so an occluder near the vertex (the block "
                   "beside its foot) hides what it hides there, not at the element's centroid; 0: off"),
        R::integer("adaptive.contact_sources", member(&S::adaptive, &AdaptiveSettings::contact_sources),
                   Integers<int>{0, 4096, "points"},
                   "`adaptive`, with `adaptive.contact_reach`: the light from beyond the reach at those display "
                   "vertices sampled by source instead of by direction (in place of `adaptive.contact_rays`): every "
                   "patch facing the vertex gets shadow rays to this many points of it, its exact factor split "
                   "over them, nearer patches (within their radius plus the reach) one ray per element; 0: off")
  };
}

// The solver's settings: every key of "solver", once. Each range is checked in the setting's
// own units before anything converts it (matrix_budget_mb times 2^20 must fit a size_t).
const std::vector<Setting<SolverSettings>>& solverTable() {
  using S = SolverSettings;
  using R = Rows<S>;
  static const std::vector<Setting<S>> table = [] {
    std::vector<std::pair<std::string, FormFactorMethod>> methods;
    for (const auto& info : kFormFactorMethods) methods.emplace_back(info.name, info.method);
    std::vector<std::pair<std::string, std::string>> accumulations;
    for (std::string_view a : kAccumulations) accumulations.emplace_back(a, a);
    std::vector<Setting<S>> t{
        R::choice("form_factors", member(&S::form_factors), methods,
                  "how form factors are computed: hemicube item buffers on the device; Embree ray casting "
                  "(point-to-polygon factor times shadow-ray visibility); or hemicube rows with the shooter's "
                  "near field ray-cast"),
        R::integer("hemicube_resolution", member(&S::hemicube_resolution),
                   Integers<int>{2, kMaxHemicubeResolution, "pixels", "the side faces are R x R/2"},
                   "R: the top face is R × R pixels, the four sides R × R/2 (the device may limit it further)"),
        R::integer("hemicube_samples", member(&S::hemicube_samples), Integers<int>{1, 1024, ""},
                   "hemicubes per shooter, at stratified points on the patch, rows averaged (`adaptive`: a patch "
                   "part of which nothing can light, the floor under a block, has all of them at its lit part's "
                   "shooting point, rotated apart)"),
        R::boolean("hemicube_culling", member(&S::hemicube_culling),
                   "each hemicube face draws only the clusters of up to 64 triangles (cut at surface "
                   "boundaries; larger where a batch's draw commands would pass 32 MiB, at millions of "
                   "triangles) whose bounding boxes reach into its frustum and, for closed solids (watertight "
                   "outward meshes: boxes, spheres, tori, closed OBJ parts) seen from outside, that do not all "
                   "face away from it, found by a compute pass; the item buffers are bitwise those of drawing "
                   "everything. Off, or on a device without "
                   "`multiDrawIndirect`, `drawIndirectFirstInstance` and `drawIndirectCount`, every face "
                   "draws every triangle"),
        R::boolean("hemicube_occlusion_culling", member(&S::hemicube_occlusion_culling),
                   "with `hemicube_culling`, each face also skips the clusters that lie wholly in the shadow of "
                   "one of its 8 largest occluders: convex planar polygons of the scene (walls and their door "
                   "pieces, polygon blocks' and boxes' faces) whose triangles tile them watertight, seen from "
                   "their front by more than twice the near plane, unless the cluster may hold a triangle "
                   "seen within 1/64 of edge-on; the item buffers are bitwise those of drawing everything. Off "
                   "by default: on lavapipe its kernel costs more than the 5-15% fewer triangles save (scale "
                   "scenes, bench/RESULTS.md); a GPU's gain is not measured yet"),
        R::boolean("hemicube_patch_draw", member(&S::hemicube_patch_draw),
                   "the hemicube faces draw each patch that is a planar convex quad whose elements are exactly "
                   "a grid of its bilinear map (to 1e-6 of its size) as its 2 triangles, and find the element "
                   "per pixel by inverting that map: the same item buffers but for pixels whose centres lie "
                   "within rounding of an element edge, with far fewer triangles (16 x fewer on the Cornell "
                   "box's 4 x 4 patches). Off: every element's triangles, as before"),
        R::boolean("shadow_ray_culling", member(&S::shadow_ray_culling),
                   "receivers that a large convex piece of the mesh (a wall, a door's lintel, a box's face, "
                   "whole and convex as its elements tile it) hides from every point of a shooter or emitter "
                   "patch get nothing from it without shadow rays, in the ray-cast rows and the display's "
                   "direct light; exact (the rays would all be blocked): outputs are bitwise the same either "
                   "way, only run.json's ray counts and times change. Off: for comparison"),
        R::choice("accumulation", member(&S::accumulation), accumulations,
                  "where delta form factors are summed: a compute shader with 64-bit fixed-point atomics "
                  "(deterministic), the CPU after reading the item buffers back, or a compute shader with "
                  "float atomics (order-dependent, for measuring what determinism costs)"),
        R::choice("light_method", member(&S::light_method),
                  std::vector<std::pair<std::string, std::string>>{{"raster", "raster"}, {"raycast", "raycast"}},
                  "how the lights' first shots reach the elements: `raster` renders item buffers on the device "
                  "(a cube of six faces around a point or spot light, one orthographic view along a directional "
                  "light; shadows exact at `light_resolution`); `raycast` averages 4 × 4 points per element "
                  "with one shadow ray each. The adaptive display ray-casts the lights at its vertices either way"),
        R::integer("light_resolution", member(&S::light_resolution),
                   Integers<int>{2, 4096, "pixels"},
                   "`raster` lights: the side of each cube face and of a directional light's view, which "
                   "covers the scene's bounding box as seen along the light; six R × R layers of ids, depths "
                   "and weights take 16 bytes a pixel on the device (25 MiB at 512, 1.5 GiB at 4096; the "
                   "device may limit R further)"),
        R::integer("raycast.shadow_rays", member(&S::raycast, &RaycastSettings::shadow_rays),
                   Integers<int>{1, 65536, "rays"},
                   "shadow rays per receiver element, between stratified jittered points of the element and "
                   "of the shooter, weighted by the form-factor kernel (`raycast`, `hybrid`)"),
        R::real("hybrid.near_field", member(&S::hybrid, &HybridSettings::near_field),
                Reals{0.0, kInfinity, false, false, "shooter diameters"},
                "`hybrid`: receivers whose centroid is closer to the shooter polygon than this many shooter "
                "diameters, or that touch it, take the ray-cast factor; the row's other entries are scaled to "
                "keep the hemicube row's sum"),
        R::choice("refinement", member(&S::refinement),
                  std::vector<std::pair<std::string, Refinement>>{{"adaptive", Refinement::Adaptive},
                                                                  {"uniform", Refinement::Uniform}},
                  "`adaptive`: the emitters' rows and every shooter's near field are ray-cast, and images and "
                  "meshes show a display mesh split where the direct light changes, evaluated at its vertices "
                  "(no hemicube aliasing at any element size); `uniform`: one value per element shown as "
                  "grid-vertex averages, as before"),
    };
    for (Setting<S>& r : adaptiveRows()) t.push_back(std::move(r));
    std::vector<Setting<S>> rest{
        R::real("patch_size", member(&S::patch_size), Reals{0.0, kInfinity, true, false, ""},
                "edge length of a patch, the unit that shoots", "scene diagonal / 20"),
        R::real("element_size", member(&S::element_size), Reals{0.0, kInfinity, true, false, ""},
                "edge length of an element, the unit that receives and is displayed", "`patch_size` / 4",
                ", ≤ `patch_size`"),
        R::real("tolerance", member(&S::tolerance), Reals{0.0, 1.0, true, true, ""},
                "stop when unshot power / emitted power falls below this"),
        R::integer("max_shots", member(&S::max_shots), Integers<int64_t>{1, kMaxShots, "shots"},
                   "stop after this many shots in any case; at most 2^53, the largest count every JSON "
                   "reader of run.json holds exactly"),
        R::real("matrix_budget_mb", member(&S::matrix_budget_mb), Reals{1.0, kMaxBudgetMb, false, false, "MiB"},
                "memory for cached sparse form-factor rows; at least 1 MiB (less caches next to nothing, so a "
                "smaller value is taken for a mistake of units), at most 2^40 MiB (1 EiB), so that the "
                "budget in bytes fits 64 bits"),
        R::integer("seed", member(&S::seed), Integers<uint64_t>{0, UINT64_MAX, ""},
                   "seeds the random hemicube rotations and the shadow rays' jitter: same seed, same result"),
        R::integer("batch", member(&S::batch), Integers<int>{0, 4096, "hemicubes"},
                   "hemicubes rendered per device batch (a shooter takes `hemicube_samples` of them); 0: chosen "
                   "from memory and device limits (at most 32)"),
        R::real("crease_angle_deg", member(&S::crease_angle_deg), Reals{0.0, 180.0, false, false, "degrees"},
                "facets of a mesh or primitive meeting at a larger angle get separate vertices (see Creases)"),
        R::choice("effects", member(&S::effects),
                  std::vector<std::pair<std::string, std::string>>{{"auto", "auto"}, {"all", "all"}},
                  "`auto`: interreflection and occlusion are not simulated where the scene cannot show them (the "
                  "effect plan, README; run.json `effects` says what was decided and why); `all`: they are "
                  "simulated anyway, to check that a skip changes nothing and measure what it saves"),
    };
    for (Setting<S>& r : rest) t.push_back(std::move(r));
    return t;
  }();
  return table;
}

void parseSolver(const Node& n, Scene& scene) {
  SolverSettings& s = scene.solver;
  parseSettings<SolverSettings>(n, solverTable(), s);
  scene.patchSizeGiven = n.value.contains("patch_size");
  scene.elementSizeGiven = n.value.contains("element_size");
  if (scene.patchSizeGiven && scene.elementSizeGiven && s.element_size > s.patch_size)
    n["element_size"].fail("element_size " + show(s.element_size) + " must not exceed patch_size " +
                           show(s.patch_size));
}

// Sizes not given come from the scene's size: patches a twentieth of its bounding-box
// diagonal, elements a quarter of a patch. Primitives count at their extent, so a fine
// tessellation measures those whose segments are derived; then they are tessellated.
void resolveDefaults(Scene& scene, std::vector<PendingShape>& pending) {
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
  auto extend = [&](const std::vector<glm::dvec3>& points) {
    for (const glm::dvec3& v : points) lo = glm::min(lo, v), hi = glm::max(hi, v);
  };
  for (const Surface& s : scene.surfaces) {
    extend(s.polygon);
    for (const Facet& f : s.facets) extend(f.polygon);
  }
  SolverSettings& s = scene.solver;
  if (!scene.patchSizeGiven) {
    for (const PendingShape& p : pending) {
      ShapeSpec fine = p.spec;
      if (!fine.segmentsU) fine.segmentsU = 64, fine.segmentsV = 64;
      for (const Facet& f : tessellate(fine, 0.0)) extend(f.polygon);
    }
    s.patch_size = glm::distance(lo, hi) / 20.0;
    if (scene.elementSizeGiven) s.patch_size = std::max(s.patch_size, s.element_size);
  }
  if (!scene.elementSizeGiven) s.element_size = s.patch_size / 4.0;
  // Facets about a patch across: each is one patch, cut into elements.
  for (PendingShape& p : pending) scene.surfaces[p.surface].facets = tessellate(p.spec, s.patch_size);
}

Scene parseDocument(const Node& root) {
  expectKeys(root, {"version", "materials", "surfaces", "lights", "camera", "solver"}, {"materials", "surfaces"});
  Scene scene;
  scene.file = root.file;
  if (auto v = root.find("version"); v && integer<int64_t>(*v, 0, std::numeric_limits<int64_t>::max()) != kSceneVersion)
    v->fail("unsupported scene format version " + v->value.dump() + " (expected " +
            std::to_string(kSceneVersion) + ")");

  Node materials = root["materials"];
  expectObject(materials);
  if (materials.value.empty()) materials.fail("expected at least one material, got an empty object");
  std::map<std::string, uint32_t> materialIndex;
  for (const auto& [name, value] : materials.value.items()) {
    checkName(materials, name, "material name");  // at /materials: the key's own path would hold it raw
    materialIndex[name] = uint32_t(scene.materials.size());
    scene.materials.push_back(parseMaterial(materials[name], name));
  }

  Node surfaces = root["surfaces"];
  if (!surfaces.value.is_array()) surfaces.fail("expected an array of surfaces, got " + kind(surfaces.value));
  if (surfaces.value.empty()) surfaces.fail("expected at least one surface, got an empty array");
  std::vector<PendingShape> pending;
  for (size_t i = 0; i < surfaces.value.size(); ++i) {
    throwIfStopped("loading the scene");
    scene.surfaces.push_back(parseSurface(surfaces[i], materialIndex, scene, pending));
  }

  if (auto lights = root.find("lights")) scene.lights = parseLights(*lights);
  if (auto camera = root.find("camera")) scene.camera = parseCamera(*camera);
  if (auto solver = root.find("solver")) parseSolver(*solver, scene);
  resolveDefaults(scene, pending);
  return scene;
}

}  // namespace

nlohmann::ordered_json parseJsonText(const std::string& text, const std::string& file) {
  return parseJson(text, file);
}

Scene parseScene(const std::string& text, const std::string& file, const std::vector<Override>& overrides) {
  Json doc = parseJson(text, file);
  Node root{doc, "", file};
  expectObject(root);
  for (const Override& o : overrides) applyOverride(doc, o, file);
  return parseDocument(root);
}

void checkSolverOverride(const Override& override, const std::string& source) {
  if (!override.first.starts_with("solver.")) return;
  Json doc = Json::object();
  applyOverride(doc, override, source);
  Scene scene;
  scene.file = source;
  parseSolver(Node{doc, "", source}["solver"], scene);
}

Scene loadScene(const std::string& path, const std::vector<Override>& overrides) {
  Scene scene = parseScene(readInputFile(path), path, overrides);
  scene.inputFiles.insert(scene.inputFiles.begin(), path);
  return scene;
}

nlohmann::json settingsJson(const Scene& scene) {
  nlohmann::json solver = writeSettings<SolverSettings>(solverTable(), scene.solver);
  solver["patch_size_derived"] = !scene.patchSizeGiven;
  solver["element_size_derived"] = !scene.elementSizeGiven;
  nlohmann::json camera = nullptr;
  if (const auto& c = scene.camera) camera = writeSettings<Camera>(cameraTable(), *c);
  nlohmann::json out = {{"solver", solver}, {"camera", camera}};
  if (!scene.lights.empty()) out["lights"] = lightsJson(scene.lights);
  return out;
}

Camera parseCameraJson(const nlohmann::json& camera, const std::string& file, const std::vector<Override>& overrides) {
  Json doc = Json::object();
  doc["camera"] = Json::parse(camera.dump());
  for (const Override& o : overrides) applyOverride(doc, o, file);
  Node root{doc, "", file};
  expectKeys(root, {"camera"});
  return parseCamera(root["camera"]);
}

nlohmann::json cameraJson(const Camera& camera) { return writeSettings<Camera>(cameraTable(), camera); }

std::vector<SettingDoc> solverSettingDocs() { return describeSettings<SolverSettings>(solverTable()); }
std::vector<SettingDoc> cameraSettingDocs() { return describeSettings<Camera>(cameraTable()); }

}  // namespace rad
