#include "bake_report.h"

namespace rad {

nlohmann::json toJson(const BakeReport& r) {
  nlohmann::json run;
  run["radiosity_version"] = r.version;
  run["git_revision"] = r.gitRevision;
  run["scene"] = r.scenePath;
  run["settings"] = r.settings;
  run["device"] = {{"name", r.device.name},
                   {"type", r.device.type},
                   {"driver", r.device.driver},
                   {"driver_info", r.device.driverInfo},
                   {"index", r.device.index}};
  run["warnings"] = r.warnings;
  for (const auto& [n, e] : r.effects.entries()) run["effects"][n] = {{"simulated", e->simulated}, {"reason", e->reason}};
  if (r.lights.lights > 0)
    run["lights"] = {{"count", r.lights.lights}, {"shadow_rays", r.lights.rays}, {"power", r.lights.power},
                     {"received_power", r.lights.received}, {"seconds", r.lights.seconds}};
  const RefinementReport& rf = r.refinement;
  run["refinement"] = {{"mode", rf.mode}};
  if (rf.mode == "adaptive") {
    nlohmann::json surfaces = nlohmann::json::object();
    for (const auto& s : rf.surfaces)
      surfaces[s.name] = {{"elements", s.elements}, {"split_elements", s.splitElements}, {"display_cells", s.cells}};
    run["refinement"].update({{"emitter_patches", rf.emitterPatches}, {"partly_hidden_patches", rf.partlyHiddenPatches},
                              {"elements", rf.elements},
                              {"split_elements", rf.splitElements}, {"display_cells", rf.cells},
                              {"display_vertices", rf.displayVertices}, {"display_triangles", rf.displayTriangles},
                              {"direct_rays", rf.directRays}, {"evaluations", rf.evaluations},
                              {"indirect_smoothing", rf.indirectSmoothing}, {"surfaces", surfaces}});
  }
  const BakeCounts& c = r.counts;
  run["counts"] = {{"surfaces", c.surfaces}, {"patches", c.patches},   {"elements", c.elements},
                   {"triangles", c.triangles}, {"vertices", c.vertices}, {"batch", c.batch}};
  const BakeOutcome& o = r.result;
  run["result"] = {{"converged", o.converged},
                   {"stop_reason", toString(o.stopReason)},
                   {"shots", o.shots},
                   {"hemicubes", o.rows},
                   {"hemicubes_per_second", o.rowsPerSecond},
                   {"unshot_fraction", o.unshotFraction},
                   {"emitted_power", o.emittedPower},
                   {"matrix_bytes", o.matrixBytes},
                   {"matrix_peak_bytes", o.matrixPeakBytes},
                   {"row_evictions", o.rowEvictions},
                   {"source", o.source},
                   {"device_bytes", o.deviceBytes}};
  o.counters.forEach([&](const std::string& n, uint64_t v) { run["result"][n] = v; });

  const BakeTimings& t = r.timings;
  nlohmann::json timings;
  t.stages.forEach([&](const std::string& n, double s) { timings[n] = s; }, "_s");
  timings["rows_s"] = t.rows;
  timings["shooting_s"] = t.shooting;
  timings["total_s"] = t.total;
  t.source.forEach([&](const std::string& n, double s) { timings["stages"][n] = s; }, "_s");
  run["timings"] = timings;
  return run;
}

}  // namespace rad
