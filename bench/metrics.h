// What one benchmark run records (bench/README.md defines every field): times per stage, the
// GPU/CPU split, throughput, memory, and error against a reference run or analytic values.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "bake.h"
#include "base/process_memory.h"
#include "experiment.h"
#include "reference/image_compare.h"

namespace rad::bench {

// resetPeakRss and peakRssBytes: base/process_memory.h.
// User + system CPU time of this process, all threads (the driver's too), in seconds. Unlike
// wall time it hardly changes when other programs share the cores.
double processCpuSeconds();

// The reference that errors are measured against.
struct ReferenceData {
  Reference::Kind kind = Reference::Kind::None;
  std::vector<SurfaceSummary> surfaces;  // Run: every surface; Analytic: the ones given
  std::vector<glm::dvec3> elementB;      // Run only
  std::vector<double> elementArea;
};

ReferenceData referenceFrom(const BakeResult& run);
ReferenceData referenceFrom(const Reference& analytic);

// error_max_surface, error_mean_surface, error_rms (null when not defined) and error_note.
void addErrors(OJson& record, const BakeResult& run, const ReferenceData& ref);

// image_rms (noise-corrected RMS of the relative luminance error over interior lit pixels),
// image_p99 (its 99th percentile), image_rms_all (noise-corrected, every lit pixel) and
// image_worst_surface (the largest |relative error| of a surface's mean over its interior
// pixels), against a `radiosity reference` image (reference/image_compare.h defines them); null,
// with image_note, when the run has no image or the experiment no image reference.
void addImageErrors(OJson& record, const BakeResult& run, const ReferenceDir* ref);

// The source stages results.csv has a column for (NAME_s), in its order.
inline constexpr SourceStage kStageColumns[] = {
    SourceStage::CullGpu,     SourceStage::RasterGpu,  SourceStage::AccumulateGpu, SourceStage::CompactGpu,
    SourceStage::ReadbackGpu, SourceStage::DeviceWait, SourceStage::ReadbackCpu,   SourceStage::AccumulateCpu};

// What the device's timestamps measured: cull, raster, accumulate, compact and readback.
double deviceSeconds(const BakeReport& report);

// Every metric of metricNames() except the errors, from the bake's report and what was
// measured around the run; plus converged, stop_reason, device, driver, git_revision and the
// surface means.
OJson measure(const BakeResult& run, uint64_t peakRss, double processCpu);

}  // namespace rad::bench
