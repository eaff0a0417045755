#include "metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/resource.h>

namespace rad::bench {

double processCpuSeconds() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0.0;
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

ReferenceData referenceFrom(const BakeResult& run) {
  return {Reference::Kind::Run, run.surfaces, run.elementB, run.elementArea};
}

ReferenceData referenceFrom(const Reference& r) {
  ReferenceData d;
  d.kind = r.kind;
  for (const auto& [name, B] : r.analytic) {
    SurfaceSummary s;
    s.name = name;
    for (int c = 0; c < 3; ++c) s.B[c] = B[c];
    d.surfaces.push_back(s);
  }
  return d;
}

void addImageErrors(OJson& rec, const BakeResult& run, const ReferenceDir* ref) {
  for (const char* k : {"image_rms", "image_p99", "image_rms_all", "image_worst_surface"}) rec[k] = nullptr;
  if (!ref) return;
  if (run.image.width == 0) {
    rec["image_note"] = "the run rendered no camera view";
    return;
  }
  const CompareResult c = compareImages(run.image, ref->image.radiance, ref->inputs());
  rec["image_rms"] = c.interior.noiseCorrectedRms;
  rec["image_p99"] = c.interior.p99;
  rec["image_rms_all"] = c.all.noiseCorrectedRms;
  double worst = 0.0;
  for (const SurfaceError& e : c.surfaces) worst = std::max(worst, std::abs(e.relError));
  rec["image_worst_surface"] = c.surfaces.empty() ? OJson(nullptr) : OJson(worst);
}

void addErrors(OJson& rec, const BakeResult& run, const ReferenceData& ref) {
  rec["error_max_surface"] = nullptr;
  rec["error_mean_surface"] = nullptr;
  rec["error_rms"] = nullptr;
  std::string note;
  if (ref.kind == Reference::Kind::None) {
    rec["error_note"] = "no reference in the experiment";
    return;
  }
  // Per surface: the largest relative error of its mean B over the channels whose reference is
  // not (numerically) zero; then the max and the mean over surfaces.
  double peak = 0.0;
  for (const SurfaceSummary& s : ref.surfaces)
    for (double b : s.B) peak = std::max(peak, b);
  double maxErr = 0.0, sumErr = 0.0;
  size_t counted = 0;
  for (const SurfaceSummary& r : ref.surfaces) {
    auto it = std::find_if(run.surfaces.begin(), run.surfaces.end(),
                           [&](const SurfaceSummary& s) { return s.name == r.name; });
    if (it == run.surfaces.end()) {
      note += "surface '" + r.name + "' is missing from the run; ";
      continue;
    }
    double e = -1.0;
    for (int c = 0; c < 3; ++c)
      if (r.B[c] > 1e-12 * peak) e = std::max(e, std::abs(it->B[c] - r.B[c]) / r.B[c]);
    if (e < 0) continue;  // black in every channel: no relative error
    maxErr = std::max(maxErr, e);
    sumErr += e;
    ++counted;
  }
  if (counted > 0) {
    rec["error_max_surface"] = maxErr;
    rec["error_mean_surface"] = sumErr / double(counted);
  }
  // Area-weighted RMS over elements, over the reference's area-weighted mean B; only where the
  // two runs cut the scene into the same elements.
  if (ref.kind == Reference::Kind::Analytic) {
    note += "error_rms needs a reference run: analytic values are per surface";
  } else if (ref.elementB.size() != run.elementB.size()) {
    note += "error_rms undefined: the reference has " + std::to_string(ref.elementB.size()) + " elements, this run " +
            std::to_string(run.elementB.size()) + " (different meshing)";
  } else {
    bool same = true;
    for (size_t i = 0; i < ref.elementArea.size() && same; ++i)
      same = std::abs(ref.elementArea[i] - run.elementArea[i]) <= 1e-6 * std::max(ref.elementArea[i], 1e-300);
    if (!same) {
      note += "error_rms undefined: the elements differ in area from the reference's (different meshing)";
    } else {
      double area = 0.0, sq = 0.0, mean = 0.0;
      for (size_t i = 0; i < run.elementB.size(); ++i) {
        double a = run.elementArea[i];
        area += a;
        for (int c = 0; c < 3; ++c) {
          double d = run.elementB[i][c] - ref.elementB[i][c];
          sq += a * d * d / 3.0;
          mean += a * ref.elementB[i][c] / 3.0;
        }
      }
      if (area > 0 && mean > 0) rec["error_rms"] = std::sqrt(sq / area) / (mean / area);
    }
  }
  if (note.size() >= 2 && note.ends_with("; ")) note.resize(note.size() - 2);
  rec["error_note"] = note;
}

double deviceSeconds(const BakeReport& report) {
  const auto& st = report.timings.source;
  return st[SourceStage::CullGpu] + st[SourceStage::RasterGpu] + st[SourceStage::AccumulateGpu] +
         st[SourceStage::CompactGpu] + st[SourceStage::ReadbackGpu];
}

OJson measure(const BakeResult& r, uint64_t peakRss, double processCpu) {
  const BakeReport& rep = r.report;
  const BakeTimings& t = rep.timings;
  const BakeOutcome& res = rep.result;
  OJson m;
  m["converged"] = r.converged;
  m["stop_reason"] = toString(res.stopReason);
  const double solve = t.stages[BakeStage::Solve];
  m["wall_s"] = t.total;
  m["solve_s"] = solve;
  m["process_cpu_s"] = processCpu;
  const double vertices = double(rep.counts.vertices);
  m["time_per_vertex_s"] = vertices > 0 ? OJson(solve / vertices) : OJson(nullptr);
  // Absent stages (a ray-cast run has no raster) are 0 here, as results.csv has always had them.
  for (SourceStage s : kStageColumns) m[std::string(name(s)) + "_s"] = t.source[s];
  m["shooting_s"] = t.shooting;
  m["rows_s"] = t.rows;
  // GPU: what the device's timestamps measured. CPU: the rest of the solve, everything the
  // host did while not waiting on the device (shooting, CPU accumulation, readback unpacking,
  // shooter selection, row averaging, ray casting).
  const double gpu = deviceSeconds(rep);
  const double cpu = std::max(0.0, solve - t.source[SourceStage::DeviceWait]);
  m["gpu_s"] = gpu;
  m["cpu_s"] = cpu;
  m["gpu_cpu_ratio"] = cpu > 0 ? OJson(gpu / cpu) : OJson(nullptr);
  m["hemicubes"] = res.rows;
  // Of the triangles every face would draw, the fraction the culled faces drew (1 unculled).
  const double unculled = double(res.counters[SourceCounter::TrianglesUnculled]);
  m["triangles_drawn_fraction"] =
      unculled > 0 ? OJson(double(res.counters[SourceCounter::TrianglesDrawn]) / unculled) : OJson(nullptr);
  // Triangles (skirts included) one face drew, on average; empty for the ray caster.
  const double faces = 5.0 * double(res.rows);
  m["triangles_per_face"] = unculled > 0 && faces > 0
                                ? OJson(double(res.counters[SourceCounter::TrianglesDrawn]) / faces)
                                : OJson(nullptr);
  m["hemicubes_per_s"] = res.rowsPerSecond;
  m["shots"] = res.shots;
  m["unshot_fraction"] = res.unshotFraction;
  m["patches"] = rep.counts.patches;
  m["elements"] = rep.counts.elements;
  m["vertices"] = rep.counts.vertices;
  m["triangles"] = rep.counts.triangles;
  m["matrix_bytes"] = res.matrixBytes;
  m["matrix_peak_bytes"] = res.matrixPeakBytes;
  m["row_evictions"] = res.rowEvictions;
  m["device_bytes"] = res.deviceBytes;
  m["peak_device_bytes"] = res.peakDeviceBytes;
  m["peak_rss_bytes"] = peakRss > 0 ? OJson(peakRss) : OJson(nullptr);
  m["device"] = rep.device.name;
  m["driver"] = rep.device.driver + " " + rep.device.driverInfo;
  m["git_revision"] = rep.gitRevision;
  OJson surfaces = OJson::array();
  for (const SurfaceSummary& s : r.surfaces)
    surfaces.push_back({{"name", s.name}, {"area", s.area}, {"B", {s.B[0], s.B[1], s.B[2]}}, {"elements", s.elements}});
  m["surfaces"] = surfaces;
  return m;
}

}  // namespace rad::bench
