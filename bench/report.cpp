#include "report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "base/error.h"
#include "output/gnuplot.h"
#include "output/output.h"

namespace rad::bench {
namespace {

namespace fs = std::filesystem;

std::string fmt(double v, const char* f = "%.9g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string csvCell(const OJson& v) {
  std::string s;
  if (v.is_null()) return "";
  if (v.is_string()) s = v.get<std::string>();
  else if (v.is_number_float()) s = fmt(v.get<double>());
  else s = v.dump();
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string display(const OJson& v) { return v.is_string() ? v.get<std::string>() : v.is_null() ? "" : v.dump(); }

std::string shortKey(const std::string& key) {  // "solver.hemicube_resolution" -> "hemicube_resolution"
  size_t dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string quote(const std::string& s) { return gnuplotQuote(s); }

bool isPowerOfTwo(double x) { return x >= 1 && x == std::floor(x) && (uint64_t(x) & (uint64_t(x) - 1)) == 0; }

struct PlotPoint {
  double x, y;
  std::string label;
};

}  // namespace

std::vector<Aggregate> aggregate(const OJson& results) {
  std::vector<Aggregate> out;
  std::map<size_t, size_t> index;
  for (const OJson& run : results["runs"]) {
    size_t p = run["point"].get<size_t>();
    if (!index.count(p)) {
      index[p] = out.size();
      out.push_back({p, run["values"], 0, {}});
    }
  }
  for (Aggregate& a : out) {
    std::map<std::string, std::vector<double>> samples;
    for (const OJson& run : results["runs"]) {
      if (run["point"].get<size_t>() != a.point || run["status"] != "ok") continue;
      ++a.runs;
      for (const std::string& m : metricNames())
        if (run.contains(m) && run[m].is_number()) samples[m].push_back(run[m].get<double>());
    }
    for (const std::string& m : metricNames())
      a.median[m] = samples[m].empty() ? std::nullopt : std::optional<double>(median(samples[m]));
  }
  return out;
}

std::string resultsCsv(const OJson& results) {
  std::vector<std::string> keys = results["sweep_keys"].get<std::vector<std::string>>();
  std::ostringstream s;
  s << "run,point,repeat";
  for (const std::string& k : keys) s << ',' << csvCell(k);
  s << ",status,converged,stop_reason";
  for (const std::string& m : metricNames()) s << ',' << m;
  s << ",error_note,device,driver,git_revision\n";
  for (const OJson& r : results["runs"]) {
    s << r["run"] << ',' << r["point"] << ',' << r["repeat"];
    for (const std::string& k : keys) s << ',' << (r["values"].contains(k) ? csvCell(r["values"][k]) : "");
    for (const char* f : {"status", "converged", "stop_reason"}) s << ',' << (r.contains(f) ? csvCell(r[f]) : "");
    for (const std::string& m : metricNames()) s << ',' << (r.contains(m) ? csvCell(r[m]) : "");
    for (const char* f : {"error_note", "device", "driver", "git_revision"})
      s << ',' << (r.contains(f) ? csvCell(r[f]) : "");
    s << '\n';
  }
  return s.str();
}

namespace {

std::string overridesText(const OJson& o) {
  std::string t;
  for (const auto& [k, v] : o.items()) t += (t.empty() ? "" : " ") + k + "=" + display(v);
  return t.empty() ? std::string("(none)") : t;
}

// The summary's list: experiment, base, reference, device, revision, command, runs.
void summaryHeader(std::ostringstream& s, const OJson& results) {
  s << "- experiment: `" << results["experiment"].get<std::string>() << "`, scene: `"
    << results["scene"].get<std::string>() << "`\n";
  s << "- base: `" << overridesText(results["base"]) << "`\n";
  const OJson& ref = results["reference"];
  if (ref["kind"] == "run") {
    s << "- reference: one run with `" << overridesText(ref["overrides"]) << "`";
    if (ref.contains("solve_s")) s << " (" << fmt(ref["solve_s"].get<double>(), "%.3g") << " s solve)";
    s << "\n";
  } else if (ref["kind"] == "analytic") {
    s << "- reference: analytic mean radiosity B per surface:";
    for (const auto& [name, B] : ref["values"].items())
      s << " " << name << " = [" << fmt(B[0].get<double>(), "%.6g") << ", " << fmt(B[1].get<double>(), "%.6g")
        << ", " << fmt(B[2].get<double>(), "%.6g") << "]";
    s << "\n";
  } else {
    s << "- reference: none (no error columns)\n";
  }
  if (results.contains("image_reference") && !results["image_reference"].get<std::string>().empty())
    s << "- image reference: `" << results["image_reference"].get<std::string>()
      << "` (image RMS: interior lit pixels, its noise taken out; p99: of |error|, interior)\n";
  s << "- device: " << results.value("device", "") << "; driver: " << results.value("driver", "") << "\n";
  s << "- git revision: " << results.value("git_revision", "") << "; date (UTC): "
    << results["date_utc"].get<std::string>() << "; host: " << results["host"].get<std::string>() << "\n";
  s << "- command: `" << results["command"].get<std::string>() << "`\n";
  size_t failed = 0;
  for (const OJson& r : results["runs"]) failed += r["status"] != "ok";
  s << "- runs: " << results["runs"].size() << " (repeat " << results["repeat"] << ", medians shown; every run is in "
    << "`results.csv`)" << (failed ? ", " + std::to_string(failed) + " failed" : "")
    << (results["complete"].get<bool>() ? "" : "; INCOMPLETE: interrupted") << "\n\n";
}

// The summary's table: one row per sweep point, its swept values and median metrics.
void summaryTable(std::ostringstream& s, const OJson& results) {
  std::vector<std::string> keys = results["sweep_keys"].get<std::vector<std::string>>();
  struct Col {
    const char* metric;
    const char* head;
    double scale;
    const char* f;
  };
  // f == nullptr: three significant digits, without an exponent below 10^6.
  std::vector<Col> cols = {{"solve_s", "solve s", 1, nullptr},
                      {"wall_s", "wall s", 1, nullptr},
                      {"process_cpu_s", "CPU s", 1, nullptr},
                      {"time_per_vertex_s", "µs/vertex", 1e6, nullptr},
                      {"hemicubes_per_s", "hemicubes/s", 1, nullptr},
                      {"triangles_drawn_fraction", "drawn", 1, "%.2f"},
                      {"gpu_cpu_ratio", "GPU/CPU", 1, nullptr},
                      {"shots", "shots", 1, "%.0f"},
                      {"error_max_surface", "error max surf.", 1, "%.2e"},
                      {"error_mean_surface", "error mean surf.", 1, "%.2e"},
                      {"error_rms", "error RMS", 1, "%.2e"},
                      {"matrix_peak_bytes", "matrix MiB", 1.0 / 1048576, nullptr},
                      {"peak_rss_bytes", "peak RSS MiB", 1.0 / 1048576, "%.0f"}};
  if (results.contains("image_reference") && !results["image_reference"].get<std::string>().empty())
    cols.insert(cols.begin() + 11, {{"image_rms", "image RMS %", 100, "%.2f"},
                                    {"image_p99", "image p99 %", 100, "%.1f"},
                                    {"image_worst_surface", "image worst surf. %", 100, "%.2f"}});
  auto cell = [](double v, const char* f) {
    if (f) return fmt(v, f);
    return std::abs(v) >= 1000 && std::abs(v) < 1e6 ? fmt(v, "%.0f") : fmt(v, "%.3g");
  };
  s << "|";
  for (const std::string& k : keys) s << " " << shortKey(k) << " |";
  for (const Col& c : cols) s << " " << c.head << " |";
  s << "\n|";
  for (size_t i = 0; i < keys.size() + cols.size(); ++i) s << (i < keys.size() ? "---|" : "--:|");
  s << "\n";
  for (const Aggregate& a : aggregate(results)) {
    s << "|";
    for (const std::string& k : keys) s << " " << (a.values.contains(k) ? display(a.values[k]) : "–") << " |";
    for (const Col& c : cols) {
      const auto& v = a.median.at(c.metric);
      s << " " << (a.runs == 0 ? "failed" : v ? cell(*v * c.scale, c.f) : "–") << " |";
    }
    s << "\n";
  }
}

}  // namespace

std::string summaryMarkdown(const Experiment& e, const OJson& results) {
  std::ostringstream s;
  s << "# Benchmark: " << e.name << "\n\n";
  if (!e.description.empty()) s << e.description << "\n\n";
  summaryHeader(s, results);
  summaryTable(s, results);
  if (!e.plots.empty()) {
    s << "\n## Plots\n\n";
    for (const PlotSpec& p : e.plots) s << "![" << p.title << "](" << p.file << ")\n\n";
  }
  return s.str();
}

namespace {

// One plot's points: a series per title, in order of first appearance.
struct PlotData {
  std::vector<std::string> categories;  // x positions of categorical (string) sweep values
  std::vector<std::string> titles;
  std::map<std::string, std::vector<PlotPoint>> series;
  std::vector<double> xs;
};

PlotData plotData(const PlotSpec& p, const std::vector<Aggregate>& points) {
  PlotData d;
  const bool xIsKey = !isMetric(p.x);
  // x positions of categorical (string) sweep values, in order of first appearance.
  if (xIsKey)
    for (const Aggregate& a : points)
      if (a.values.contains(p.x) && !a.values[p.x].is_number() &&
          std::find(d.categories.begin(), d.categories.end(), display(a.values[p.x])) == d.categories.end())
        d.categories.push_back(display(a.values[p.x]));
  for (const Aggregate& a : points) {
    double x, y;
    if (xIsKey) {
      if (!a.values.contains(p.x)) continue;
      const OJson& v = a.values[p.x];
      x = v.is_number() ? v.get<double>()
                        : double(std::find(d.categories.begin(), d.categories.end(), display(v)) - d.categories.begin());
    } else {
      if (!a.median.at(p.x)) continue;
      x = *a.median.at(p.x);
    }
    if (!a.median.at(p.y)) continue;
    y = *a.median.at(p.y);
    if ((p.logx && x <= 0) || (p.logy && y <= 0) || !std::isfinite(x) || !std::isfinite(y)) continue;
    std::string title;
    for (const std::string& k : p.series)
      title += (title.empty() ? "" : ", ") + shortKey(k) + "=" + (a.values.contains(k) ? display(a.values[k]) : "–");
    if (title.empty()) title = p.y;
    if (!d.series.count(title)) d.titles.push_back(title);
    std::string label;
    for (const std::string& k : p.label)
      if (a.values.contains(k)) label += (label.empty() ? "" : ", ") + display(a.values[k]);
    d.series[title].push_back({x, y, label});
    if (std::find(d.xs.begin(), d.xs.end(), x) == d.xs.end()) d.xs.push_back(x);
  }
  return d;
}

// The gnuplot script NAME.gp of plot p; `cairo`: use the pngcairo terminal.
std::string plotScript(const Experiment& e, const PlotSpec& p, PlotData& d, const std::string& name, bool cairo) {
  const bool xIsKey = !isMetric(p.x);
  std::ostringstream g;
  g << "# " << p.file << " from results.json of " << e.file << " (radiosity bench); redraw: gnuplot " << name
    << ".gp\n";
  g << "if (!exists(\"outfile\")) outfile = " << quote(p.file) << "\n";
  g << gnuplotTerminal(cairo, 800, 500);
  g << "set output outfile\nset title " << quote(p.title) << "\nset xlabel " << quote(p.xlabel)
    << "\nset ylabel " << quote(p.ylabel) << "\nset grid\nset key outside right top\n";
  bool base2 = p.logx && std::all_of(d.xs.begin(), d.xs.end(), isPowerOfTwo);
  if (p.logx) g << "set logscale x " << (base2 ? 2 : 10) << "\n";
  if (p.logy) g << "set logscale y 10\n";
  if (!d.categories.empty()) {
    g << "set xtics (";
    for (size_t i = 0; i < d.categories.size(); ++i) g << (i ? ", " : "") << quote(d.categories[i]) << " " << i;
    g << ")\nset xrange [-0.5:" << d.categories.size() - 0.5 << "]\n";
  } else if (xIsKey && d.xs.size() <= 12) {
    // A tic at each swept value, and a margin so that the first and last keep their labels.
    std::vector<double> sorted = d.xs;
    std::sort(sorted.begin(), sorted.end());
    g << "set xtics (";
    for (size_t i = 0; i < sorted.size(); ++i) g << (i ? ", " : "") << fmt(sorted[i]);
    g << ")\n";
    double lo = sorted.front(), hi = sorted.back(), pad = 0.05 * (hi - lo);
    if (p.logx) g << "set xrange [" << fmt(lo / 1.2) << ":" << fmt(hi * 1.2) << "]\n";
    else if (hi > lo) g << "set xrange [" << fmt(lo - pad) << ":" << fmt(hi + pad) << "]\n";
  }
  std::ostringstream plot;
  for (size_t i = 0; i < d.titles.size(); ++i) {
    std::vector<PlotPoint>& pts = d.series[d.titles[i]];
    // Along a sweep key, in order of x; along a metric, in sweep order (the curve then traces
    // the remaining swept setting, which the labels name).
    if (xIsKey) std::stable_sort(pts.begin(), pts.end(), [](auto& a, auto& b) { return a.x < b.x; });
    g << "$s" << i << " << EOD\n";
    for (const PlotPoint& q : pts) g << fmt(q.x) << " " << fmt(q.y) << " " << quote(q.label) << "\n";
    g << "EOD\n";
    plot << (i ? ", \\\n     " : "plot ") << "$s" << i << " using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc " << i + 1
         << (p.series.empty() ? std::string(" notitle") : " title " + quote(d.titles[i]));
    if (!p.label.empty())
      plot << ", \\\n     $s" << i << " using 1:2:3 with labels offset char 0.6,0.7 font \",9\" tc lt " << i + 1
           << " notitle";
  }
  g << plot.str() << "\n";
  return g.str();
}

}  // namespace

std::vector<std::string> drawPlots(const Experiment& e, const OJson& results, const std::string& outDir,
                                   std::vector<std::string>& warnings) {
  std::vector<std::string> drawn;
  if (e.plots.empty()) return drawn;
  const bool haveGnuplot = gnuplot().available, cairo = gnuplot().cairo;
  if (!haveGnuplot)
    warnings.push_back("gnuplot is not on the PATH: plots not drawn; their scripts are in " + outDir +
                       " (redraw there with `gnuplot NAME.gp`, or with `radiosity bench EXPERIMENT --replot --out " +
                       outDir + "` where gnuplot is installed)");
  std::vector<Aggregate> points = aggregate(results);
  for (const PlotSpec& p : e.plots) {
    PlotData d = plotData(p, points);
    if (d.series.empty()) {
      warnings.push_back(p.file + ": no point to draw (" + p.y + " is missing or, on a log axis, not positive)");
      continue;
    }
    std::string name = p.file.substr(0, p.file.size() - 4);
    std::string script = (fs::path(outDir) / (name + ".gp")).string();
    writeTextAtomic(script, plotScript(e, p, d, name, cairo || !haveGnuplot));
    if (!haveGnuplot) continue;
    AtomicFile png((fs::path(outDir) / p.file).string());
    if (!runGnuplot("load " + quote(script) + "\n", png)) {
      warnings.push_back(p.file + ": gnuplot failed on " + script);
      continue;
    }
    drawn.push_back(png.path());
  }
  return drawn;
}

}  // namespace rad::bench
