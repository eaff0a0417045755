// Checks a validated scene gets before it is baked: what scene.cpp's per-surface rules cannot
// see (surfaces against each other, the scene against float precision and memory).
//   - Warnings for degenerate geometry that bakes, but badly: sliver polygons, duplicate
//     polygons and coplanar overlapping ones. Each names the file and the JSON path. And a
//     camera that sees only back faces (outside a closed room): its images would show no light.
//   - Input errors for a scene the device cannot represent (coordinates beyond what float
//     vertices hold) and for a mesh that would not fit in memory, refused from the counts
//     before anything is allocated, saying how many elements it would have been.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace rad {

// Warnings, each "FILE: /surfaces/i: what", in a deterministic order. At most `limit` per kind;
// the rest are counted in one more line.
std::vector<std::string> sceneWarnings(const Scene& scene, size_t limit = 20);

// The largest emission a material may have, per channel (W/m^2): radiance is written as
// 32-bit floats (at most 3.4e38), and interreflection (up to 1/(1 - reflectance)) and power
// sums (emission x area) multiply it; 1e30 leaves eight orders of magnitude for those.
constexpr double kMaxEmission = 1e30;

// Throws InputError when a material's emission exceeds kMaxEmission, a coordinate is beyond
// what the device's float vertices hold (|x| > 1e30) or the scene is too small for float
// depth (diagonal < 1e-15).
void checkRepresentable(const Scene& scene);

// What the bake may use, for refusing a mesh before making it.
struct MemoryLimits {
  uint64_t hostBytes = 0;          // host memory available; 0: not known
  uint64_t deviceBytes = 0;        // the largest device-local heap; 0: not known
  uint64_t deviceBufferRange = 0;  // maxStorageBufferRange (one dense row must fit); 0: not known
};

// Per element, with headroom: host: the Element, its share of grid vertices and triangles,
// the solver's B / unshot / reflectance, the vertex upload, the output arrays (a bake of the
// Cornell box at 124k and 494k elements on lavapipe grew by 740 bytes per element, device
// buffers included); device: the vertex buffer and its staging copy (2 x 96), one dense
// fixed-point row entry (8) and its compact pair (8), at a batch of one shooter (the
// hemicube source shrinks its batch to fit the rest). Row cache and item buffers are bounded
// separately (matrix_budget_mb, the item budget).
constexpr uint64_t kHostBytesPerElement = 1024;
constexpr uint64_t kDeviceBytesPerElement = 208;
// Element ids are 32-bit and the mesher counts cells in int.
constexpr uint64_t kMaxElementIds = (uint64_t(1) << 31) - 1;

// The most elements the limits allow (every known limit, and kMaxElementIds).
uint64_t maxElements(const MemoryLimits& limits);

// How many elements buildGeometry would make (geometry.h's estimateElements summed), in double
// so that absurd sizes cannot overflow: infinity for an element size that underflows.
double estimateElementCount(const Scene& scene);

// Patches in a bake, in total (docs/scene-format.md): each shot picks the shooter among all
// of them, so a bake's time grows with patches x shots.
constexpr uint64_t kMaxPatches = 1'000'000;
// The patches one surface would make (as estimateElements, in double).
double estimatePatches(const Surface& surface, double patchSize);
// Throws InputError at /solver/patch_size (or /solver) when the patches would exceed
// kMaxPatches, with the count and the surface with the most. checkElementBudget calls it.
void checkPatchBudget(const Scene& scene);

// Throws InputError at /solver/element_size (or /solver when the size was derived) when
// `elements` exceeds maxElements(limits), saying how many elements it would have been and
// which limit it exceeds.
void checkElementBudget(const Scene& scene, double elements, const MemoryLimits& limits);

// The least a hemicube bake allocates on the device: one shooter's item and depth images (5
// faces of R x R, 4 bytes each) plus kDeviceBytesPerElement per element (the batch shrinks to
// fit everything else). Throws InputError at /solver/hemicube_resolution, with both parts and
// the heap, when they exceed `deviceHeapBytes` (0: not known, no check).
uint64_t minimumHemicubeDeviceBytes(uint32_t resolution, double elements);
void checkHemicubeMinimum(const Scene& scene, double elements, uint64_t deviceHeapBytes);

// MemAvailable from /proc/meminfo, else physical memory; 0 when neither is known.
uint64_t availableHostMemory();

}  // namespace rad
