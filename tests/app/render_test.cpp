// `radiosity render`: R of a saved bake is the bake's radiance.exr bit for bit; a corrupt or
// foreign render.bin is refused (exit 2) with a message naming it; and the techniques' lighting
// (docs/render.md) against closed forms on a square under one light, on the default device.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "app/render.h"
#include "app/run_radiosity.h"
#include "context.h"
#include "output/output.h"

namespace fs = std::filesystem;

namespace {

using apptest::readFile;
using apptest::runRadiosity;

// One small bake shared by the tests below (baked once per process).
const fs::path& bakedBox() {
  static fs::path out = [] {
    fs::path dir = apptest::freshDir("render_bake", true);
    std::ofstream(dir / "box.json") << apptest::kSmallLitBox;
    std::string log;
    EXPECT_EQ(runRadiosity("bake " + (dir / "box.json").string() + " --quiet --out " + (dir / "out").string(), &log), 0)
        << log;
    return dir / "out";
  }();
  return out;
}

TEST(Render, RadiosityReproducesTheBakesImageBitForBit) {
  const fs::path out = bakedBox();
  ASSERT_TRUE(fs::exists(out / "render.bin"));
  const fs::path dir = apptest::freshDir("render_r");
  std::string log;
  ASSERT_EQ(runRadiosity("render " + out.string() + " --technique R --quiet --out " + dir.string(), &log), 0) << log;
  const rad::ImageRGB baked = rad::readExr((out / "radiance.exr").string());
  const rad::ImageRGB again = rad::readExr((dir / "render.exr").string());
  ASSERT_EQ(again.width, baked.width);
  ASSERT_EQ(again.height, baked.height);
  EXPECT_TRUE(again.rgb == baked.rgb) << "R differs from the bake's radiance.exr";
  EXPECT_EQ(readFile(dir / "render.exr"), readFile(out / "radiance.exr"));
  EXPECT_TRUE(fs::exists(dir / "render.png"));
}

TEST(Render, CorruptForeignOrMissingSolutionsAreRefused) {
  const fs::path bad = apptest::freshDir("render_bad", true);
  std::string good = readFile(bakedBox() / "render.bin");
  good[good.size() - 3] ^= 0x40;
  std::ofstream(bad / "render.bin", std::ios::binary) << good;
  std::string log;
  EXPECT_EQ(runRadiosity("render " + bad.string() + " --quiet", &log), 2);
  EXPECT_NE(log.find((bad / "render.bin").string() + ": corrupt saved solution"), std::string::npos) << log;
  std::ofstream(bad / "render.bin", std::ios::binary) << "{\"camera\": {}}";
  EXPECT_EQ(runRadiosity("render " + bad.string() + " --quiet", &log), 2);
  EXPECT_NE(log.find("not a saved solution"), std::string::npos) << log;
  fs::remove(bad / "render.bin");
  EXPECT_EQ(runRadiosity("render " + bad.string() + " --quiet", &log), 2);
  EXPECT_NE(log.find("no saved solution"), std::string::npos) << log;
  EXPECT_EQ(runRadiosity("render " + bakedBox().string() + " --technique CSD", &log), 2);
  EXPECT_NE(log.find("--technique: expected one of C, CA, CAD, CAS, CADS, R, RS, got 'CSD'"), std::string::npos)
      << log;
}

// Every technique and variant draws something finite and non-negative from the bake's camera,
// and another camera (--set) changes the image size.
TEST(Render, EveryTechniqueRendersTheBake) {
  for (const char* t : {"C", "CA", "CAD", "CAS", "CADS", "RS"})
    for (const char* variant : {"--per-vertex", "--per-pixel"}) {
      const fs::path dir = apptest::freshDir(std::string("render_") + t);
      std::string log;
      ASSERT_EQ(runRadiosity("render " + bakedBox().string() + " --technique " + t + " " + variant +
                                 " --set camera.width=40 --quiet --out " + dir.string(),
                             &log),
                0)
          << log;
      const rad::ImageRGB img = rad::readExr((dir / "render.exr").string());
      EXPECT_EQ(img.width, 40);
      double sum = 0;
      for (float v : img.rgb) {
        ASSERT_TRUE(std::isfinite(v) && v >= 0) << t << variant;
        sum += v;
      }
      EXPECT_GT(sum, 0) << t << variant;
    }
}

// --camera FILE takes the file's "camera" (keys not given: the defaults), --size sets its size,
// and --exposure EV scales what render.png shows by 2^EV.
TEST(Render, CameraFileSizeAndExposure) {
  const fs::path dir = apptest::freshDir("render_camera", true);
  std::ofstream(dir / "view.json") << R"({"camera": {"position": [0.5, 0.6, -1.2], "look_at": [0.5, 0.3, 1],
                                          "width": 30, "height": 20}})";
  std::string log;
  ASSERT_EQ(runRadiosity("render " + bakedBox().string() + " --technique CAD --camera " + (dir / "view.json").string() +
                             " --quiet --out " + (dir / "a").string(),
                         &log),
            0)
      << log;
  rad::ImageRGB img = rad::readExr((dir / "a" / "render.exr").string());
  EXPECT_EQ(img.width, 30);
  EXPECT_EQ(img.height, 20);
  std::ofstream(dir / "bad.json") << R"({"camera": {"width": 0}})";
  EXPECT_EQ(runRadiosity("render " + bakedBox().string() + " --camera " + (dir / "bad.json").string(), &log), 2);
  EXPECT_NE(log.find((dir / "bad.json").string() + ": /camera/width: "), std::string::npos) << log;
  std::ofstream(dir / "none.json") << R"({"position": [0, 0, 0]})";
  EXPECT_EQ(runRadiosity("render " + bakedBox().string() + " --camera " + (dir / "none.json").string(), &log), 2);
  EXPECT_NE(log.find("expected an object with a \"camera\" key"), std::string::npos) << log;
  double mean[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    const fs::path out = dir / (k ? "bright" : "dark");
    ASSERT_EQ(runRadiosity("render " + bakedBox().string() + " --size 24x24 --exposure " + (k ? "2" : "-2") +
                               " --quiet --out " + out.string(),
                           &log),
              0)
        << log;
    int w = 0, h = 0;
    for (uint8_t v : rad::readPng((out / "render.png").string(), w, h)) mean[k] += v;
    EXPECT_EQ(w, 24);
  }
  EXPECT_GT(mean[1], 1.5 * mean[0]) << "4 EV apart";
}

