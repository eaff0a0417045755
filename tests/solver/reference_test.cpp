// The reference path tracer (solver/reference/) against closed forms, and the image comparison
// on synthetic images with known statistics. Each case runs in about a second on two cores.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <fstream>
#include <sstream>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "reference/image_compare.h"
#include "reference/path_tracer.h"
#include "scene/scene.h"

#include "test_support.h"

using namespace rad;
using glm::dvec3;

namespace {

using testing_support::scenePath;

std::string readText(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

nlohmann::json cameraJson(dvec3 pos, dvec3 at, dvec3 up, double fov, int w, int h) {
  return {{"position", {pos.x, pos.y, pos.z}}, {"look_at", {at.x, at.y, at.z}}, {"up", {up.x, up.y, up.z}},
          {"fov_y_deg", fov},                  {"width", w},                     {"height", h}};
}

// Every pixel and channel within k standard errors of `expected` (plus a tiny absolute slack for
// zero-variance pixels), and the image mean within meanTol of it: the noise estimate may not
// hide a bias.
void expectAll(const ReferenceImage& img, const dvec3& expected, double k, double meanTol) {
  dvec3 mean(0.0);
  size_t bad = 0, n = size_t(img.radiance.width) * img.radiance.height;
  for (size_t p = 0; p < n; ++p)
    for (int c = 0; c < 3; ++c) {
      const double L = img.radiance.rgb[3 * p + c], se = img.stdError.rgb[3 * p + c];
      mean[c] += L / double(n);
      if (std::abs(L - expected[c]) > k * se + 1e-6 * expected[c] && bad++ < 5)
        ADD_FAILURE() << "pixel " << p << " channel " << c << ": L " << L << ", expected " << expected[c] << " +- "
                      << k << " x " << se;
    }
  EXPECT_EQ(bad, 0u);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], expected[c], meanTol * expected[c]) << "channel " << c;
}

// Furnace: a closed box whose every surface emits E and reflects rho has B = E / (1 - rho)
// everywhere, so every pixel of a camera inside sees L = B / pi, per channel. Tolerance: 5
// standard errors per pixel, the image mean within 1%. A path's value is skewed (its length
// is random) and the standard error is estimated from the same samples, so it takes a few
// hundred samples before the k-sigma test means what it says (at 64, 6-sigma outliers occur).
TEST(ReferencePathTracer, FurnaceEveryPixelWithinItsNoise) {
  const dvec3 rho(0.2, 0.5, 0.8);
  Scene scene = loadScene(scenePath("closed_box.json"),
                          {{"materials.glow.reflectance", {rho.x, rho.y, rho.z}},
                           {"camera", cameraJson({0.5, 0.4, 0.1}, {0.6, 0.5, 1.0}, {0, 1, 0}, 100.0, 12, 12)}});
  ReferenceOptions o;
  o.spp = 512;
  ReferenceImage img = renderReference(scene, o);
  expectAll(img, dvec3(1.0) / (dvec3(1.0) - rho) / M_PI, 5.0, 0.01);
  EXPECT_EQ(img.litPixels, 12u * 12u);
  EXPECT_GT(img.meanRelativeStdError, 0.0);
  for (int32_t id : img.surfaces.id) EXPECT_GE(id, 0);
}

// The same furnace with a two-sided plate across the box: both of its sides emit and reflect,
// so the answer does not change; a one-sided plate would darken the box (its back is black).
TEST(ReferencePathTracer, FurnaceWithTwoSidedPlate) {
  nlohmann::json j = nlohmann::json::parse(readText(scenePath("closed_box.json")));
  j["surfaces"].push_back({{"name", "plate"},
                           {"material", "glow"},
                           {"two_sided", true},
                           {"polygon", {{0.2, 0.3, 0.5}, {0.8, 0.3, 0.5}, {0.8, 0.7, 0.5}, {0.2, 0.7, 0.5}}}});
  j["camera"] = cameraJson({0.5, 0.5, 0.05}, {0.5, 0.5, 1.0}, {0, 1, 0}, 90.0, 16, 16);
  Scene scene = parseScene(j.dump(), "plate.json");
  ReferenceOptions o;
  o.spp = 512;
  ReferenceImage img = renderReference(scene, o);
  expectAll(img, dvec3(2.0 / M_PI), 5.0, 0.01);
  // The centre pixel shows the plate's back (its counter-clockwise side faces +z, away).
  EXPECT_EQ(scene.surfaces[img.surfaces.id[8 * 16 + 8]].name, "plate");
}

