#include "reference/image_compare.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <map>

#include "base/error.h"

namespace rad {

double nearestRankPercentile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  size_t rank = size_t(std::ceil(q * double(v.size())));
  rank = std::clamp<size_t>(rank, 1, v.size());
  return v[rank - 1];
}

namespace {

struct Accum {
  std::vector<double> absErr;
  double sum = 0.0, sum2 = 0.0, noise2 = 0.0;
  void add(double e, double relNoise) {
    absErr.push_back(std::abs(e));
    sum += e, sum2 += e * e, noise2 += relNoise * relNoise;
  }
  ErrorStats finish(bool haveNoise) {
    ErrorStats s;
    s.pixels = absErr.size();
    if (!s.pixels) return s;
    const double n = double(s.pixels);
    s.rms = std::sqrt(sum2 / n);
    s.meanSigned = sum / n;
    double a = 0.0;
    for (double x : absErr) a += x;
    s.meanAbs = a / n;
    s.p95 = nearestRankPercentile(absErr, 0.95);
    s.p99 = nearestRankPercentile(absErr, 0.99);
    s.max = absErr.back();
    if (haveNoise) {
      s.referenceNoiseRms = std::sqrt(noise2 / n);
      s.noiseCorrectedRms = std::sqrt(std::max(0.0, s.rms * s.rms - s.referenceNoiseRms * s.referenceNoiseRms));
    } else {
      s.noiseCorrectedRms = s.rms;
    }
    return s;
  }
};

nlohmann::json statsJson(const ErrorStats& s) {
  return {{"pixels", s.pixels},       {"rms", s.rms},       {"p95", s.p95},
          {"p99", s.p99},             {"max", s.max},       {"mean_signed", s.meanSigned},
          {"mean_abs", s.meanAbs},    {"reference_noise_rms", s.referenceNoiseRms},
          {"noise_corrected_rms", s.noiseCorrectedRms}};
}

}  // namespace