// ---- Closed forms: a 2 x 2 square at z = 0 facing +z, reflectance 0.5, seen from (0, 0, 3) ----

rad::vk::Context& device() {
  static std::unique_ptr<rad::vk::Context> ctx = rad::vk::createContext("auto");
  return *ctx;
}

constexpr int kSize = 65;  // odd: the middle pixel's centre sees the square's centre

rad::RenderData square(double specular, double shininess) {
  rad::RenderData d;
  rad::Camera cam;
  cam.position = {0, 0, 3}, cam.look_at = {0, 0, 0}, cam.fov_y_deg = 60, cam.width = cam.height = kSize;
  d.camera = cam;
  d.diagonal = 2.83;
  d.vertices = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  d.normals.assign(4, glm::dvec3(0, 0, 1));
  d.radiance.assign(4, glm::dvec3(0.0));
  d.triangles = {0, 1, 2, 0, 2, 3};
  d.triangleMaterial = {0, 0};
  rad::Material m;
  m.reflectance = glm::dvec3(0.5), m.specular = glm::dvec3(specular), m.shininess = shininess;
  d.materials = {m};
  return d;
}

rad::ImageRGB draw(const rad::RenderData& d, uint32_t flags) {
  return rad::renderLitView(device(), rad::litView(d, flags), *d.camera, 1);
}

float middle(const rad::ImageRGB& img) { return img.rgb[(size_t(kSize / 2) * kSize + kSize / 2) * 3]; }