// Point dA to polygon form factor (Lambert): F = (1/2pi) |sum_i n . (R_i x R_i+1)/|..| angle_i|.
double pointToPolygon(const dvec3& x, const dvec3& n, const std::vector<dvec3>& poly) {
  double sum = 0.0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const dvec3 a = glm::normalize(poly[i] - x), b = glm::normalize(poly[(i + 1) % poly.size()] - x);
    const dvec3 c = glm::cross(a, b);
    const double len = glm::length(c);
    if (len > 0) sum += glm::dot(n, c / len) * std::atan2(len, glm::dot(a, b));
  }
  return std::abs(sum) / (2 * M_PI);
}

// A small black emitter (E = 10, facing down, 0.5 x 0.5 at height 1) over a large floor of
// reflectance 0.5: the floor sees nothing else, so L = rho E F(x -> emitter) / pi exactly. Each
// pixel's expected value is the mean of that over a 6 x 6 grid of the pixel's footprint (the
// box filter), whose own error is far below the noise.
std::string emitterOverFloor(bool facingDown) {
  nlohmann::json j;
  j["materials"] = {{"floor", {{"reflectance", {0.5, 0.5, 0.5}}}},
                    {"light", {{"reflectance", {0, 0, 0}}, {"emission", {10, 10, 10}}}}};
  std::vector<std::vector<double>> light = {{-0.25, 1, -0.25}, {0.25, 1, -0.25}, {0.25, 1, 0.25}, {-0.25, 1, 0.25}};
  if (!facingDown) std::reverse(light.begin(), light.end());
  j["surfaces"] = {{{"name", "floor"}, {"material", "floor"},
                    {"polygon", {{-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}}}},
                   {{"name", "light"}, {"material", "light"}, {"polygon", light}}};
  j["camera"] = cameraJson({0.1, 0.9, 0.0}, {0.1, 0.0, 0.0}, {0, 0, 1}, 70.0, 16, 12);
  return j.dump();
}

TEST(ReferencePathTracer, SmallEmitterOverFloorMatchesPointToPolygon) {
  Scene scene = parseScene(emitterOverFloor(true), "floor.json");
  ReferenceOptions o;
  o.spp = 128;
  ReferenceImage img = renderReference(scene, o);
  const Camera& cam = *scene.camera;
  const dvec3 fwd = glm::normalize(cam.look_at - cam.position), right = glm::normalize(glm::cross(fwd, cam.up));
  const dvec3 down = -glm::cross(right, fwd);
  const double tanY = std::tan(cam.fov_y_deg * M_PI / 360), tanX = tanY * cam.width / cam.height;
  const std::vector<dvec3> light = {{-0.25, 1, -0.25}, {0.25, 1, -0.25}, {0.25, 1, 0.25}, {-0.25, 1, 0.25}};
  size_t bad = 0;
  double sumZ = 0.0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      double expected = 0.0;
      const int q = 6;
      for (int sy = 0; sy < q; ++sy)
        for (int sx = 0; sx < q; ++sx) {
          const double a = 2.0 * (x + (sx + 0.5) / q) / cam.width - 1, b = 2.0 * (y + (sy + 0.5) / q) / cam.height - 1;
          const dvec3 d = fwd + a * tanX * right + b * tanY * down;
          const dvec3 p = cam.position + d * (-cam.position.y / d.y);  // on the floor y = 0
          expected += 0.5 * 10.0 * pointToPolygon(p, {0, 1, 0}, light) / M_PI / (q * q);
        }
      const size_t i = size_t(y) * cam.width + x;
      const double L = img.radiance.rgb[3 * i], se = img.stdError.rgb[3 * i];
      sumZ += (L - expected) / se;
      if (std::abs(L - expected) > 5 * se && bad++ < 5)
        ADD_FAILURE() << "pixel (" << x << ", " << y << "): L " << L << ", expected " << expected << " +- 5 x " << se;
      EXPECT_LT(se, 0.05 * expected) << "pixel (" << x << ", " << y << ")";
      EXPECT_EQ(img.surfaces.id[i], 0);
    }
  EXPECT_EQ(bad, 0u);
  // No bias: the mean z-score of 192 pixels is within 0.5 of 0 (its own sigma is 0.07).
  EXPECT_NEAR(sumZ / (cam.width * cam.height), 0.0, 0.5);
}

