// The reference: a brute-force Monte Carlo path tracer of a scene, on Embree, that shares
// nothing with the radiosity solver but the scene and its facets. It answers what the bake's
// camera image should be, pixel for pixel, with its own noise estimate, so that image error
// (not only surface means) can be measured.
//
// Physics, as DESIGN.md's conventions: Lambertian surfaces of the scene's reflectance; emission
// is radiant exitance E, emitted radiance E/pi, from the front only (counter-clockwise side)
// unless the surface is two-sided; a one-sided surface seen from behind is black and stops the
// path. Next-event estimation on the emitting triangles (chosen by power, uniform by area)
// combined with cosine-weighted BSDF sampling by the power heuristic; Russian roulette from
// ReferenceOptions::rouletteDepth. The scene's lights (point, spot, directional: Scene::lights)
// have no area, so no sampled direction meets them: at every diffuse hit each adds rho/pi times
// its irradiance there, with one shadow ray, by the bake's own formulas (unoccludedIrradiance
// and spotProfile of formfactor/light_irradiance.h: power per channel, I = power / 4pi, the
// spot's cone and smoothstep edge, a directional light's irradiance facing it); a camera ray
// never sees them. Pixels are box-filtered: each sample goes through a uniform random point of the
// pixel, with the bake's camera (raster/shaders/view.vert): right = normalize(cross(forward,
// up)), world up to the top of the image, fov_y_deg vertical, row 0 at the top.
//
// Samples are independent (no stratification), so the standard error of the mean is the
// sample standard deviation / sqrt(spp). Deterministic for a seed: each pixel has its own
// random stream, whatever the thread count.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "output/output.h"
#include "scene/scene.h"

namespace rad {

struct ReferenceOptions {
  int spp = 64;          // samples per pixel
  uint64_t seed = 1;
  unsigned threads = 0;  // 0: all hardware threads
  int maxDepth = 256;    // bounces; Russian roulette ends paths long before in any real scene
  int rouletteDepth = 3; // Russian roulette from this bounce on (0: the first)
  // Called now and then with the fraction of pixels done (from whichever thread).
  std::function<void(double)> progress;
};

// Which surface each pixel shows: id = scene surface index seen by the ray through the pixel
// centre (-1: background); coverage = fraction of the pixel's samples whose camera ray saw that
// same surface (1: the pixel lies inside one surface; below 1: on an edge).
struct SurfaceIdImage {
  int width = 0, height = 0;
  std::vector<int32_t> id;
  std::vector<float> coverage;
};

struct ReferenceImage {
  ImageRGB radiance;  // mean L per pixel, linear, the bake's convention (B/pi on a surface)
  ImageRGB stdError;  // standard error of the mean per pixel and channel
  std::vector<float> luminanceStdError;  // standard error of the mean of Y (Rec. 709) per pixel
  SurfaceIdImage surfaces;
  int spp = 0;
  double seconds = 0.0;
  uint64_t rays = 0;  // camera, extension and shadow rays
  // Over lit pixels (surface pixels with Y above 1% of the mean Y of surface pixels): the mean
  // of SE(Y) / Y.
  double meanRelativeStdError = 0.0;
  size_t litPixels = 0;
};

// Throws InputError when the scene has no camera or an empty camera; RuntimeError on Embree
// failure.
ReferenceImage renderReference(const Scene& scene, const ReferenceOptions& options);

// Several references of the same scene and camera with different seeds as one: the mean over
// all their samples and its standard error, exactly as if rendered at once (up to float
// rounding of the inputs). Throws InputError when sizes or surface ids differ.
ReferenceImage mergeReferences(const std::vector<ReferenceImage>& parts);
// A reference at 1/factor of the size: each pixel the mean of factor x factor pixels, which is
// the box filter over the larger pixel (with stratified samples); standard errors combine as
// independent. The id is the one most of the small pixels show (ties: the first in row order),
// its coverage the share of samples that saw it. Throws InputError unless factor divides both
// sizes.
ReferenceImage downsampleReference(const ReferenceImage& image, int factor);
// Recomputes meanRelativeStdError and litPixels from the images.
void noiseSummary(ReferenceImage& image);

// The surface-id image in a float EXR: R = id (exact for ids below 2^24; -1 background),
// G = coverage, B = 0 (docs: bench/reference/README.md).
ImageRGB surfaceIdsAsImage(const SurfaceIdImage& ids);
SurfaceIdImage surfaceIdsFromImage(const ImageRGB& image);

double luminanceRec709(const float* rgb);

}  // namespace rad
