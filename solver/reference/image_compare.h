// Per-pixel image error against a reference (the path tracer's, path_tracer.h), on luminance
// Y = 0.2126 R + 0.7152 G + 0.0722 B (Rec. 709, linear).
//
// Definitions (bench and tests rely on them):
//   surface pixel: the reference's surface-id image says a surface (id >= 0); without an id
//     image, a pixel with reference Y > 0.
//   floor = floorFraction (default 0.01) x the mean reference Y over surface pixels.
//   lit pixel: a surface pixel whose reference Y is above the floor. Only lit pixels count.
//   relative error e = (Y_img - Y_ref) / Y_ref per lit pixel.
//   rms = sqrt(mean e^2); meanSigned = mean e; meanAbs = mean |e|; max = max |e|;
//   p95, p99 = nearest-rank percentiles of |e| (the ceil(q n)-th smallest).
//   interior: the same over lit pixels whose coverage is 1 (every reference sample of the
//     pixel saw the same surface: no geometric edge inside the pixel), so that edge pixels,
//     where point-sampled rasterization and box filtering differ most, can be told apart.
//   referenceNoiseRms = sqrt(mean (SE_ref / Y_ref)^2) over lit pixels, SE_ref the reference's
//     standard error of Y: the part of rms the reference's own noise explains; rms of the
//     image's true error is about sqrt(rms^2 - referenceNoiseRms^2) (noiseCorrectedRms).
//   per surface (grouped by name when names are given, else by id): over its lit interior pixels, the
//     mean Y of the image and of the reference, and relError = meanImage / meanReference - 1.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "output/output.h"
#include "reference/path_tracer.h"

namespace rad {

struct ErrorStats {
  size_t pixels = 0;
  double rms = 0.0, meanSigned = 0.0, meanAbs = 0.0, p95 = 0.0, p99 = 0.0, max = 0.0;
  double referenceNoiseRms = 0.0;  // 0 without a noise estimate
  double noiseCorrectedRms = 0.0;  // sqrt(max(0, rms^2 - referenceNoiseRms^2))
};

struct SurfaceError {
  std::string name;
  size_t pixels = 0;
  double meanImage = 0.0, meanReference = 0.0, relError = 0.0;
};

struct CompareResult {
  int width = 0, height = 0;
  double floorFraction = 0.01;
  double floor = 0.0;           // in Y
  double referenceMeanY = 0.0;  // over surface pixels
  ErrorStats all, interior;
  std::vector<SurfaceError> surfaces;  // empty without a surface-id image
  std::vector<float> error;            // e per pixel, NaN where the pixel is not lit
};

struct CompareInputs {
  const SurfaceIdImage* ids = nullptr;         // optional
  const std::vector<float>* refStdErrorY = nullptr;  // optional: SE of the reference's Y per pixel
  std::vector<std::string> surfaceNames;       // optional: name of surface id k
  double floorFraction = 0.01;
};

// Throws InputError when the sizes differ.
CompareResult compareImages(const ImageRGB& image, const ImageRGB& reference, const CompareInputs& in = {});

nlohmann::json compareJson(const CompareResult& r);

// A `radiosity reference` output directory, loaded: radiance.exr and, each when present,
// noise.exr, noise_y.exr, surface_id.exr and reference.json (its surface names and metadata).
// inputs() points into it, so it must outlive the comparison.
struct ReferenceDir {
  std::string dir;
  ReferenceImage image;  // radiance always; the others empty where their file is missing
  bool hasIds = false, hasNoise = false;
  std::vector<std::string> surfaceNames;
  nlohmann::ordered_json meta;  // reference.json; null when missing
  CompareInputs inputs(double floorFraction = 0.01) const;
};
// Throws InputError naming the directory when it holds no radiance.exr, or images of
// different sizes.
ReferenceDir loadReferenceDir(const std::string& dir);

// The relative error as a picture: blue where the image is darker than the reference, red where
// brighter, white at 0, fully saturated at |e| >= scale; pixels that do not count are black.
std::vector<uint8_t> errorPictureRgb8(const CompareResult& r, double scale = 0.2);

// Nearest-rank percentile (q in [0, 1]) of values, which it sorts; 0 for none.
double nearestRankPercentile(std::vector<double>& values, double q);

}  // namespace rad
