// What a bake did, typed: runBake fills a BakeReport, bench reads it, and toJson
// (bake_report.cpp) is the one place that turns it into run.json. Every stage and counter is an
// enumerator whose name is spelled once, in the tables below, so a reader that names one that
// does not exist fails to compile instead of reading 0 for a key that is not there.
//
// No Vulkan here: tests/app includes this header to check the names against real bakes.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/effect_plan.h"
#include "scene/methods.h"
#include "solve/progressive.h"

namespace rad {

// The bake's own steps, timed one after another; run.json "timings": NAME_s.
enum class BakeStage { Load, Device, Mesh, SourceSetup, Solve, Refine, RenderView, Write, Count };
// What the form-factor sources time (FormFactorSource::stageTimes, which names them by
// string); run.json "timings" / "stages": NAME_s.
enum class SourceStage {
  CullSetup, CullGpu, RasterGpu, AccumulateGpu, CompactGpu, ReadbackGpu, DeviceWait, ReadbackCpu, AccumulateCpu,
  Raycast, EmbreeBuild, NearFieldSelect, NearFieldRaycast, DirectRaycast, DirectEmbreeBuild, Count
};
// What the sources count (FormFactorSource::counters); run.json "result": NAME.
enum class SourceCounter {
  TrianglesDrawn, TrianglesUnculled, DrawCommands, PatchesDrawnWhole, DirectRows, ClustersOccluded, ReceiversOccluded, Count
};

// The names, one table per enum, in enumerator order.
template <class Key>
struct KeyNames;
template <>
struct KeyNames<BakeStage> {
  static constexpr std::string_view names[] = {"load", "device", "mesh", "source_setup", "solve", "refine",
                                               "render_view", "write"};
};
template <>
struct KeyNames<SourceStage> {
  static constexpr std::string_view names[] = {
      "cull_setup",  "cull_gpu",    "raster_gpu", "accumulate_gpu",    "compact_gpu",        "readback_gpu",
      "device_wait", "readback_cpu", "accumulate_cpu", "raycast", "embree_build", "near_field_select",
      "near_field_raycast", "direct_raycast", "direct_embree_build"};
};
template <>
struct KeyNames<SourceCounter> {
  static constexpr std::string_view names[] = {"triangles_drawn", "triangles_unculled", "draw_commands",
                                               "patches_drawn_whole", "direct_rows", "clusters_occluded",
                                               "receivers_occluded"};
};
static_assert(std::size(KeyNames<BakeStage>::names) == size_t(BakeStage::Count));
static_assert(std::size(KeyNames<SourceStage>::names) == size_t(SourceStage::Count));
static_assert(std::size(KeyNames<SourceCounter>::names) == size_t(SourceCounter::Count));

template <class Key>
constexpr std::string_view name(Key k) {
  return KeyNames<Key>::names[size_t(k)];
}
template <class Key>
constexpr std::optional<Key> parseKey(std::string_view s) {
  for (size_t i = 0; i < size_t(Key::Count); ++i)
    if (KeyNames<Key>::names[i] == s) return Key(i);
  return std::nullopt;
}
template <class Key>
constexpr std::array<Key, size_t(Key::Count)> allKeys() {
  std::array<Key, size_t(Key::Count)> all{};
  for (size_t i = 0; i < all.size(); ++i) all[i] = Key(i);
  return all;
}

// Values by key, each present or not (a hemicube bake has no ray-cast stage; write_s only
// when files were written). Names a source reports that the table does not know yet are kept
// in `other` and still written, so run.json never loses one; tests/app checks it stays empty.
template <class Key, class T>
struct ByKey {
  std::array<std::optional<T>, size_t(Key::Count)> known{};
  std::map<std::string, T> other;