// A point light of power 4 pi (intensity 1 W/sr) 1 above the centre: E = 1 there and
// 1/3 x 1/sqrt(3) at the corners. Per pixel the middle shows 0.5 / pi x 1; per vertex the
// corners' value, the same over the square (the thesis's per-vertex artefact).
TEST(RenderLighting, PointLightDiffusePerPixelAndPerVertex) {
  rad::RenderData d = square(0, 0);
  rad::Light l;
  l.type = rad::LightType::Point, l.position = {0, 0, 1}, l.power = glm::dvec3(4 * M_PI);
  d.lights = {l};
  const uint32_t cad = RAD_SHADE_AMBIENT | RAD_SHADE_DIFFUSE;
  // 0.2 % covers the pixel's footprint (0.05 across at r = 1: cos^3 changes by 1e-3) and float.
  EXPECT_NEAR(middle(draw(d, cad | RAD_SHADE_PER_PIXEL)), 0.5 / M_PI, 0.002 * 0.5 / M_PI);
  const double corner = 0.5 / M_PI / (3 * std::sqrt(3.0));
  EXPECT_NEAR(middle(draw(d, cad)), corner, 1e-5 * corner);
}

// A directional light lights a flat square evenly: per pixel and per vertex agree everywhere
// (to float rounding), the value reflectance / pi x irradiance.
TEST(RenderLighting, EvenLightingIsTheSamePerPixelAndPerVertex) {
  rad::RenderData d = square(0, 0);
  rad::Light l;
  l.type = rad::LightType::Directional, l.direction = {0, 0, -1}, l.irradiance = glm::dvec3(2.0);
  d.lights = {l};
  d.ambient = glm::dvec3(0.25);
  const uint32_t cad = RAD_SHADE_AMBIENT | RAD_SHADE_DIFFUSE;
  const rad::ImageRGB pp = draw(d, cad | RAD_SHADE_PER_PIXEL), pv = draw(d, cad);
  ASSERT_EQ(pp.rgb.size(), pv.rgb.size());
  for (size_t i = 0; i < pp.rgb.size(); ++i) ASSERT_NEAR(pp.rgb[i], pv.rgb[i], 1e-6f) << i;
  EXPECT_NEAR(middle(pp), 0.5 * 0.25 + 0.5 / M_PI * 2.0, 1e-6);
}

// Normalized Phong at the mirror direction: specular x (n + 2) / (2 pi) x E; an emitter's
// centroid (a cosine lobe of power pi facing the square: E = 1 below it) as the light.
TEST(RenderLighting, PhongHighlightOfAnEmitterCentroid) {
  rad::RenderData d = square(0.5, 10);
  d.emitters = {{{0, 0, 1}, {0, 0, -1}, glm::dvec3(M_PI)}};
  // Per pixel, in the middle: the view and the mirror direction agree; over the pixel's
  // footprint (r.v)^10 falls by under 0.3 %.
  const float cas = middle(draw(d, RAD_SHADE_AMBIENT | RAD_SHADE_SPECULAR | RAD_SHADE_PER_PIXEL));
  EXPECT_NEAR(cas, 0.5 * 12 / (2 * M_PI), 0.003 * 0.5 * 12 / (2 * M_PI));
  const float cads = middle(draw(d, RAD_SHADE_AMBIENT | RAD_SHADE_DIFFUSE | RAD_SHADE_SPECULAR | RAD_SHADE_PER_PIXEL));
  EXPECT_NEAR(cads - cas, 0.5 / M_PI, 0.003);
  // The colour technique ignores light: the reflectance, exactly.
  EXPECT_EQ(middle(draw(d, RAD_SHADE_COLOUR)), 0.5f);
}

// A spot light straight above with a 20 degree cone lights the middle as a point light of its
// power would, and not the corners (55 degrees off its axis).
TEST(RenderLighting, SpotLightConeEndsItsLight) {
  rad::RenderData d = square(0, 0);
  rad::Light l;
  l.type = rad::LightType::Spot, l.position = {0, 0, 1}, l.direction = {0, 0, -1}, l.power = glm::dvec3(4 * M_PI);
  l.cone_angle_deg = 20, l.falloff_angle_deg = 5;
  d.lights = {l};
  const rad::ImageRGB img = draw(d, RAD_SHADE_AMBIENT | RAD_SHADE_DIFFUSE | RAD_SHADE_PER_PIXEL);
  EXPECT_NEAR(middle(img), 0.5 / M_PI, 0.002 * 0.5 / M_PI);
  // The square's corner (1, 1, 0) is at about pixel (kSize/2 + 18.8, kSize/2 - 18.8).
  const size_t corner = (size_t(kSize / 2 - 17) * kSize + kSize / 2 + 17) * 3;
  EXPECT_EQ(img.rgb[corner], 0.0f);
}

}  // namespace
