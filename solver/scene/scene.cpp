// Scene loading: parse the JSON (keeping where a syntax error is), apply overrides, then check
// every key through a small helper layer that carries the JSON pointer of the value at hand,
// so that each message names the file, the path, what was expected and what was found.
#include "scene/scene.h"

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
#include "scene/obj_import.h"
#include "scene/scene_json.h"
#include "scene/shapes.h"

namespace rad {
namespace {

using namespace scene_json;

// The values "solver.accumulation" accepts (solver.form_factors: scene/methods.h).
constexpr std::string_view kAccumulations[] = {"device", "cpu", "device_float"};

constexpr int kSceneVersion = 1;

// ---- The JSON document, as text -----------------------------------------------------------

// Builds the document as nlohmann's own parser does, but keeps the byte offset of an error
// (its number-overflow exception for 1e400 has none) and refuses duplicate keys, which it
// would silently resolve to one of the two.
class Builder : public nlohmann::detail::json_sax_dom_parser<Json> {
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
  Builder builder(doc);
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
  expectKeys(n, {"reflectance", "emission"}, {"reflectance"});
  Material m;
  m.name = name;
  m.reflectance = vec3(n["reflectance"], "a number in [0, 1)", [](double x) { return x >= 0 && x < 1; });
  if (auto e = n.find("emission"))
    m.emission = vec3(*e, "a finite number >= 0", [](double x) { return x >= 0; });
  return m;
}

// Convex, planar within 2% of its size, not folded, counter-clockwise around its Newell
// normal, and the normal taken from its first three vertices agrees with that.
void checkPolygon(const Node& n, const std::vector<glm::dvec3>& p) {
  const size_t count = p.size();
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
    if (sine < -1e-6 || (sine < 1e-6 && cosine < 0))
      at(i).fail("polygon is not convex or is folded: it turns against the polygon's direction at vertex " +
                 std::to_string(i) + " (polygons must be convex, counter-clockwise seen from the front)");
    turning += std::atan2(std::max(sine, 0.0), cosine);
  }
  if (turning > 2 * std::numbers::pi + 1e-3)
    n.fail("polygon winds around more than once (it crosses itself)");

