// Debug views (`radiosity bake --debug-view NAME`): false-colour camera views of what the bake
// worked on, each written as debug_NAME.png (8-bit sRGB, the colours as they are, no tone map):
//   elements  the element grid: each element a colour of its own (hashed id), its edges dark
//   patches   the patch grid (the shooters), the same way
//   shots     each patch by how often it shot: dark grey never, then blue (once) to yellow (the
//             most), patch edges dark; debug_shots.csv lists patch,surface,shots (they sum to
//             run.json's result.shots)
//   leaks     each element by the form-factor weight the visibility audit (app/audit.h, its
//             default 64 shooters) finds mismatched at it other than between neighbours: grey
//             none, red to yellow over four decades up to the most
// Edges are drawn into the mesh: each cell is an inner polygon in its colour inside a ring
// whose outer half is black, so the camera view's own raster path (raster/camera_view.h, on
// an unshared-vertex mesh with per-vertex colours) draws them, hidden where the cell is.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/geometry.h"
#include "output/output.h"
#include "scene/scene.h"

namespace rad::vk {
struct Context;
}

namespace rad {

// The view names, in table order ("elements", "patches", "shots", "leaks").
std::vector<std::string> debugViewNames();
bool isDebugView(std::string_view name);
// The file a view writes: "debug_NAME.png".
std::string debugViewFile(std::string_view name);

struct DebugInputs {
  const Scene& scene;
  const Geometry& geo;  // the bake's grid (patches and elements), not the display mesh
  const vk::Context& ctx;
  const std::vector<uint32_t>& patchShots;   // per patch
  const std::vector<double>* elementLeaks;   // per element (the leaks view); null otherwise
};

// The camera's view of `name` (the scene must have a camera), linear colours in [0, 1].
ImageRGB renderDebugView(std::string_view name, const DebugInputs& in);
// To 8-bit sRGB as debug_NAME.png holds it.
std::vector<uint8_t> debugViewSrgb8(const ImageRGB& image);
// debug_shots.csv: patch,surface,shots.
std::string patchShotsCsv(const Scene& scene, const Geometry& geo, const std::vector<uint32_t>& patchShots);

}  // namespace rad
