#include "bake_report.h"

namespace rad {

nlohmann::json toJson(const BakeReport& r) {
  nlohmann::json run;
  run["radiosity_version"] = r.version;
  run["git_revision"] = r.gitRevision;
  run["scene"] = r.scenePath;
  run["command_line"] = r.commandLine;
  run["start_time_utc"] = r.startTimeUtc;
  run["input_files"] = r.inputFiles;
  run["resumed_from"] = nullptr;
  if (const auto& s = r.resume)
    run["resumed_from"] = {{"state", s->state}, {"shots", s->shots}, {"unshot_fraction", s->unshotFraction},
                           {"stop_reason", toString(s->stopReason)}};
  run["settings"] = r.settings;
  run["device"] = {{"name", r.device.name},
                   {"type", r.device.type},
                   {"driver", r.device.driver},
                   {"driver_info", r.device.driverInfo},
                   {"index", r.device.index},
                   {"pipeline_cache", r.device.pipelineCache}};
  run["warnings"] = r.warnings;
  for (const auto& [n, e] : r.effects.entries()) run["effects"][n] = {{"simulated", e->simulated}, {"reason", e->reason}};
  if (r.lights.lights > 0)
    run["lights"] = {{"count", r.lights.lights}, {"shadow_rays", r.lights.rays}, {"power", r.lights.power},
                     {"received_power", r.lights.received}, {"seconds", r.lights.seconds},
                     {"method", r.lights.method}};
  if (r.lights.method == "raster") run["lights"].update({{"resolution", r.lights.resolution}, {"views", r.lights.views}});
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
    if (rf.contact)
      run["refinement"]["contact"] = {{"vertices", rf.contactVertices}, {"factors", rf.contactFactors},
                                      {"visibility_points", rf.contactVisibilityPoints}, {"seconds", rf.contactSeconds}};
  }
  const DisplayReport& d = r.display;
  run["display"] = {{"exposure_ev", d.ev},          {"fixed_exposure", d.fixedExposure},
                    {"view_transform", d.viewTransform}, {"exposure_scale", d.exposure},
                    {"white", d.white},             {"snapshot_every_s", d.snapshotEvery},
                    {"snapshots", d.snapshots},     {"snapshot_s", d.snapshotSeconds}};
  if (const auto& lm = r.lightmap) {
    nlohmann::json charts = nlohmann::json::array();
    for (const auto& c : lm->charts)
      charts.push_back({{"surface", c.surface}, {"x", c.x}, {"y", c.y}, {"width", c.width}, {"height", c.height}});
    run["lightmap"] = {{"width", lm->width}, {"height", lm->height}, {"texel", lm->texel}, {"gutter", lm->gutter},
                       {"charts", charts}};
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
                   {"device_bytes", o.deviceBytes},
                   {"peak_host_bytes", o.peakHostBytes},
                   {"peak_device_bytes", o.peakDeviceBytes}};
  o.counters.forEach([&](const std::string& n, uint64_t v) { run["result"][n] = v; });

  const BakeTimings& t = r.timings;
  nlohmann::json timings;
  t.stages.forEach([&](const std::string& n, double s) { timings[n] = s; }, "_s");
  timings["rows_s"] = t.rows;
  timings["row_making_s"] = t.rowMaking;
  timings["device_start_s"] = t.deviceStart;
  timings["shooting_s"] = t.shooting;
  timings["total_s"] = t.total;
  t.source.forEach([&](const std::string& n, double s) { timings["stages"][n] = s; }, "_s");
  run["timings"] = timings;
  return run;
}

}  // namespace rad
