// The visibility audit of the raster path (`radiosity audit`): for a sample of shooters,
// render their hemicubes, cast one Embree ray from the same eye through every pixel centre,
// and compare the element the item buffer names with the element the ray hits first (front
// faces only, as the item buffer). Mismatches are counted by pixel and by form-factor weight
// (the pixel's delta form factor, the hemisphere summing to 1), and sorted into kinds that
// point at their cause.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/scene.h"

namespace rad {

struct AuditOptions {
  std::string scenePath;
  std::vector<Override> overrides;
  std::string device = "auto";
  std::string outDir;  // empty: out/<scene file stem>
  int shooters = 64;   // spread evenly over the patches (all of them when there are fewer)
  int worst = 10;      // shooters listed in the summary
  bool progress = true;
  bool writeOutputs = true;
  // The pass mark: the audit fails when more than this fraction of the form-factor weight is
  // mismatched other than between neighbours (the kinds that move light where it does not
  // belong: other, raster_only, ray_only, near_plane). Negative: no pass mark.
  double failAbove = -1.0;
};

// Where raster and ray disagree:
//   neighbour    both name an element of the same surface (an edge between elements:
//                rounding decides which side a pixel centre falls on; harmless)
//   other        both name elements, of different surfaces (depth order, corners)
//   raster_only  the item buffer names an element where the ray sees nothing or a back face
//                (a leak: seen through a crack or past an occluder the raster lost)
//   ray_only     the ray sees an element's front where the item buffer has none (a hole)
//   near_plane   the ray's hit is nearer than the near plane (clipped by the raster)
enum class MismatchKind { Neighbour, Other, RasterOnly, RayOnly, NearPlane, Count };
const char* toString(MismatchKind k);

struct AuditShooter {
  uint32_t patch = 0;
  std::string surface;
  uint32_t hemicubes = 0;
  uint64_t pixels = 0, mismatchedPixels = 0;
  double mismatchedWeight = 0.0;  // fraction of this shooter's hemisphere (per hemicube, averaged)
  uint64_t kindPixels[size_t(MismatchKind::Count)] = {};
  double kindWeight[size_t(MismatchKind::Count)] = {};
};

struct AuditResult {
  nlohmann::json report;  // what audit.json holds
  std::string outDir;
  std::vector<std::string> files;
  double pixelMismatch = 0.0;   // mismatched pixels / pixels
  double weightMismatch = 0.0;  // mismatched form-factor weight / total weight
  double harmfulMismatch = 0.0;  // the same, less the neighbour kind
  bool passed = true;            // harmfulMismatch <= failAbove (always, without a pass mark)
  std::vector<AuditShooter> shooters;
  // Per element: the form-factor weight mismatched at it other than between neighbours (the
  // raster's element, or the ray's where the raster has none), summed over the hemicubes.
  std::vector<double> elementMismatch;
};

// Throws InputError (exit 2) or RuntimeError (exit 1).
AuditResult runAudit(const AuditOptions& options);

// The audit of a prepared scene (app/bake.h), on its device, writing nothing (the leaks debug
// view); options' scene, device and output fields are not used. `clock` started the prepare.
struct Prepared;
class StageClock;
AuditResult auditPrepared(const Prepared& prepared, const AuditOptions& options, const StageClock& clock);

}  // namespace rad