// One-sided emitters: the same emitter facing up leaves the floor black.
TEST(ReferencePathTracer, EmitterFacingAwayLightsNothing) {
  Scene scene = parseScene(emitterOverFloor(false), "floor.json");
  ReferenceOptions o;
  o.spp = 8;
  ReferenceImage img = renderReference(scene, o);
  for (float v : img.radiance.rgb) EXPECT_EQ(v, 0.0f);
}

// The camera model and pixel footprint of the bake (raster/camera_view.cpp): eye at the origin
// looking along +z with up +y, fov 90 (tan = 1), 16 x 16: right is -x, down is -y, and pixel
// (c, r) spans NDC [2c/16 - 1, 2(c+1)/16 - 1] x [2r/16 - 1, ...]. An emitter covering world
// x in [-0.5, 0], y in [0, 0.5] at z = 1 fills exactly columns 8..11 and rows 4..7 with
// L = E / pi (and nothing else is lit: its neighbours are exactly 0).
TEST(ReferencePathTracer, CameraMatchesTheBakesPixelGrid) {
  nlohmann::json j;
  j["materials"] = {{"light", {{"reflectance", {0, 0, 0}}, {"emission", {3, 2, 1}}}}};
  j["surfaces"] = {{{"name", "light"},
                    {"material", "light"},
                    {"polygon", {{0, 0, 1}, {-0.5, 0, 1}, {-0.5, 0.5, 1}, {0, 0.5, 1}}}}};
  j["camera"] = cameraJson({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 90.0, 16, 16);
  Scene scene = parseScene(j.dump(), "grid.json");
  ReferenceOptions o;
  o.spp = 16;
  ReferenceImage img = renderReference(scene, o);
  for (int r = 0; r < 16; ++r)
    for (int c = 0; c < 16; ++c) {
      const bool inside = c >= 8 && c <= 11 && r >= 4 && r <= 7;
      const size_t i = size_t(r) * 16 + c;
      EXPECT_NEAR(img.radiance.rgb[3 * i], inside ? 3 / M_PI : 0.0, 1e-6) << "pixel (" << c << ", " << r << ")";
      EXPECT_NEAR(img.radiance.rgb[3 * i + 2], inside ? 1 / M_PI : 0.0, 1e-6) << "pixel (" << c << ", " << r << ")";
      EXPECT_EQ(img.surfaces.id[i], inside ? 0 : -1);
      EXPECT_EQ(img.surfaces.coverage[i], 1.0f);  // no edge crosses a pixel
    }
}

TEST(ReferencePathTracer, DeterministicForASeedWhateverTheThreads) {
  Scene scene = loadScene(scenePath("cornell_box.json"), {{"camera.width", 16}, {"camera.height", 16}});
  ReferenceOptions o;
  o.spp = 4;
  o.threads = 1;
  ReferenceImage a = renderReference(scene, o);
  o.threads = 3;
  ReferenceImage b = renderReference(scene, o);
  EXPECT_EQ(a.radiance.rgb, b.radiance.rgb);
  o.seed = 2;
  ReferenceImage c = renderReference(scene, o);
  EXPECT_NE(a.radiance.rgb, c.radiance.rgb);
}

// Pooling two references of different seeds: the mean of all samples, and a standard error as
// of one run of the summed spp (about 1/sqrt(2) of each part's, on average over the pixels).
TEST(ReferencePathTracer, MergeIsThePooledMean) {
  Scene scene = loadScene(scenePath("cornell_box.json"), {{"camera.width", 16}, {"camera.height", 16}});
  ReferenceOptions o;
  o.spp = 32;
  ReferenceImage a = renderReference(scene, o);
  o.seed = 2;
  ReferenceImage b = renderReference(scene, o);
  ReferenceImage m = mergeReferences({a, b});
  EXPECT_EQ(m.spp, 64);
  double ratio = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < a.radiance.rgb.size(); ++i) {
    EXPECT_NEAR(m.radiance.rgb[i], 0.5 * (a.radiance.rgb[i] + b.radiance.rgb[i]), 1e-5 * (1 + a.radiance.rgb[i]));
    if (a.stdError.rgb[i] > 0 && b.stdError.rgb[i] > 0)
      ratio += m.stdError.rgb[i] / std::sqrt(0.5 * (a.stdError.rgb[i] * a.stdError.rgb[i] + b.stdError.rgb[i] * b.stdError.rgb[i])), ++n;
  }
  EXPECT_NEAR(ratio / double(n), 1 / std::sqrt(2.0), 0.05);
  EXPECT_LT(m.meanRelativeStdError, a.meanRelativeStdError);
  ReferenceImage other = a;
  other.surfaces.id[0] = 5;
  EXPECT_THROW(mergeReferences({a, other}), InputError);
}

