// Experiment files: parsed like scene files (line and column for bad JSON, duplicate keys and
// unknown keys refused), then every setting is checked by loading the scene with it, and an
// error is reported at the setting's place in the experiment file, not in the scene's terms.
#include "experiment.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "base/error.h"
#include "base/input_file.h"
#include "output/output.h"
#include "scene/scene.h"

namespace rad::bench {
namespace {

namespace fs = std::filesystem;

std::string escapeKey(const std::string& key) {  // RFC 6901
  std::string out;
  for (char c : key) out += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
  return out;
}

std::string kind(const OJson& j) {
  std::string name = j.type_name();
  if (j.is_null()) return name;
  return (name[0] == 'a' || name[0] == 'o' ? "an " : "a ") + name;
}


struct Node {
  const OJson& value;
  std::string path;
  const std::string& file;
  Node operator[](const std::string& key) const { return {value.at(key), path + "/" + escapeKey(key), file}; }
  Node operator[](size_t i) const { return {value.at(i), path + "/" + std::to_string(i), file}; }
  [[noreturn]] void fail(const std::string& what) const { throw InputError(locate(file, path, what)); }
};

void expectKeys(const Node& n, std::initializer_list<const char*> allowed) {
  if (!n.value.is_object()) n.fail("expected an object, got " + kind(n.value));
  for (const auto& [key, value] : n.value.items()) {
    if (std::find_if(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; }) != allowed.end())
      continue;
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    n[key].fail("unknown key '" + key + "' (expected one of: " + list + ")");
  }
}

std::string str(const Node& n) {
  if (!n.value.is_string() || n.value.get<std::string>().empty())
    n.fail("expected a non-empty string, got " + (n.value.is_string() ? std::string("\"\"") : kind(n.value)));
  return n.value.get<std::string>();
}

bool boolean(const Node& n) {
  if (!n.value.is_boolean()) n.fail("expected true or false, got " + kind(n.value));
  return n.value.get<bool>();
}

std::vector<Override> overrides(const Node& n) {
  if (!n.value.is_object()) n.fail("expected an object of dotted scene keys and values, got " + kind(n.value));
  std::vector<Override> out;
  for (const auto& [key, value] : n.value.items()) out.emplace_back(key, nlohmann::json(value));
  return out;
}

struct SceneProblem {
  std::string where;  // JSON pointer in the scene, or empty
  std::string what;
};

std::string pointerOf(const std::string& dotted) {  // "solver.seed" -> "/solver/seed"
  std::string p = "/";
  for (char c : dotted) {
    if (c == '.') p += '/';
    else if (c == '/') p += "~1";
    else if (c == '~') p += "~0";
    else p += c;
  }
  return p;
}

// Loads the scene with `extra` over `base`: the scene's complaint, split into where and what.
std::optional<SceneProblem> tryLoad(const Experiment& e, const std::vector<Override>& extra) {
  std::vector<Override> all = e.base;
  all.insert(all.end(), extra.begin(), extra.end());
  std::string path = e.scenePath;
  try {
    path = scenePathOf(e, all);
    loadScene(path, sceneOverrides(all));
    return std::nullopt;
  } catch (const InputError& err) {
    SceneProblem p{"", err.what()};
    if (p.what.starts_with(path + ": ")) {
      p.what.erase(0, path.size() + 2);
      if (size_t at = p.what.find(": "); at != std::string::npos && p.what[0] == '/') {
        p.where = p.what.substr(0, at);
        p.what.erase(0, at + 2);
      }
    }
    // A swept scene file that cannot be read or parsed at all: the sweep's value is to blame.
    if (p.where.empty() && path != e.scenePath) {
      p.where = pointerOf(std::string(kSceneKey));
      p.what = path + ": " + p.what;
    }
    return p;
  }
}

// A problem of one override, reported at its place `at` in the experiment file, with the
// scene's own message (and its place in the scene when that is not the key overridden).
void check(const Experiment& e, const Override& o, const Node& at, const std::vector<Override>& before = {}) {
  std::vector<Override> extra = before;
  extra.push_back(o);
  if (auto p = tryLoad(e, extra)) {
    if (!p->where.empty() && p->where != pointerOf(o.first)) p->what += " (at " + p->where + " in " + e.scenePath + ")";
    at.fail(p->what);
  }
}

std::string display(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

void parseSweep(const Node& n, Experiment& e) {
  auto product = [&](const Node& p) {
    if (!p.value.is_object() || p.value.empty())
      p.fail("expected an object of dotted scene keys, each with an array of values, got " +
             (p.value.is_object() ? std::string("an empty object") : kind(p.value)));
    Product prod;
    prod.jsonPath = p.path;
    for (const auto& [key, values] : p.value.items()) {
      Node v = p[key];
      if (!values.is_array() || values.empty())
        v.fail("expected a non-empty array of values, got " +
               (values.is_array() ? std::string("an empty array") : kind(values)));
      std::set<std::string> seen;
      prod.keys.push_back(key);
      prod.values.emplace_back();
      for (size_t i = 0; i < values.size(); ++i) {
        if (!seen.insert(values[i].dump()).second) v[i].fail("repeated value " + values[i].dump());
        prod.values.back().push_back(nlohmann::json(values[i]));
      }
    }
    e.products.push_back(std::move(prod));
  };
  if (n.value.is_array()) {
    if (n.value.empty()) n.fail("expected a non-empty array of products");
    for (size_t i = 0; i < n.value.size(); ++i) product(n[i]);
  } else {
    product(n);
  }
  // Every combination is loaded, since some values are only wrong together (element_size >
  // patch_size); the problem is reported at the value the scene names, else at the product.
  for (const Point& pt : expand(e)) {
    auto p = tryLoad(e, pt.values);
    if (!p) continue;
    const Product& prod = e.products[pt.product];
    std::string others, combo;
    size_t culprit = prod.keys.size();
    for (size_t k = 0; k < prod.keys.size(); ++k)
      if (p->where == pointerOf(prod.keys[k])) culprit = k;
    for (size_t k = 0; k < prod.keys.size(); ++k) {
      std::string kv = prod.keys[k] + "=" + display(pt.values[k].second);
      combo += (combo.empty() ? "" : ", ") + kv;
      if (k != culprit) others += (others.empty() ? "" : ", ") + kv;
    }
    if (culprit == prod.keys.size()) {
      std::string in = p->where.empty() ? "" : " (at " + p->where + " in " + e.scenePath + ")";
      throw InputError(locate(e.file, prod.jsonPath, "the combination " + combo + ": " + p->what + in));
    }
    const auto& vals = prod.values[culprit];
    size_t index = std::find(vals.begin(), vals.end(), pt.values[culprit].second) - vals.begin();
    std::string at = prod.jsonPath + "/" + escapeKey(prod.keys[culprit]) + "/" + std::to_string(index);
    throw InputError(locate(e.file, at, p->what + (others.empty() ? "" : " (with " + others + ")")));
  }
}

void parseReference(const Node& n, Experiment& e) {
  if (!n.value.is_object()) n.fail("expected an object, got " + kind(n.value));
  if (n.value.contains("analytic")) {
    expectKeys(n, {"analytic"});
    Node a = n["analytic"];
    if (!a.value.is_object() || a.value.empty())
      a.fail("expected an object of surface names, each with its mean radiosity B as [r, g, b]");
    Scene scene = loadScene(e.scenePath, e.base);
    std::string names;
    for (const Surface& s : scene.surfaces)
      if (names.find("'" + s.name + "'") == std::string::npos) names += (names.empty() ? "'" : ", '") + s.name + "'";
    for (const auto& [name, value] : a.value.items()) {
      Node v = a[name];
      if (std::none_of(scene.surfaces.begin(), scene.surfaces.end(), [&](const Surface& s) { return s.name == name; }))
        v.fail("no surface named '" + name + "' in " + e.scenePath + " (its surfaces are " + names + ")");
      if (!value.is_array() || value.size() != 3)
        v.fail("expected an array of 3 numbers, got " +
               (value.is_array() ? "an array of " + std::to_string(value.size()) : kind(value)));
      glm::dvec3 b;
      for (int c = 0; c < 3; ++c) {
        if (!value[c].is_number() || !(value[c].get<double>() > 0) || !std::isfinite(value[c].get<double>()))
          v[size_t(c)].fail("expected a finite number > 0 (a relative error needs a non-zero reference), got " +
                            (value[c].is_number() ? value[c].dump() : kind(value[c])));
        b[c] = value[c].get<double>();
      }
      e.reference.analytic.emplace_back(name, b);
    }
    e.reference.kind = Reference::Kind::Analytic;
    return;
  }
  e.reference.overrides = overrides(n);
  if (e.reference.overrides.empty())
    n.fail("expected scene overrides for the reference run, or {\"analytic\": {...}}; got an empty object");
  for (size_t i = 0; i < e.reference.overrides.size(); ++i)
    check(e, e.reference.overrides[i], n[e.reference.overrides[i].first],
          {e.reference.overrides.begin(), e.reference.overrides.begin() + i});
  e.reference.kind = Reference::Kind::Run;
}

std::string fileName(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum((unsigned char)c) || c == '-' ? c : '_';
  return out;
}

void parsePlots(const Node& n, Experiment& e) {
  if (!n.value.is_array()) n.fail("expected an array of plots, got " + kind(n.value));
  std::vector<std::string> keys = sweepKeys(e);
  auto isKey = [&](const std::string& k) { return std::find(keys.begin(), keys.end(), k) != keys.end(); };
  std::string metrics;
  for (const std::string& m : metricNames()) metrics += (metrics.empty() ? "" : ", ") + m;
  std::string keyList;
  for (const std::string& k : keys) keyList += (keyList.empty() ? "" : ", ") + k;
  std::set<std::string> files;
  for (size_t i = 0; i < n.value.size(); ++i) {
    Node p = n[i];
    expectKeys(p, {"x", "y", "series", "label", "logx", "logy", "title", "xlabel", "ylabel", "file"});
    PlotSpec s;
    s.jsonPath = p.path;
    if (!p.value.contains("x") || !p.value.contains("y")) p.fail("a plot needs \"x\" and \"y\"");
    s.x = str(p["x"]);
    if (!isKey(s.x) && !isMetric(s.x))
      p["x"].fail("expected a sweep key (" + keyList + ") or a metric (" + metrics + "), got '" + s.x + "'");
    s.y = str(p["y"]);
    if (!isMetric(s.y)) p["y"].fail("expected a metric (" + metrics + "), got '" + s.y + "'");
    // A sweep key or an array of them.
    auto keysAt = [&](const char* field) {
      std::vector<std::string> out;
      if (!p.value.contains(field)) return out;
      Node sn = p[field];
      std::vector<Node> items;
      if (sn.value.is_array())
        for (size_t k = 0; k < sn.value.size(); ++k) items.push_back(sn[k]);
      else
        items.push_back(sn);
      for (const Node& item : items) {
        std::string k = str(item);
        if (!isKey(k)) item.fail("expected a sweep key (" + keyList + "), got '" + k + "'");
        out.push_back(k);
      }
      return out;
    };
    s.series = keysAt("series");
    for (size_t k = 0; k < s.series.size(); ++k)
      if (s.series[k] == s.x) p["series"].fail("'" + s.x + "' is already the x axis");
    s.label = keysAt("label");
    if (p.value.contains("logx")) s.logx = boolean(p["logx"]);
    if (p.value.contains("logy")) s.logy = boolean(p["logy"]);
    s.title = p.value.contains("title") ? str(p["title"]) : s.y + " against " + s.x;
    s.xlabel = p.value.contains("xlabel") ? str(p["xlabel"]) : s.x;
    s.ylabel = p.value.contains("ylabel") ? str(p["ylabel"]) : s.y;
    s.file = p.value.contains("file") ? str(p["file"]) : fileName(s.y) + "_vs_" + fileName(s.x) + ".png";
    if (p.value.contains("file") && (s.file != fileName(s.file.substr(0, s.file.size() - 4)) + ".png" ||
                                     s.file.size() <= 4))
      p["file"].fail("expected a file name of letters, digits, '-' and '_' ending in .png, got '" + s.file + "'");
    if (!files.insert(s.file).second) p.fail("another plot already writes '" + s.file + "' (set \"file\")");
    // On a sweep-key x axis, a key that varies but is not a series would zigzag one curve.
    if (isKey(s.x))
      for (const Product& prod : e.products) {
        if (std::find(prod.keys.begin(), prod.keys.end(), s.x) == prod.keys.end()) continue;
        for (size_t k = 0; k < prod.keys.size(); ++k)
          if (prod.keys[k] != s.x && prod.values[k].size() > 1 &&
              std::find(s.series.begin(), s.series.end(), prod.keys[k]) == s.series.end())
            p.fail("'" + prod.keys[k] + "' takes " + std::to_string(prod.values[k].size()) + " values in " +
                   prod.jsonPath + " but is neither \"x\" nor in \"series\": one curve would mix them");
      }
    e.plots.push_back(std::move(s));
  }
}

// Without "plots": wall time, and the error when there is a reference (error_rms against a run,
// error_max_surface against analytic values), against each swept key,
// a curve per value of the keys that vary beside it (so no curve zigzags).
std::vector<PlotSpec> defaultPlots(const Experiment& e) {
  std::vector<PlotSpec> plots;
  for (const std::string& key : sweepKeys(e)) {
    std::vector<std::string> series;
    bool numeric = true;
    double lo = HUGE_VAL, hi = 0.0;
    for (const Product& prod : e.products) {
      if (std::find(prod.keys.begin(), prod.keys.end(), key) == prod.keys.end()) continue;
      for (size_t k = 0; k < prod.keys.size(); ++k) {
        if (prod.keys[k] != key && prod.values[k].size() > 1 &&
            std::find(series.begin(), series.end(), prod.keys[k]) == series.end())
          series.push_back(prod.keys[k]);
        if (prod.keys[k] != key) continue;
        for (const nlohmann::json& v : prod.values[k]) {
          numeric = numeric && v.is_number() && v.get<double>() > 0.0;
          if (v.is_number()) lo = std::min(lo, v.get<double>()), hi = std::max(hi, v.get<double>());
        }
      }
    }
    std::vector<std::string> ys = {"wall_s"};
    if (e.reference.kind == Reference::Kind::Run) ys.push_back("error_rms");
    if (e.reference.kind == Reference::Kind::Analytic) ys.push_back("error_max_surface");  // per surface only
    for (const std::string& y : ys) {
      PlotSpec s;
      s.x = key, s.y = y, s.series = series;
      s.logx = numeric && hi >= 8.0 * lo;
      s.logy = y != "wall_s";
      s.title = y + " against " + key + " (default plot)";
      s.xlabel = key, s.ylabel = y;
      s.file = fileName(y) + "_vs_" + fileName(key) + ".png";
      s.jsonPath = "/sweep";
      plots.push_back(std::move(s));
    }
  }
  return plots;
}

}  // namespace

const std::vector<std::string>& metricNames() {
  static const std::vector<std::string> names = {
      "wall_s", "solve_s", "process_cpu_s", "time_per_vertex_s", "cull_gpu_s", "raster_gpu_s", "accumulate_gpu_s", "compact_gpu_s",
      "readback_gpu_s", "device_wait_s", "readback_cpu_s", "accumulate_cpu_s", "shooting_s", "rows_s",
      "gpu_s", "cpu_s", "gpu_cpu_ratio", "hemicubes", "hemicubes_per_s", "triangles_drawn_fraction", "triangles_per_face", "shots", "unshot_fraction",
      "patches", "elements", "vertices", "triangles", "matrix_bytes", "matrix_peak_bytes", "row_evictions", "device_bytes",
      "peak_device_bytes", "peak_rss_bytes", "error_max_surface", "error_mean_surface", "error_rms", "image_rms", "image_p99",
      "image_rms_all", "image_worst_surface"};
  return names;
}

bool isMetric(const std::string& name) {
  const auto& m = metricNames();
  return std::find(m.begin(), m.end(), name) != m.end();
}

std::string scenePathOf(const Experiment& e, const std::vector<Override>& values) {
  for (const auto& [k, v] : values) {
    if (k != kSceneKey) continue;
    if (!v.is_string() || v.get<std::string>().empty())
      throw InputError("expected a scene file name (relative to the experiment file), got " + v.dump());
    fs::path scene = v.get<std::string>();
    return scene.is_absolute() ? scene.string() : (fs::path(e.file).parent_path() / scene).lexically_normal().string();
  }
  return e.scenePath;
}

std::vector<Override> sceneOverrides(const std::vector<Override>& values) {
  std::vector<Override> out;
  for (const Override& o : values)
    if (o.first != kSceneKey) out.push_back(o);
  return out;
}

std::string Point::label() const {
  std::string s;
  for (const auto& [k, v] : values) s += (s.empty() ? "" : " ") + k + "=" + display(v);
  return s.empty() ? "(base)" : s;
}

std::vector<Point> expand(const Experiment& e) {
  std::vector<Point> out;
  if (e.products.empty()) return {Point{}};
  for (size_t p = 0; p < e.products.size(); ++p) {
    const Product& prod = e.products[p];
    std::vector<size_t> at(prod.keys.size(), 0);
    while (true) {
      Point pt{p, {}};
      for (size_t k = 0; k < at.size(); ++k) pt.values.emplace_back(prod.keys[k], prod.values[k][at[k]]);
      out.push_back(std::move(pt));
      size_t k = at.size();
      while (k > 0 && ++at[k - 1] == prod.values[k - 1].size()) at[--k] = 0;  // last key fastest
      if (k == 0) break;
    }
  }
  return out;
}

std::vector<std::string> sweepKeys(const Experiment& e) {
  std::vector<std::string> keys;
  for (const Product& p : e.products)
    for (const std::string& k : p.keys)
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  return keys;
}

namespace {

// "image_reference": a `radiosity reference` directory, relative to the experiment file; its
// image must be the size of the scene's camera view (with base applied).
void parseImageReference(const Node& n, Experiment& e) {
  fs::path dir = str(n);
  e.imageReference =
      dir.is_absolute() ? dir.string() : (fs::path(e.file).parent_path() / dir).lexically_normal().string();
  if (!fs::is_regular_file(fs::path(e.imageReference) / "radiance.exr"))
    n.fail("expected a directory holding radiance.exr (written by radiosity reference --out DIR; relative paths are "
           "relative to the experiment file's directory), got '" + e.imageReference + "'");
  const Scene scene = loadScene(e.scenePath, e.base);
  if (!scene.camera) n.fail("the scene has no camera, so there is no image to compare");
  const ImageRGB ref = readExr((fs::path(e.imageReference) / "radiance.exr").string());
  if (ref.width != scene.camera->width || ref.height != scene.camera->height)
    n.fail("the reference image is " + std::to_string(ref.width) + "x" + std::to_string(ref.height) +
           " but the camera (with base) renders " + std::to_string(scene.camera->width) + "x" +
           std::to_string(scene.camera->height) + "; set camera.width and camera.height in base");
}

}  // namespace

Experiment parseExperiment(const std::string& text, const std::string& file) {
  Experiment e;
  e.file = file;
  e.name = fs::path(file).stem().string();
  e.document = parseJsonText(text, file);
  Node root{e.document, "", e.file};
  expectKeys(root, {"version", "description", "scene", "base", "sweep", "reference", "image_reference", "repeat", "warmup",
                    "plots"});
  if (e.document.contains("version")) {
    const OJson& v = e.document["version"];
    if (!v.is_number() || v.get<double>() != 1.0)
      root["version"].fail("expected 1 (the only version of the experiment format), got " + v.dump());
  }
  if (e.document.contains("description")) e.description = str(root["description"]);
  if (!e.document.contains("scene")) root.fail("missing required key 'scene'");
  // Relative to the experiment file, so an experiment runs from any directory.
  fs::path scene = str(root["scene"]);
  e.scenePath =
      scene.is_absolute() ? scene.string() : (fs::path(file).parent_path() / scene).lexically_normal().string();
  try {
    loadScene(e.scenePath);
  } catch (const InputError& err) {
    if (!fs::exists(e.scenePath)) root["scene"].fail("cannot read the scene '" + e.scenePath + "' (relative paths are "
                                                     "relative to the experiment file's directory)");
    throw;
  }
  if (e.document.contains("base")) {
    e.base = overrides(root["base"]);
    std::vector<Override> all = std::move(e.base);
    for (size_t i = 0; i < all.size(); ++i) {
      e.base.assign(all.begin(), all.begin() + i);
      check(e, all[i], root["base"][all[i].first]);
    }
    e.base = std::move(all);
  }
  if (e.document.contains("sweep")) parseSweep(root["sweep"], e);
  if (e.document.contains("reference")) parseReference(root["reference"], e);
  if (e.document.contains("image_reference")) parseImageReference(root["image_reference"], e);
  if (e.document.contains("repeat")) {
    const OJson& r = e.document["repeat"];
    if (!r.is_number_integer() || r.get<int64_t>() < 1 || r.get<int64_t>() > 1000)
      root["repeat"].fail("expected an integer in [1, 1000], got " + r.dump());
    e.repeat = r.get<int>();
  }
  if (e.document.contains("warmup")) e.warmup = boolean(root["warmup"]);
  if (e.document.contains("plots")) parsePlots(root["plots"], e);
  else e.plots = defaultPlots(e);
  return e;
}

Experiment loadExperiment(const std::string& path) {
  return parseExperiment(readInputFile(path), path);
}

}  // namespace rad::bench