  glm::dvec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
  glm::dvec3 first = glm::cross(e1, e2);
  if (glm::length(first) <= 1e-6 * glm::length(e1) * glm::length(e2))
    at(1).fail("vertices 0, 1 and 2 are collinear, but the surface normal is taken from them: "
               "start the polygon at a corner");
  if (glm::dot(first, normal) <= 0)
    n.fail("polygon is folded: the normal of vertices 0, 1, 2 points against the polygon's");
}

uint32_t lookupMaterial(const Node& material, const std::map<std::string, uint32_t>& materials) {
  std::string name = string(material, false);
  auto it = materials.find(name);
  if (it == materials.end()) {
    std::string known;
    for (const auto& [k, v] : materials) known += (known.empty() ? "'" : ", '") + k + "'";
    material.fail("unknown material '" + name + "' (the materials are " + known + ")");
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
    ObjMesh imported = importObj(file.string(), o);
    s.facets = std::move(imported.facets);
    scene.warnings.insert(scene.warnings.end(), imported.warnings.begin(), imported.warnings.end());
  } else {
    pending.push_back({scene.surfaces.size(), parseShape(n[s.type], s.type, s.material, transform)});
  }
  return s;
}

Camera parseCamera(const Node& n) {
  expectKeys(n, {"position", "look_at", "up", "fov_y_deg", "width", "height"});
  Camera c;
  if (auto v = n.find("position")) c.position = vec3(*v);
  if (auto v = n.find("look_at")) c.look_at = vec3(*v);
  if (auto v = n.find("up")) c.up = vec3(*v);
  if (auto v = n.find("fov_y_deg"))
    c.fov_y_deg = number(*v, "a number in (0, 180)", [](double x) { return x > 0 && x < 180; });
  if (auto v = n.find("width")) c.width = int(integer(*v, 1, 16384));
  if (auto v = n.find("height")) c.height = int(integer(*v, 1, 16384));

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

void parseSolver(const Node& n, Scene& scene) {
  expectKeys(n, {"form_factors", "hemicube_resolution", "hemicube_samples", "hemicube_culling", "accumulation",
                 "raycast", "hybrid",
                 "patch_size", "element_size", "tolerance", "max_shots", "matrix_budget_mb", "seed", "batch",
                 "crease_angle_deg"});
  SolverSettings& s = scene.solver;
  if (auto v = n.find("form_factors")) {
    std::vector<std::string_view> names;
    for (const auto& info : kFormFactorMethods) names.push_back(info.name);
    s.form_factors = *parseFormFactorMethod(oneOf(*v, names));
  }
  if (auto v = n.find("accumulation")) s.accumulation = oneOf(*v, kAccumulations);
  if (auto v = n.find("hemicube_samples")) s.hemicube_samples = int(integer(*v, 1, 1024));
  if (auto v = n.find("hemicube_culling")) {
    if (!v->value.is_boolean()) v->fail("expected true or false, got " + kind(v->value));
    s.hemicube_culling = v->value.get<bool>();
  }
  if (auto v = n.find("raycast")) {
    expectKeys(*v, {"shadow_rays"});
    if (auto r = v->find("shadow_rays")) s.raycast.shadow_rays = int(integer(*r, 1, 65536));
  }
  if (auto v = n.find("hybrid")) {
    expectKeys(*v, {"near_field"});
    if (auto r = v->find("near_field"))
      s.hybrid.near_field = number(*r, "a finite number >= 0", [](double x) { return x >= 0; });
  }
  if (auto v = n.find("hemicube_resolution")) {
    s.hemicube_resolution = int(integer(*v, 2, kMaxHemicubeResolution));
    if (s.hemicube_resolution % 2 != 0)
      v->fail("expected an even integer (the side faces are R x R/2), got " +
              std::to_string(s.hemicube_resolution));
  }
  auto positive = [](double x) { return x > 0; };
  if (auto v = n.find("patch_size")) s.patch_size = number(*v, "a finite number > 0", positive);
  if (auto v = n.find("element_size")) s.element_size = number(*v, "a finite number > 0", positive);
  scene.patchSizeGiven = n.value.contains("patch_size");
  scene.elementSizeGiven = n.value.contains("element_size");
  if (scene.patchSizeGiven && scene.elementSizeGiven && s.element_size > s.patch_size)
    n["element_size"].fail("element_size " + show(s.element_size) + " must not exceed patch_size " +
                           show(s.patch_size));
  if (auto v = n.find("tolerance"))
    s.tolerance = number(*v, "a number in (0, 1)", [](double x) { return x > 0 && x < 1; });
  if (auto v = n.find("max_shots")) s.max_shots = integer(*v, 1);
  if (auto v = n.find("matrix_budget_mb")) s.matrix_budget_mb = number(*v, "a finite number > 0", positive);
  if (auto v = n.find("seed"))
    s.seed = v->value.is_number_unsigned() ? v->value.get<uint64_t>() : uint64_t(integer(*v, 0));
  if (auto v = n.find("batch")) s.batch = int(integer(*v, 0, 4096));
  if (auto v = n.find("crease_angle_deg"))
    s.crease_angle_deg = number(*v, "a number of degrees in [0, 180]", [](double x) { return x >= 0 && x <= 180; });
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
  expectKeys(root, {"version", "materials", "surfaces", "camera", "solver"}, {"materials", "surfaces"});
  Scene scene;
  scene.file = root.file;
  if (auto v = root.find("version"); v && integer(*v, 0) != kSceneVersion)
    v->fail("unsupported scene format version " + v->value.dump() + " (expected " +
            std::to_string(kSceneVersion) + ")");

  Node materials = root["materials"];
  expectObject(materials);
  if (materials.value.empty()) materials.fail("expected at least one material, got an empty object");
  std::map<std::string, uint32_t> materialIndex;
  for (const auto& [name, value] : materials.value.items()) {
    materialIndex[name] = uint32_t(scene.materials.size());
    scene.materials.push_back(parseMaterial(materials[name], name));
  }

  Node surfaces = root["surfaces"];
  if (!surfaces.value.is_array()) surfaces.fail("expected an array of surfaces, got " + kind(surfaces.value));
  if (surfaces.value.empty()) surfaces.fail("expected at least one surface, got an empty array");
  std::vector<PendingShape> pending;
  for (size_t i = 0; i < surfaces.value.size(); ++i)
    scene.surfaces.push_back(parseSurface(surfaces[i], materialIndex, scene, pending));

  if (auto camera = root.find("camera")) scene.camera = parseCamera(*camera);
  if (auto solver = root.find("solver")) parseSolver(*solver, scene);
  resolveDefaults(scene, pending);
  return scene;
}

nlohmann::json toJson(const glm::dvec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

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

Scene loadScene(const std::string& path, const std::vector<Override>& overrides) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path + ": cannot read file: " + std::strerror(errno));
  std::string text;
  char buffer[65536];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) text.append(buffer, n);
  int error = std::ferror(f) ? errno : 0;
  std::fclose(f);
  if (error) throw InputError(path + ": cannot read file: " + std::strerror(error));
  return parseScene(text, path, overrides);
}

nlohmann::json settingsJson(const Scene& scene) {
  const SolverSettings& s = scene.solver;
  nlohmann::json solver = {
      {"form_factors", methodInfo(s.form_factors).name},
      {"hemicube_resolution", s.hemicube_resolution},
      {"hemicube_samples", s.hemicube_samples},
      {"hemicube_culling", s.hemicube_culling},
      {"accumulation", s.accumulation},
      {"raycast", {{"shadow_rays", s.raycast.shadow_rays}}},
      {"hybrid", {{"near_field", s.hybrid.near_field}}},
      {"patch_size", s.patch_size},
      {"element_size", s.element_size},
      {"tolerance", s.tolerance},
      {"max_shots", s.max_shots},
      {"matrix_budget_mb", s.matrix_budget_mb},
      {"seed", s.seed},
      {"batch", s.batch},
      {"crease_angle_deg", s.crease_angle_deg},
      {"patch_size_derived", !scene.patchSizeGiven},
      {"element_size_derived", !scene.elementSizeGiven},
  };
  nlohmann::json camera = nullptr;
  if (const auto& c = scene.camera)
    camera = {{"position", toJson(c->position)}, {"look_at", toJson(c->look_at)}, {"up", toJson(c->up)},
              {"fov_y_deg", c->fov_y_deg}, {"width", c->width}, {"height", c->height}};
  return {{"solver", solver}, {"camera", camera}};
}

}  // namespace rad