// Downsampling by 2: each pixel the mean of four, standard errors as independent (half of
// equal ones), the id most of the four show and the share of samples that saw it.
TEST(ReferencePathTracer, DownsampleAveragesPixels) {
  ReferenceImage r;
  r.spp = 10;
  r.radiance = {4, 2, std::vector<float>(24, 0.0f)};
  r.stdError = {4, 2, std::vector<float>(24, 0.1f)};
  r.luminanceStdError.assign(8, 0.2f);
  r.surfaces = {4, 2, {0, 0, 1, 1, 0, 2, 1, 1}, {1, 1, 1, 1, 1, 1, 1, 0.5f}};
  for (int i = 0; i < 8; ++i)
    for (int c = 0; c < 3; ++c) r.radiance.rgb[3 * i + c] = float(i);
  ReferenceImage d = downsampleReference(r, 2);
  ASSERT_EQ(d.radiance.width, 2);
  ASSERT_EQ(d.radiance.height, 1);
  EXPECT_EQ(d.spp, 40);
  EXPECT_FLOAT_EQ(d.radiance.rgb[0], (0 + 1 + 4 + 5) / 4.0f);
  EXPECT_FLOAT_EQ(d.radiance.rgb[3], (2 + 3 + 6 + 7) / 4.0f);
  EXPECT_FLOAT_EQ(d.stdError.rgb[0], 0.05f);
  EXPECT_FLOAT_EQ(d.luminanceStdError[1], 0.1f);
  EXPECT_EQ(d.surfaces.id[0], 0);
  EXPECT_FLOAT_EQ(d.surfaces.coverage[0], 0.75f);
  EXPECT_EQ(d.surfaces.id[1], 1);
  EXPECT_FLOAT_EQ(d.surfaces.coverage[1], 0.875f);
  EXPECT_THROW(downsampleReference(r, 3), InputError);
}

