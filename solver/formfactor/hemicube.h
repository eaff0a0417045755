// Hemicube geometry and delta form factors (Cohen & Greenberg 1985), shared by the device path
// (raster/, compute/) and the CPU reference. No Vulkan here: only frames, face projections and
// pixel weights.
//
// Layout of one hemicube: five R x R layers; layer 0 is the top face, layers 1-4 the sides,
// of which only the upper R/2 rows (above the horizon) are used. Item buffers hold an element
// id per pixel, or kNoElement.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "formfactor/hemicube_layout.h"  // FaceProjection, RAD_NO_ELEMENT: shared with GLSL

namespace rad {

constexpr uint32_t kNoElement = RAD_NO_ELEMENT;
constexpr int kHemicubeFaces = 5;
// Form factors accumulate as integers in units of 2^-40 of the hemisphere: integer addition is
// associative, so the device's atomics give the same sum in any order (bitwise-deterministic
// rows), and 2^40 leaves 24 bits of headroom in 64.
constexpr double kFixedPointOne = 1099511627776.0;  // 2^40

// Orthonormal frame of a hemicube: eye position, normal n, tangent t, b = n x t.
struct HemicubeFrame {
  glm::dvec3 eye{0.0}, n{0.0, 0.0, 1.0}, t{1.0, 0.0, 0.0}, b{0.0, 1.0, 0.0};
};

// A frame at `centre` pushed off along `normal` by `offset`, rotated by `angle` (radians)
// about the normal.
HemicubeFrame makeFrame(const glm::dvec3& centre, const glm::dvec3& normal, double offset, double angle);

// The five faces' projections (FaceProjection: formfactor/hemicube_layout.h).
std::array<FaceProjection, kHemicubeFaces> faceProjections(const HemicubeFrame& f, double nearPlane);

// Delta form factor of one pixel (row-major, row 0 first in the image) before normalisation.
double deltaFormFactorTop(int R, int col, int row);
double deltaFormFactorSide(int R, int col, int row);  // row < R/2; row 0 is nearest the zenith

// Fixed-point weights for every pixel: the top face's R*R entries, then one side's R*(R/2),
// normalised so that all five faces together sum to exactly 2^40 (the whole hemisphere = 1).
std::vector<uint64_t> fixedPointWeights(int R);

// Index of a pixel in the weight table, or -1 for a side pixel below the horizon.
inline int64_t weightIndex(int R, int face, int col, int row) {
  if (face == 0) return int64_t(row) * R + col;
  if (row >= R / 2) return -1;
  return int64_t(R) * R + int64_t(row) * R + col;
}

// CPU accumulation of one hemicube's item buffer (5 layers of R*R ids) into a dense row of
// form factors: the reference the device kernel is tested against, and the CPU path of the
// workload-split benchmark.
void accumulateItemBuffer(const uint32_t* items, int R, const std::vector<uint64_t>& weights,
                          std::vector<uint64_t>& denseRow);

}  // namespace rad