CompareResult compareImages(const ImageRGB& img, const ImageRGB& ref, const CompareInputs& in) {
  if (img.width != ref.width || img.height != ref.height)
    throw InputError("compare: the image is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                     ", the reference " + std::to_string(ref.width) + "x" + std::to_string(ref.height));
  const size_t n = size_t(ref.width) * ref.height;
  const SurfaceIdImage* ids = in.ids;
  if (ids && (ids->width != ref.width || ids->height != ref.height)) ids = nullptr;
  const bool haveNoise = in.refStdErrorY && in.refStdErrorY->size() == n;
  CompareResult r;
  r.width = ref.width, r.height = ref.height;
  r.floorFraction = in.floorFraction;
  auto isSurface = [&](size_t i, double yRef) { return ids ? ids->id[i] >= 0 : yRef > 0.0; };

  double sumY = 0.0;
  size_t count = 0;
  for (size_t i = 0; i < n; ++i) {
    const double y = luminanceRec709(&ref.rgb[3 * i]);
    if (isSurface(i, y)) sumY += y, ++count;
  }
  r.referenceMeanY = count ? sumY / double(count) : 0.0;
  r.floor = in.floorFraction * r.referenceMeanY;

  r.error.assign(n, std::numeric_limits<float>::quiet_NaN());
  Accum all, interior;
  std::map<std::string, size_t> index;  // surface group -> position in r.surfaces
  std::vector<double> sumImg, sumRef;
  for (size_t i = 0; i < n; ++i) {
    const double yr = luminanceRec709(&ref.rgb[3 * i]);
    if (!isSurface(i, yr) || !(yr > r.floor)) continue;
    const double yi = luminanceRec709(&img.rgb[3 * i]);
    const double e = (yi - yr) / yr;
    r.error[i] = float(e);
    const double relNoise = haveNoise ? (*in.refStdErrorY)[i] / yr : 0.0;
    all.add(e, relNoise);
    if (ids && ids->coverage[i] >= 1.0f) interior.add(e, relNoise);
    // Per-surface means over interior pixels only: a pixel on an edge mixes in its neighbour
    // (beside the lamp, 200 times brighter), and how much depends on each renderer's pixel
    // filter, not on the surface's light (the ceiling beside the Cornell lamp swung from -7.7%
    // at 512 x 512 to +5.9% at 128 x 128 with the same bake).
    if (ids && ids->coverage[i] >= 1.0f) {
      const int32_t id = ids->id[i];
      const std::string name = size_t(id) < in.surfaceNames.size() ? in.surfaceNames[id] : "surface " + std::to_string(id);
      auto [it, fresh] = index.try_emplace(name, r.surfaces.size());
      if (fresh) {
        r.surfaces.push_back({name, 0, 0.0, 0.0, 0.0});
        sumImg.push_back(0.0), sumRef.push_back(0.0);
      }
      ++r.surfaces[it->second].pixels;
      sumImg[it->second] += yi, sumRef[it->second] += yr;
    }
  }
  r.all = all.finish(haveNoise);
  r.interior = interior.finish(haveNoise);
  for (size_t k = 0; k < r.surfaces.size(); ++k) {
    SurfaceError& s = r.surfaces[k];
    s.meanImage = sumImg[k] / double(s.pixels);
    s.meanReference = sumRef[k] / double(s.pixels);
    s.relError = s.meanImage / s.meanReference - 1.0;
  }
  return r;
}

std::vector<uint8_t> errorPictureRgb8(const CompareResult& r, double scale) {
  std::vector<uint8_t> px(r.error.size() * 3, 0);
  for (size_t i = 0; i < r.error.size(); ++i) {
    const float e = r.error[i];
    if (std::isnan(e)) continue;
    const double t = std::min(1.0, std::abs(e) / scale);
    const uint8_t full = 255, fade = uint8_t(std::lround(255 * (1.0 - t)));
    px[3 * i] = e < 0 ? fade : full;
    px[3 * i + 1] = fade;
    px[3 * i + 2] = e < 0 ? full : fade;
  }
  return px;
}

nlohmann::json compareJson(const CompareResult& r) {
  nlohmann::json j = {{"width", r.width},
                      {"height", r.height},
                      {"luminance", "Rec. 709: 0.2126 R + 0.7152 G + 0.0722 B"},
                      {"floor_fraction", r.floorFraction},
                      {"floor", r.floor},
                      {"reference_mean_y", r.referenceMeanY},
                      {"all", statsJson(r.all)},
                      {"interior", statsJson(r.interior)}};
  nlohmann::json s = nlohmann::json::array();
  for (const SurfaceError& e : r.surfaces)
    s.push_back({{"name", e.name}, {"pixels", e.pixels}, {"mean_image", e.meanImage},
                 {"mean_reference", e.meanReference}, {"rel_error", e.relError}});
  j["surfaces"] = s;
  return j;
}

CompareInputs ReferenceDir::inputs(double floorFraction) const {
  CompareInputs in;
  if (hasIds) in.ids = &image.surfaces;
  if (hasNoise) in.refStdErrorY = &image.luminanceStdError;
  in.surfaceNames = surfaceNames;
  in.floorFraction = floorFraction;
  return in;
}

ReferenceDir loadReferenceDir(const std::string& dir) {
  namespace fs = std::filesystem;
  auto p = [&](const char* n) { return (fs::path(dir) / n).string(); };
  auto isFile = [](const std::string& f) { return fs::is_regular_file(f); };
  if (!isFile(p("radiance.exr")))
    throw InputError(dir + ": expected a reference directory (radiosity reference --out DIR) holding radiance.exr");
  ReferenceDir r;
  r.dir = dir;
  ReferenceImage& img = r.image;
  img.radiance = readExr(p("radiance.exr"));
  const size_t n = size_t(img.radiance.width) * img.radiance.height;
  bool sizesAgree = true;
  if (isFile(p("noise.exr"))) {
    img.stdError = readExr(p("noise.exr"));
    sizesAgree &= img.stdError.rgb.size() == 3 * n;
  }
  if (isFile(p("noise_y.exr"))) {
    const ImageRGB ny = readExr(p("noise_y.exr"));
    sizesAgree &= ny.rgb.size() == 3 * n;
    img.luminanceStdError.resize(ny.rgb.size() / 3);
    for (size_t i = 0; i < img.luminanceStdError.size(); ++i) img.luminanceStdError[i] = ny.rgb[3 * i];
    r.hasNoise = true;
  }
  if (isFile(p("surface_id.exr"))) {
    img.surfaces = surfaceIdsFromImage(readExr(p("surface_id.exr")));
    sizesAgree &= img.surfaces.id.size() == n;
    r.hasIds = true;
  }
  if (!sizesAgree) throw InputError(dir + ": the images differ in size");
  if (isFile(p("reference.json"))) {
    std::ifstream f(p("reference.json"));
    std::stringstream ss;
    ss << f.rdbuf();
    r.meta = nlohmann::ordered_json::parse(ss.str(), nullptr, false);
    if (!f || r.meta.is_discarded() || !r.meta.is_object()) throw InputError(p("reference.json") + ": not a reference.json");
    if (r.meta.contains("surfaces") && r.meta["surfaces"].is_array())
      for (const auto& s : r.meta["surfaces"]) r.surfaceNames.push_back(s.is_string() ? s.get<std::string>() : "?");
    img.spp = r.meta.value("spp", 0);
    img.seconds = r.meta.value("seconds", 0.0);
    img.rays = r.meta.value("rays", uint64_t(0));
  }
  return r;
}

}  // namespace rad
