#include "bench.h"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <optional>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "bake.h"
#include "base/utc_time.h"
#include "context.h"
#include "base/error.h"
#include "flags.h"
#include "experiment.h"
#include "metrics.h"
#include "output/output.h"
#include "report.h"

namespace rad::bench {
namespace {

namespace fs = std::filesystem;

std::atomic<int> g_stop{0};

void onSignal(int sig) {
  g_stop.store(sig);
  std::signal(sig, SIG_DFL);  // a second signal ends the process at once
}

std::string hostName() {
  char buf[256] = {0};
  return ::gethostname(buf, sizeof buf - 1) == 0 ? buf : "unknown";
}

OJson toJson(const std::vector<Override>& overrides) {
  OJson o = OJson::object();
  for (const auto& [k, v] : overrides) o[k] = OJson(v);
  return o;
}

std::string display(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

std::string shortLabel(const Point& p) {
  std::string s;
  for (const auto& [k, v] : p.values) {
    size_t dot = k.rfind('.');
    s += (s.empty() ? "" : " ") + (dot == std::string::npos ? k : k.substr(dot + 1)) + "=" + display(v);
  }
  return s.empty() ? "(base)" : s;
}

std::string sci(const OJson& v) {
  if (!v.is_number()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", v.get<double>());
  return buf;
}

std::string shellQuote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,") ==
                        std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Reruns an exception with `context` in front, keeping its kind (and so the exit status).
[[noreturn]] void rethrowWith(const std::string& context) {
  try {
    throw;
  } catch (const InputError& e) {
    throw InputError(context + e.what());
  } catch (const std::exception& e) {
    throw RuntimeError(context + e.what());
  }
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", s);
  return buf;
}

void writeResults(const OJson& results, const std::string& outDir) {
  writeTextAtomic((fs::path(outDir) / "results.csv").string(), resultsCsv(results));
  writeTextAtomic((fs::path(outDir) / "results.json").string(), results.dump(2) + "\n");
}

}  // namespace

const char* const kUsage = R"(usage: radiosity bench EXPERIMENT.json [flags]

Runs an experiment (format: bench/README.md): its reference run if it has one, warm-up runs
that are not recorded (until the device time settles), then every point of its sweep "repeat"
times, each measured against the reference.
Writes, each file atomically, into the output directory:
  results.csv    one row per run: the swept values, wall and per-stage times, GPU/CPU split,
                 hemicubes per second, shots, memory, error against the reference, device
  results.json   the same, plus the experiment, the reference and per-surface means
  summary.md     one row per point (medians over the repeats), and the plots
  NAME.png       each plot of the experiment, drawn by gnuplot from NAME.gp beside it
results.csv and results.json are rewritten after every run, so an interrupted sweep keeps
what it measured. One progress line per run goes to stderr.

flags:
  --out DIR                output directory (default out/bench/<experiment file stem>)
  --device auto|cpu|gpu|N  Vulkan device, as for `radiosity bake` (default auto)
  --repeat N               run each point N times, instead of the experiment's "repeat"
  --replot                 run nothing: redraw summary.md and the plots from DIR/results.json
                           (after editing the experiment's "plots", or when the runs were made
                           where gnuplot is not installed)
  --dry-run                run nothing: check the experiment (every point's scene loads with its
                           values), list the runs it would make on stdout, and estimate its time
                           from a short calibration: each point (and the reference run) baked
                           once for at most 8 shots, nothing written; a full run is estimated as
                           the calibration's time outside the solve plus one row per patch at
                           the calibration's seconds per row (a converged bake computes each
                           patch's row about once)
  --no-calibration         with --dry-run: only check and list, open no device
  --quiet                  no progress lines
  --help                   this text

Exit codes: 0 ok; 1 a run failed or the sweep was interrupted (the outputs hold the runs
made); 2 a bad experiment file or flag, e.g.
  bench/x.json: /sweep/solver.hemicube_resolution/2: expected an integer in [2, 8192], got 3
)";

namespace {

// --dry-run: the runs the experiment would make, on stdout.
int listRuns(const Experiment& e) {
  // loadExperiment has loaded the scene with every point's values already.
  const std::vector<Point> points = expand(e);
  std::printf("%s: %zu points x %d repeats = %zu runs of %s%s%s\n", e.file.c_str(), points.size(), e.repeat,
              points.size() * size_t(e.repeat), e.scenePath.c_str(), e.warmup ? ", after warm-up runs" : "",
              e.reference.kind == Reference::Kind::Run ? ", plus one reference run" : "");
  for (size_t i = 0; i < points.size(); ++i) std::printf("  %zu: %s\n", i + 1, points[i].label().c_str());
  return 0;
}

// summary.md and the plots, from the results; the list of outputs on stdout.
void finish(const Experiment& e, const OJson& results, const std::string& outDir) {
  std::string summary = (fs::path(outDir) / "summary.md").string();
  writeTextAtomic(summary, summaryMarkdown(e, results));
  std::vector<std::string> warnings;
  std::vector<std::string> pngs = drawPlots(e, results, outDir, warnings);
  for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::printf("results in %s/\n", outDir.c_str());
  for (const char* f : {"results.csv", "results.json", "summary.md"})
    if (fs::exists(fs::path(outDir) / f)) std::printf("  %s\n", (fs::path(outDir) / f).c_str());
  for (const std::string& p : pngs) std::printf("  %s\n", p.c_str());
}

// --replot: summary.md and the plots again from outDir/results.json.
int replot(const Experiment& e, const std::string& outDir) {
  fs::path saved = fs::path(outDir) / "results.json";
  std::ifstream f(saved);
  if (!f) throw InputError(saved.string() + ": cannot read file (--replot needs the results of an earlier run)");
  OJson results;
  try {
    results = OJson::parse(f);
  } catch (const std::exception& err) {
    throw InputError(saved.string() + ": not valid JSON: " + err.what());
  }
  if (results.value("format", "") != "radiosity-bench" || results.value("version", 0) != 1)
    throw InputError(saved.string() + ": not the results of radiosity bench (format radiosity-bench, version 1)");
  if (results.value("name", "") != e.name)
    std::fprintf(stderr, "warning: %s holds the results of '%s', not of %s\n", saved.c_str(),
                 results.value("name", "").c_str(), e.file.c_str());
  finish(e, results, outDir);
  return 0;
}

// results.json before the first run: what was asked, where and when; no runs yet.
OJson resultsHeader(const Experiment& e, const BenchOptions& o) {
  OJson results;
  results["format"] = "radiosity-bench";
  results["version"] = 1;
  results["experiment"] = e.file;
  results["name"] = e.name;
  results["description"] = e.description;
  results["scene"] = e.scenePath;
  results["command"] = o.command;
  results["date_utc"] = utcNow();
  results["host"] = hostName();
  results["device"] = "";
  results["driver"] = "";
  results["git_revision"] = "";
  results["repeat"] = e.repeat;
  results["warmup"] = e.warmup;
  results["base"] = toJson(e.base);
  results["sweep_keys"] = sweepKeys(e);
  results["experiment_json"] = e.document;
  results["reference"] = {{"kind", "none"}};
  results["image_reference"] = e.imageReference;
  results["runs"] = OJson::array();
  results["complete"] = false;
  return results;
}

// One experiment under way: its device, the options every bake shares, the results so far.
struct Sweep {
  const Experiment& e;
  const BenchOptions& o;
  std::string outDir;
  // One device for the whole experiment: opening it is not part of any run's cost, and
  // NVIDIA's driver stops creating instances after ~30 in one process.
  std::unique_ptr<vk::Context> context;
  OJson results;
  std::optional<ReferenceDir> image;  // the experiment's image_reference, loaded

