// An experiment file (format: bench/README.md): a scene, settings common to every run, the
// settings swept (cartesian products), a reference to measure error against, and the plots.
// Parsed and validated up front, so that a typo fails in seconds, not after an hour of sweep.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "scene/scene.h"

namespace rad::bench {

using OJson = nlohmann::ordered_json;

// One cartesian product: keys in file order, the first one outermost.
struct Product {
  std::vector<std::string> keys;
  std::vector<std::vector<nlohmann::json>> values;  // values[k] for keys[k]
  std::string jsonPath;                             // "/sweep" or "/sweep/1", for messages
};

// One point of the sweep: the swept keys and their values (the product's keys only).
struct Point {
  size_t product = 0;
  std::vector<Override> values;
  std::string label() const;  // "solver.hemicube_resolution=64 solver.form_factors=hemicube"
};

struct Reference {
  enum class Kind { None, Run, Analytic } kind = Kind::None;
  std::vector<Override> overrides;                             // Run: applied over base
  std::vector<std::pair<std::string, glm::dvec3>> analytic;    // Analytic: surface -> mean B
};

struct PlotSpec {
  std::string x, y;                  // a sweep key or a metric; a metric
  std::vector<std::string> series;   // sweep keys whose values make one curve each
  std::vector<std::string> label;    // sweep keys whose values annotate each point
  bool logx = false, logy = false;
  std::string title, xlabel, ylabel;
  std::string file;                  // PNG name in the output directory
  std::string jsonPath;              // "/plots/2"
};

struct Experiment {
  std::string file;        // as given, for messages
  std::string name;        // the file's stem
  std::string description;
  std::string scenePath;   // resolved against the experiment file's directory
  std::vector<Override> base;
  std::vector<Product> products;
  Reference reference;
  std::string imageReference;  // a `radiosity reference` directory (resolved); empty: no image errors
  int repeat = 1;
  bool warmup = true;
  std::vector<PlotSpec> plots;
  OJson document;          // the file as read, for results.json
};

// The numeric metrics every run records, in the order of results.csv (bench/README.md defines
// each one).
const std::vector<std::string>& metricNames();
bool isMetric(const std::string& name);

// Reads and validates; every problem is an InputError "FILE: /json/pointer: what". Each base,
// sweep and reference value is checked by loading the scene with it, and reported at its place
// in the experiment file.
Experiment loadExperiment(const std::string& path);
Experiment parseExperiment(const std::string& text, const std::string& file);

// A sweep may have the key "scene": its values are scene files (relative to the experiment
// file's directory, like "scene"), each run with the other keys; the top-level "scene" is then
// the reference's and any point's that does not sweep it.
inline constexpr std::string_view kSceneKey = "scene";
// The scene a point's values name (resolved), else e.scenePath; InputError for a non-string.
std::string scenePathOf(const Experiment& e, const std::vector<Override>& values);
// The values without "scene": the overrides applied to that scene.
std::vector<Override> sceneOverrides(const std::vector<Override>& values);

// Every point of every product, products in order, each product's first key outermost.
std::vector<Point> expand(const Experiment& e);
// The union of the products' keys, in order of first appearance.
std::vector<std::string> sweepKeys(const Experiment& e);

}  // namespace rad::bench
