// Watching a bake: the live progress line on stderr, and snapshots of the solution written into
// the output directory while it converges (preview.png, radiance.exr), so an image viewer that
// reloads files shows the progressive solution as Cohen et al. 1988 showed it.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "output/output.h"
#include "output/output_set.h"
#include "solve/progressive.h"

namespace rad::vk {
struct Context;
}

namespace rad {

// Live convergence on stderr: redrawn in place on a terminal, one line a second otherwise. The
// line shows the stage, shots, unshot fraction against the tolerance, progress on a log scale,
// the time left at the measured rate, rows per second and the time.
class ProgressPrinter {
 public:
  // rows: what the source computes (methodInfo's rowName).
  ProgressPrinter(bool enabled, std::string_view rows, double tolerance);
  void operator()(const Progress& p);

 private:
  bool enabled_, tty_;
  std::string rows_;
  double tolerance_;
  double last_ = -1e30;
  bool warnedSlow_ = false;
  std::vector<Progress> samples_;  // one per line drawn, for the rate
};

// B + rho * ambient per element (Cohen et al. 1988): the light not yet shot, for images.
void addAmbient(const Scene& scene, const Geometry& geo, const glm::dvec3& ambient, std::vector<glm::dvec3>& B);

// A stage after the solve ("refine", "render", "write"), on a terminal: redraws the live line;
// null clears it.
void printStage(bool enabled, const char* stage);

// One hemicube of R on a CPU device takes about this long per R^2 pixel: the Cornell box's
// uniform solve on lavapipe, 2 idle cores, 3.9 s for 626 hemicubes at R = 128 (README). Fixed
// per-hemicube costs are in it, so it overestimates at large R: the warning comes early.
inline constexpr double kCpuSecondsPerHemicubePixel = 3.8e-7;
// A warning ("" when none) when one hemicube is expected to take seconds: R^2 on a CPU device.
std::string slowHemicubeWarning(int resolution, bool cpuDevice);

struct SnapshotOptions {
  double every = 0.0;  // seconds between snapshots; 0: none
  bool exr = false;    // radiance.exr too
  DisplayOptions display;
  bool ambient = false;  // add the ambient term, as the final images do with --ambient
};

// Writes snapshots of a running solve: the per-element vertex averages of the current B (the
// uniform display; the adaptive display is built at the end), drawn by the camera view and
// tone-mapped as preview.png is, at one sample per pixel, renamed complete into the live output
// directory (OutputSet::writeLive). The next is due `every` seconds after the previous one was
// written, or 9 times as long as it took if that is longer: at most a tenth of the solve.
class Snapshots {
 public:
  Snapshots(const vk::Context& ctx, const Scene& scene, const Geometry& geo, OutputSet* outputs,
            SnapshotOptions options);
  void afterShot(const ProgressiveSolver& solver);
  uint64_t count() const { return count_; }
  double seconds() const { return seconds_; }  // spent writing them

 private:
  const vk::Context& ctx_;
  const Scene& scene_;
  const Geometry& geo_;
  OutputSet* outputs_;
  SnapshotOptions o_;
  double next_;
  uint64_t count_ = 0;
  double seconds_ = 0.0;
};

}  // namespace rad