  void say(const std::string& line) const {
    if (!o.quiet) std::fprintf(stderr, "%s\n", line.c_str());
  }
  BakeResult bake(const std::vector<Override>& extra) const {
    BakeOptions b;
    std::vector<Override> all = e.base;
    all.insert(all.end(), extra.begin(), extra.end());
    b.scenePath = scenePathOf(e, all);  // a sweep of "scene" picks the file
    b.device = o.device;
    b.context = context.get();
    b.progress = false;
    b.writeOutputs = false;
    b.renderImage = image.has_value();
    b.stopSignal = &g_stop;
    b.overrides = sceneOverrides(all);
    return runBake(b);
  }
  // Whether a point's form factors come from the device (hemicube, hybrid) or the host alone
  // (raycast).
  bool usesDevice(const std::vector<Override>& values) const {
    std::vector<Override> all = e.base;
    all.insert(all.end(), values.begin(), values.end());
    return methodInfo(loadScene(scenePathOf(e, all), sceneOverrides(all)).solver.form_factors).needsDevice;
  }
  // results.json names the device of the first run measured.
  void noteDevice(const OJson& m) {
    if (results["device"] == "") {
      results["device"] = m["device"];
      results["driver"] = m["driver"];
      results["git_revision"] = m["git_revision"];
    }
  }
};

// The experiment's reference: a run of its own (measured and recorded), its analytic values,
// or none.
ReferenceData takeReference(Sweep& s) {
  const Reference& r = s.e.reference;
  if (r.kind == Reference::Kind::Analytic) {
    OJson values = OJson::object();
    for (const auto& [name, B] : r.analytic) values[name] = {B.x, B.y, B.z};
    s.results["reference"] = {{"kind", "analytic"}, {"values", values}};
  }
  if (r.kind != Reference::Kind::Run) return referenceFrom(r);
  s.say("reference run: " + toJson(r.overrides).dump());
  BakeResult run;
  resetPeakRss();
  double cpu0 = processCpuSeconds();
  try {
    run = s.bake(r.overrides);
  } catch (...) {
    rethrowWith("reference run: ");
  }
  if (run.interrupted) throw RuntimeError("interrupted during the reference run: nothing measured");
  if (!run.converged) std::fprintf(stderr, "warning: the reference run stopped at max_shots before converging\n");
  OJson m = measure(run, peakRssBytes(), processCpuSeconds() - cpu0);
  s.noteDevice(m);
  OJson rj = {{"kind", "run"}, {"overrides", toJson(r.overrides)}};
  for (auto& [k, v] : m.items()) rj[k] = v;
  s.results["reference"] = rj;
  s.say("reference: solve " + seconds(m["solve_s"].get<double>()) + ", " +
        std::to_string(m["hemicubes"].get<uint64_t>()) + " rows, " + std::to_string(m["shots"].get<int64_t>()) +
        " shots");
  return referenceFrom(run);
}

// Unrecorded runs of a point before any is measured: pipeline compilation, page faults and
// caches, and the GPU's clocks after the ray-cast reference left it idle. A device point
// repeats until two runs' device times agree within 10% and the warm-up has kept the device
// busy for 3 s (at most 30 runs or 60 s). Returns early on a signal (g_stop).
void warmUp(const Sweep& s, const Point& point) {
  const bool device = s.usesDevice(point.values);
  double previous = -1.0, spent = 0.0, first = 0.0;
  int runs = 0;
  try {
    while (true) {
      BakeResult w = s.bake(point.values);
      ++runs;
      if (g_stop.load()) return;
      const auto& st = w.report.timings.source;
      const double d = st[SourceStage::RasterGpu] + st[SourceStage::CullGpu] + st[SourceStage::AccumulateGpu] +
                       st[SourceStage::CompactGpu];
      spent += w.report.timings.total;
      if (runs == 1) first = d;
      const bool settled = previous > 0.0 && std::abs(d - previous) <= 0.1 * previous && spent >= 3.0;
      previous = d;
      if (!device || settled || runs >= 30 || spent >= 60.0) break;
    }
  } catch (...) {
    rethrowWith(std::string("warm-up run (") + point.label() + "): ");
  }
  s.say("warm-up (not recorded): " + shortLabel(point) + ", " + std::to_string(runs) + (runs == 1 ? " run" : " runs") +
        (device ? " in " + seconds(spent) + ", device time " + seconds(first) + " first, " + seconds(previous) + " last"
                : ""));
}

// (repeat, point) in the order they run. Device points (hemicube, hybrid) run first, all their
// repeats, then the host-only ones (raycast): a GPU left idle through host-only runs for a few
// seconds drops its clocks and needs seconds of load to come back (on an H100 the next
// hemicube runs' rasterization took 2-5x longer, for several runs). Within each group the
// repeats go round-robin. `firstDevice`: the first device point, if any.
std::vector<std::pair<int, size_t>> schedule(const Sweep& s, const std::vector<Point>& points,
                                             std::optional<size_t>& firstDevice) {
  std::vector<size_t> devicePoints, hostPoints;
  for (size_t p = 0; p < points.size(); ++p) (s.usesDevice(points[p].values) ? devicePoints : hostPoints).push_back(p);
  if (!devicePoints.empty()) firstDevice = devicePoints[0];
  std::vector<std::pair<int, size_t>> order;
  for (const std::vector<size_t>* group : {&devicePoints, &hostPoints})
    for (int rep = 0; rep < s.e.repeat; ++rep)
      for (size_t p : *group) order.push_back({rep, p});
  return order;
}

// --dry-run's estimate of one run from a calibration bake of at most kCalibrationShots shots:
// its time outside the solve, plus one row per patch at its seconds per row.
constexpr int64_t kCalibrationShots = 8;
double estimateRun(const Sweep& s, const std::vector<Override>& values) {
  std::vector<Override> v = values;
  v.emplace_back("solver.max_shots", kCalibrationShots);
  const BakeResult r = s.bake(v);
  const double solve = r.report.timings.stages[BakeStage::Solve];
  const double perRow = solve / double(std::max<uint64_t>(1, r.report.result.rows));
  return (r.report.timings.total - solve) + double(r.report.counts.patches) * perRow;
}

int estimateTime(const Experiment& e, const BenchOptions& o) {
  Sweep s{e, o, "", nullptr, {}};
  s.context = vk::createContext(o.device);
  std::printf("calibration on %s (at most %lld shots per point):\n", s.context->description().c_str(),
              (long long)kCalibrationShots);
  const std::vector<Point> points = expand(e);
  double total = 0.0, first = -1.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double t = estimateRun(s, points[i].values);
    if (first < 0 && s.usesDevice(points[i].values)) first = t;
    std::printf("  %zu: about %s per run\n", i + 1, seconds(t).c_str());
    total += t * e.repeat;
  }
  if (e.reference.kind == Reference::Kind::Run) {
    const double t = estimateRun(s, e.reference.overrides);
    std::printf("  reference run: about %s\n", seconds(t).c_str());
    total += t;
  }
  if (e.warmup) total += std::max(first, 0.0);  // at least one warm-up run, more until the device settles
  std::printf("estimated time: %s (%zu runs%s)\n", seconds(total).c_str(), points.size() * size_t(e.repeat),
              e.warmup ? " and a warm-up run" : "");
  return 0;
}

// One measured run, appended to the results (which are rewritten at once). Returns its
// progress line; counts a failure in `failed` and sets `interrupted` when the bake was.
std::string measuredRun(Sweep& s, const Point& point, size_t p, int rep, size_t index, const ReferenceData& ref,
                        size_t& failed, bool& interrupted) {
  OJson rec;
  rec["run"] = index;
  rec["point"] = p;
  rec["repeat"] = rep;
  rec["values"] = toJson(point.values);
  std::string line;
  resetPeakRss();
  double cpu0 = processCpuSeconds();
  try {
    BakeResult r = s.bake(point.values);
    OJson m = measure(r, peakRssBytes(), processCpuSeconds() - cpu0);
    rec["status"] = r.interrupted ? "interrupted" : "ok";
    for (auto& [k, v] : m.items()) rec[k] = v;
    addErrors(rec, r, ref);
    addImageErrors(rec, r, s.image ? &*s.image : nullptr);
    s.noteDevice(m);
    interrupted = r.interrupted;
    char buf[256];
    std::snprintf(buf, sizeof buf, "solve %.3f s, %llu hemicubes (%.0f/s), %lld shots, error max %s rms %s",
                  m["solve_s"].get<double>(), (unsigned long long)m["hemicubes"].get<uint64_t>(),
                  m["hemicubes_per_s"].get<double>(), (long long)m["shots"].get<int64_t>(),
                  sci(rec["error_max_surface"]).c_str(), sci(rec["error_rms"]).c_str());
    line = buf;
    if (!rec["image_rms"].is_null())
      line += ", image rms " + sci(rec["image_rms"]) + " p99 " + sci(rec["image_p99"]);
    if (!r.converged) line += r.interrupted ? " (interrupted)" : " (max_shots reached)";
  } catch (const std::exception& err) {
    rec["status"] = std::string("failed: ") + err.what();
    line = std::string("FAILED: ") + err.what();
    ++failed;
  }
  s.results["runs"].push_back(rec);
  writeResults(s.results, s.outDir);
  return line;
}

}  // namespace

int runBench(const BenchOptions& o) {
  Experiment e = loadExperiment(o.experimentPath);
  if (o.repeat) e.repeat = *o.repeat;
  if (o.dryRun) {
    listRuns(e);
    return o.calibrate ? estimateTime(e, o) : 0;
  }
  const std::string outDir = o.outDir.empty() ? (fs::path("out") / "bench" / e.name).string() : o.outDir;
  try {
    ensureWritableDirectory(outDir);
  } catch (const RuntimeError& err) {
    throw InputError(std::string("--out: ") + err.what());
  }
  if (o.replot) return replot(e, outDir);

  const std::vector<Point> points = expand(e);
  Sweep s{e, o, outDir, nullptr, resultsHeader(e, o), std::nullopt};
  if (!e.imageReference.empty()) s.image = loadReferenceDir(e.imageReference);
  g_stop.store(0);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  s.context = vk::createContext(o.device);
  s.say("device: " + s.context->description());
  const size_t total = points.size() * size_t(e.repeat);
  s.say("bench " + e.name + ": " + std::to_string(points.size()) + " points x " + std::to_string(e.repeat) +
        " repeats = " + std::to_string(total) + " runs of " + e.scenePath);
  const ReferenceData ref = takeReference(s);
  std::optional<size_t> firstDevice;
  const std::vector<std::pair<int, size_t>> order = schedule(s, points, firstDevice);
  if (e.warmup) {
    warmUp(s, points[firstDevice.value_or(0)]);
    if (g_stop.load()) throw RuntimeError("interrupted during the warm-up run: nothing measured");
  }

  size_t failed = 0, done = 0;
  bool interrupted = false;
  if (!resetPeakRss())
    std::fprintf(stderr, "warning: cannot reset the peak-memory counter: peak_rss_bytes is the process's peak\n");
  for (const auto& [rep, p] : order) {
    if (interrupted) break;
    const std::string line = measuredRun(s, points[p], p, rep, done, ref, failed, interrupted);
    ++done;
    char head[64];
    std::snprintf(head, sizeof head, "[%zu/%zu] ", done, total);
    s.say(head + shortLabel(points[p]) + (e.repeat > 1 ? " #" + std::to_string(rep + 1) : "") + ": " + line);
    if (g_stop.load()) interrupted = true;
  }
  s.results["complete"] = !interrupted;
  writeResults(s.results, outDir);
  finish(e, s.results, outDir);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (interrupted) {
    std::fprintf(stderr, "radiosity: interrupted by signal %d after %zu of %zu runs; the outputs hold those\n",
                 g_stop.load(), done, total);
    return 1;
  }
  if (failed) {
    std::fprintf(stderr, "radiosity: %zu of %zu runs failed (their status is in results.csv)\n", failed, total);
    return 1;
  }
  return 0;
}

int command(const std::vector<std::string>& args) {
  BenchOptions o;
  o.command = "radiosity bench";
  for (const std::string& a : args) o.command += " " + shellQuote(a);
  auto value = [&](size_t& i) -> const std::string& { return takeFlagValue(args, i); };
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--out") {
      o.outDir = value(i);
    } else if (a == "--device") {
      o.device = value(i);
    } else if (a == "--repeat") {
      const std::string& v = value(i);
      size_t used = 0;
      int n = 0;
      try {
        n = std::stoi(v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != v.size() || n < 1 || n > 1000)
        throw InputError("--repeat: expected an integer in [1, 1000], got '" + v + "'");
      o.repeat = n;
    } else if (a == "--replot") {
      o.replot = true;
    } else if (a == "--dry-run") {
      o.dryRun = true;
    } else if (a == "--no-calibration") {
      o.calibrate = false;
    } else if (a == "--quiet" || a == "-q") {
      o.quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      throw InputError("bench: unknown flag '" + a + "' (see radiosity bench --help)");
    } else if (o.experimentPath.empty()) {
      o.experimentPath = a;
    } else {
      throw InputError("bench: one experiment file expected, got a second: '" + a + "'");
    }
  }
  if (o.experimentPath.empty()) throw InputError("bench: expected an experiment file (see radiosity bench --help)");
  return runBench(o);
}

}  // namespace rad::bench
