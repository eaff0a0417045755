#include "watch.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unistd.h>

#include "base/clock.h"
#include "camera_view.h"
#include "context.h"
#include "mesh/geometry.h"

namespace rad {

ProgressPrinter::ProgressPrinter(bool enabled, std::string_view rows, double tolerance)
    : enabled_(enabled), tty_(isatty(fileno(stderr))), rows_(rows), tolerance_(tolerance) {}

void ProgressPrinter::operator()(const Progress& p) {
  if (!enabled_) return;
  if (!warnedSlow_ && p.rowsComputed > 0 && p.seconds / double(p.rowsComputed) > 1.0) {
    warnedSlow_ = true;
    std::fprintf(stderr, "%swarning: one of the %s takes %.1f s on this device; a lower --hemicube is faster\n",
                 tty_ ? "\r\033[K" : "", rows_.c_str(), p.seconds / double(p.rowsComputed));
  }
  const double t = now();
  if (!p.final && t - last_ < (tty_ ? 0.1 : 1.0)) return;
  last_ = t;
  samples_.push_back(p);
  const double rate = p.seconds > 0 ? double(p.rowsComputed) / p.seconds : 0.0;
  const double eta = remainingSeconds(samples_, tolerance_);
  char etaText[32] = "ETA ?";
  if (p.final) std::snprintf(etaText, sizeof etaText, "done");
  else if (eta >= 0.0) std::snprintf(etaText, sizeof etaText, "ETA %.1f s", eta);
  std::fprintf(stderr, "%ssolve: shot %lld  unshot %.3e (tolerance %.0e) %3.0f%%  %s  %s %llu (%.0f/s)  %.1f s%s",
               tty_ ? "\r\033[K" : "", (long long)p.shots, p.unshotFraction, tolerance_,
               logProgressPercent(p.unshotFraction, tolerance_), etaText, rows_.c_str(),
               (unsigned long long)p.rowsComputed, rate, p.seconds, tty_ && !p.final ? "" : "\n");
  std::fflush(stderr);
}

void addAmbient(const Scene& scene, const Geometry& geo, const glm::dvec3& ambient, std::vector<glm::dvec3>& B) {
  for (size_t i = 0; i < B.size(); ++i) B[i] += scene.materials[geo.elements[i].material].reflectance * ambient;
}

void printStage(bool enabled, const char* stage) {
  if (!enabled || !isatty(fileno(stderr))) return;
  std::fprintf(stderr, stage ? "\r\033[K%s ..." : "\r\033[K%s", stage ? stage : "");
  std::fflush(stderr);
}

std::string slowHemicubeWarning(int resolution, bool cpuDevice) {
  const double seconds = kCpuSecondsPerHemicubePixel * double(resolution) * double(resolution);
  if (!cpuDevice || seconds < 1.0) return "";
  char text[200];
  std::snprintf(text, sizeof text,
                "one hemicube of R = %d will take about %.0f s on this CPU device (%.2g s per million pixels); "
                "a lower --hemicube is faster",
                resolution, seconds, kCpuSecondsPerHemicubePixel * 1e6);
  return text;
}

Snapshots::Snapshots(const vk::Context& ctx, const Scene& scene, const Geometry& geo, OutputSet* outputs,
                     SnapshotOptions options)
    : ctx_(ctx), scene_(scene), geo_(geo), outputs_(outputs), o_(options), next_(now() + options.every) {}

void Snapshots::afterShot(const ProgressiveSolver& solver) {
  if (!(o_.every > 0.0) || !outputs_ || !scene_.camera || now() < next_) return;
  const double t0 = now();
  std::vector<glm::dvec3> shown = solver.radiosity();
  if (o_.ambient) addAmbient(scene_, geo_, solver.ambient(), shown);
  std::vector<glm::dvec3> vertexL = vertexAverage(geo_, shown);
  for (auto& v : vertexL) v /= M_PI;
  // One sample per pixel (the final view takes 2 x 2): a quarter of the pixels to draw.
  const ImageRGB image = renderCameraView(ctx_, geo_, vertexL, *scene_.camera, 1);
  if (o_.exr) outputs_->writeLive("radiance.exr", [&](AtomicFile& f) { writeExr(f, image); });
  outputs_->writeLive("preview.png", [&](AtomicFile& f) {
    writePng(f, image.width, image.height, toneMapSrgb8(image, chooseToneMap(image, o_.display)));
  });
  ++count_;
  const double t1 = now();
  seconds_ += t1 - t0;
  // At most a tenth of the solve goes to snapshots: a slow one spaces the next further out.
  next_ = t1 + std::max(o_.every, 9.0 * (t1 - t0));
}

}  // namespace rad
