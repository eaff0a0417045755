// `radiosity render BAKE_DIR`: a saved solution (render.bin, solver/output/render_data.h) drawn
// again, from its camera or another, with one of the techniques of the seed thesis (C, CA, CAD,
// CAS, CADS, per vertex or per pixel) or the radiosity itself (R, RS). docs/render.md.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "camera_view.h"
#include "output/render_data.h"
#include "scene/scene.h"

namespace rad {

extern const char* const kRenderUsage;

struct RenderOptions {
  std::string bakeDir;
  std::string technique = "R";
  std::optional<bool> perPixel;  // unset: the technique's default
  std::string cameraFile;        // empty: the bake's camera
  std::vector<Override> overrides;  // "camera.KEY" = JSON
  std::optional<double> exposureEv;  // unset: chosen from the image, as preview.png
  std::string outDir;                // empty: BAKE_DIR/render
  std::string device = "auto";
  int supersample = 2;  // per axis, as the bake's radiance.exr
  int frames = 0;       // > 0: time this many frames after the image
  bool progress = true;
};

struct RenderResult {
  std::vector<std::string> files;  // written
  std::string deviceName;
  std::string technique;  // "CADS per-pixel"
  int width = 0, height = 0;
  double secondsPerFrame = 0.0;  // with frames > 0: wall clock
  double deviceSecondsPerFrame = -1.0;  // timestamps around the draw; -1: none
};

// Throws InputError (exit 2: a bad flag, a missing, corrupt or foreign render.bin) or
// RuntimeError (exit 1). Writes render.exr and render.png atomically.
RenderResult runRender(const RenderOptions& options);

// The saved solution as the lit pipeline draws it (flags: RAD_SHADE_*): each triangle's
// material per vertex, the lights and the emitters' centroids as local lights (docs/render.md).
LitView litView(const RenderData& data, uint32_t flags);

int renderCommand(const std::vector<std::string>& args);

}  // namespace rad