  T operator[](Key k) const { return known[size_t(k)].value_or(T{}); }  // 0 when absent
  bool has(Key k) const { return known[size_t(k)].has_value(); }
  void set(Key k, T v) { known[size_t(k)] = v; }
  void set(const std::string& n, T v) {
    if (auto k = parseKey<Key>(n)) set(*k, v);
    else other[n] = v;
  }
  // Every present value by name (known ones first, in enumerator order), with `suffix`.
  template <class F>
  void forEach(F&& f, std::string_view suffix = "") const {
    for (Key k : allKeys<Key>())
      if (has(k)) f(std::string(name(k)) + std::string(suffix), *known[size_t(k)]);
    for (const auto& [n, v] : other) f(n + std::string(suffix), v);
  }
};

struct BakeDevice {
  std::string name, type, driver, driverInfo;
  uint32_t index = 0;
  std::string pipelineCache;  // "off", "none", "loaded" or "ignored: WHY" (compute/pipeline_cache.h)
};

struct BakeCounts {
  size_t surfaces = 0, patches = 0, elements = 0, triangles = 0, vertices = 0;
  size_t batch = 0;  // shooters per call to the source
};

// run.json "result".
struct BakeOutcome {
  bool converged = false;
  StopReason stopReason = StopReason::Converged;
  int64_t shots = 0;
  // Rows the source computed: hemicubes, or ray-cast rows for the ray caster (run.json keeps
  // the key "hemicubes"; methodInfo(method).rowName says which in messages).
  uint64_t rows = 0;
  double rowsPerSecond = 0.0;  // rows / solve wall time; "hemicubes_per_second"
  double unshotFraction = 0.0;
  double emittedPower = 0.0;
  size_t matrixBytes = 0, matrixPeakBytes = 0;
  uint64_t rowEvictions = 0;
  FormFactorMethod method = FormFactorMethod::Hemicube;
  std::string source;  // the source's own name(); "source"
  size_t deviceBytes = 0;
  // The process's peak resident memory (VmHWM), and the most device memory held at once
  // during the bake (every allocation through compute/: sources, camera view, staging).
  uint64_t peakHostBytes = 0, peakDeviceBytes = 0;
  ByKey<SourceCounter, uint64_t> counters;
};

// run.json "timings", in seconds.
struct BakeTimings {
  ByKey<BakeStage, double> stages;
  double rows = 0.0;      // waiting for rows from the source, within solve
  // The source making rows, within solve: rows without overlap; with it (RADIOSITY_OVERLAP),
  // on a worker thread, rows - row_making of it hidden behind the shots.
  double rowMaking = 0.0;
  // Creating the device, on a thread beside load and mesh (stage "device" is what was left).
  double deviceStart = 0.0;
  double shooting = 0.0;  // the shooting updates, within solve
  double total = 0.0;
  ByKey<SourceStage, double> source;  // "stages"
};

// run.json "refinement": what solver.refinement "adaptive" did (mode alone for "uniform").
struct RefinementReport {
  std::string mode = "uniform";
  uint64_t emitterPatches = 0, partlyHiddenPatches = 0, elements = 0, splitElements = 0, cells = 0;
  uint64_t displayVertices = 0, displayTriangles = 0, directRays = 0, evaluations = 0;
  double indirectSmoothing = 0.0;
  // The gather at contacts (solve/contact_gather.h), reported where contact_reach > 0.
  bool contact = false;
  uint64_t contactVertices = 0, contactFactors = 0, contactVisibilityPoints = 0;
  double contactSeconds = 0.0;
  struct Surface {
    std::string name;
    uint64_t elements = 0, splitElements = 0, cells = 0;
  };
  std::vector<Surface> surfaces;
};

// run.json "display": how preview.png and baked.glb show radiance, and the snapshots taken.
struct DisplayReport {
  double ev = 0.0;              // --exposure
  bool fixedExposure = false;   // --fixed-exposure
  std::string viewTransform = "reinhard";
  double exposure = 1.0;        // the scale applied to radiance before the transform
  double white = 1.0;           // Reinhard's white point (scaled luminance)
  double snapshotEvery = 0.0;   // seconds; 0: none
  uint64_t snapshots = 0;
  double snapshotSeconds = 0.0; // spent writing them, within the solve
};

// run.json "resumed_from": the state a --resume bake went on from.
struct ResumeReport {
  std::string state;  // absolute path of state.bin
  int64_t shots = 0;
  double unshotFraction = 0.0;
  StopReason stopReason = StopReason::Converged;
};

// run.json "lightmap", with --lightmap (output/lightmap.h): the atlas and its charts' rectangles
// (in texels, gutters included), each named by its surface.
struct LightmapReport {
  int width = 0, height = 0, gutter = 0;
  double texel = 0.0;  // scene units
  struct Chart {
    std::string surface;
    int x = 0, y = 0, width = 0, height = 0;
  };
  std::vector<Chart> charts;
};

// run.json "lights": what the lights' first shots did (absent without lights).
struct LightReport {
  size_t lights = 0;
  uint64_t rays = 0;         // shadow rays of the first shots
  double power = 0.0;        // W, channels summed: what they send into the scene's bounding sphere
  double received = 0.0;     // W, channels summed: what the scene's surfaces received of it
  double seconds = 0.0;
  std::string method;        // solver.light_method: "raster" or "raycast"
  int resolution = 0;        // raster: solver.light_resolution; 0 for raycast
  uint64_t views = 0;        // raster: item-buffer views rendered (6 per point or spot, 1 per directional)
};

struct BakeReport {
  std::string version, gitRevision, scenePath;
  std::string commandLine, startTimeUtc;  // "radiosity bake ...", "2026-12-17T18:35:00Z"
  std::vector<std::string> inputFiles;    // the scene and each OBJ file, absolute
  std::optional<ResumeReport> resume;
  // settingsJson(scene) plus "ambient_in_images": the scene's settings table serialises itself.
  nlohmann::json settings;
  BakeDevice device;
  std::vector<std::string> warnings;
  BakeCounts counts;
  BakeOutcome result;
  BakeTimings timings;
  RefinementReport refinement;
  DisplayReport display;
  std::optional<LightmapReport> lightmap;
  EffectPlan effects;  // run.json "effects"
  LightReport lights;
};

// What run.json holds (its keys and values are what users and tests read).
nlohmann::json toJson(const BakeReport& report);

}  // namespace rad