// Synthetic images with known statistics: 100 surface pixels of Y_ref = 1 (ids 0 and 1), the
// image off by e_k = +-k/1000 (k = 1..100, + for odd k), one background pixel and one below the
// floor that must not count. rms = sqrt(sum k^2 / 100) / 1000, p99 (nearest rank: the 99th
// smallest |e|) = 0.099, max 0.1, mean signed = (2500 - 2550) / 100 / 1000.
TEST(ImageCompare, KnownStatistics) {
  const int W = 102;
  ImageRGB ref, img;
  ref.width = img.width = W, ref.height = img.height = 1;
  ref.rgb.assign(3 * W, 1.0f);
  img.rgb.assign(3 * W, 1.0f);
  SurfaceIdImage ids;
  ids.width = W, ids.height = 1;
  ids.id.assign(W, 0);
  ids.coverage.assign(W, 1.0f);
  std::vector<float> noise(W, 0.0f);
  for (int k = 1; k <= 100; ++k) {
    const double e = (k % 2 ? 1.0 : -1.0) * k / 1000.0;
    for (int c = 0; c < 3; ++c) img.rgb[3 * (k - 1) + c] = float(1.0 + e);
    ids.id[k - 1] = k <= 50 ? 0 : 1;
    ids.coverage[k - 1] = k <= 50 ? 1.0f : 0.5f;
    noise[k - 1] = 0.01f;
  }
  ids.id[100] = -1;  // background, bright: not counted
  for (int c = 0; c < 3; ++c) ref.rgb[3 * 101 + c] = 0.001f, img.rgb[3 * 101 + c] = 1.0f;  // below the floor
  CompareInputs in;
  in.ids = &ids;
  in.refStdErrorY = &noise;
  in.surfaceNames = {"a", "b"};
  CompareResult r = compareImages(img, ref, in);
  EXPECT_EQ(r.all.pixels, 100u);
  double s2 = 0.0;
  for (int k = 1; k <= 100; ++k) s2 += k * k;
  EXPECT_NEAR(r.all.rms, std::sqrt(s2 / 100) / 1000, 1e-6);
  EXPECT_NEAR(r.all.p99, 0.099, 1e-6);
  EXPECT_NEAR(r.all.p95, 0.095, 1e-6);
  EXPECT_NEAR(r.all.max, 0.1, 1e-6);
  EXPECT_NEAR(r.all.meanSigned, -0.0005, 1e-7);
  EXPECT_NEAR(r.all.referenceNoiseRms, 0.01, 1e-6);
  EXPECT_NEAR(r.all.noiseCorrectedRms, std::sqrt(r.all.rms * r.all.rms - 1e-4), 1e-6);
  EXPECT_NEAR(r.floor, 0.01 * (100 + 0.001) / 101, 1e-6);  // surface pixels: 100 + the dark one
  EXPECT_EQ(r.interior.pixels, 50u);                        // k = 1..50
  EXPECT_NEAR(r.interior.max, 0.05, 1e-6);
  // Per-surface means count interior pixels only: every pixel of b is an edge pixel.
  ASSERT_EQ(r.surfaces.size(), 1u);
  EXPECT_EQ(r.surfaces[0].name, "a");
  EXPECT_EQ(r.surfaces[0].pixels, 50u);
  double sumA = 0.0;
  for (int k = 1; k <= 50; ++k) sumA += (k % 2 ? 1.0 : -1.0) * k / 1000.0;
  EXPECT_NEAR(r.surfaces[0].relError, sumA / 50, 1e-6);
  EXPECT_THROW(compareImages(img, ImageRGB{1, 1, {1, 1, 1}}, in), InputError);
}

TEST(ImageCompare, NearestRankPercentile) {
  std::vector<double> v = {5, 1, 4, 2, 3};
  EXPECT_EQ(nearestRankPercentile(v, 0.99), 5);
  EXPECT_EQ(nearestRankPercentile(v, 0.5), 3);
  EXPECT_EQ(nearestRankPercentile(v, 0.0), 1);
  std::vector<double> none;
  EXPECT_EQ(nearestRankPercentile(none, 0.99), 0);
}

}  // namespace
