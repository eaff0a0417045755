// `radiosity bake --debug-view ...`: each view writes its image; the elements view is dark
// exactly where element edges project into the image (and the patches view only where patch
// edges do); debug_shots.csv's counts sum to run.json's shots.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "output/output.h"

#include "app/run_radiosity.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using apptest::readFile;
using apptest::runRadiosity;

struct TempDir : apptest::TempDir {
  explicit TempDir(const std::string& name) : apptest::TempDir("debug_" + name) {}
};

// A unit floor (8 x 8 elements of 0.125, 4 x 4 patches) seen straight from above, its lamp off
// to the side, out of view. Camera: forward -y, up +z, so right = cross(forward, up) = -x.
constexpr int kSize = 256;
constexpr double kHeight = 3.0, kFovDeg = 30.0;
const std::string kScene = R"({
    "materials": {"white": {"reflectance": [0.5, 0.5, 0.5]},
                  "light": {"reflectance": [0, 0, 0], "emission": [5, 5, 5]}},
    "surfaces": [
      {"name": "floor", "material": "white", "polygon": [[0,0,0],[0,0,1],[1,0,1],[1,0,0]]},
      {"name": "lamp", "material": "light", "polygon": [[1.4,0.6,0.25],[1.8,0.6,0.25],[1.8,0.6,0.75],[1.4,0.6,0.75]]}],
    "camera": {"position": [0.5, 3, 0.5], "look_at": [0.5, 0, 0.5], "up": [0, 0, 1], "fov_y_deg": 30,
               "width": 256, "height": 256},
    "solver": {"hemicube_resolution": 32, "patch_size": 0.25, "element_size": 0.125}})";

// The pixel (column, row) a floor point (x, 0, z) projects to.
std::pair<double, double> project(double x, double z) {
  const double t = std::tan(kFovDeg * M_PI / 360.0);
  const double ndcX = -(x - 0.5) / (kHeight * t), ndcY = (z - 0.5) / (kHeight * t);
  return {(ndcX + 1.0) / 2.0 * kSize, (1.0 - ndcY) / 2.0 * kSize};
}

struct Image {
  std::vector<uint8_t> rgb;
  int w = 0, h = 0;
  double lum(int x, int y) const {
    const uint8_t* p = &rgb[3 * (size_t(y) * w + x)];
    return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
  }
  // The darkest pixel within 2 of (x, y) along the row.
  double darkestNear(double x, double y) const {
    double d = 1e9;
    for (int dx = -2; dx <= 2; ++dx) d = std::min(d, lum(int(x) + dx, int(y)));
    return d;
  }
};

Image load(const fs::path& p) {
  Image im;
  im.rgb = rad::readPng(p.string(), im.w, im.h);
  return im;
}

struct Baked {
  TempDir dir{"views"};
  fs::path out;
  Baked() {
    std::ofstream(dir.path / "scene.json") << kScene;
    out = dir.path / "out";
    std::string log;
    EXPECT_EQ(runRadiosity("bake " + (dir.path / "scene.json").string() + " --quiet --out " + out.string() +
                               " --debug-view elements,patches --debug-view shots --debug-view leaks",
                           &log),
              0)
        << log;
  }
};

Baked& baked() {
  static Baked b;
  return b;
}

TEST(DebugView, EachViewWritesAnImageOfTheCameraSize) {
  for (const char* v : {"elements", "patches", "shots", "leaks"}) {
    const Image im = load(baked().out / (std::string("debug_") + v + ".png"));
    EXPECT_EQ(im.w, kSize) << v;
    EXPECT_EQ(im.h, kSize) << v;
  }
}

// Dark within 2 px of every interior grid line of `step` across the floor (checked at the
// middle of each cell it bounds), bright at every cell centre; lines of a finer grid that are
// not of this one stay bright.
void expectEdgesAt(const Image& im, double step, double finer) {
  const int cells = int(std::lround(1.0 / finer));
  for (int k = 1; k < cells; ++k)
    for (int j = 0; j < cells; ++j) {
      const double x = k * finer, z = (j + 0.5) * finer;
      const auto [cx, cy] = project(x - 0.5 * finer, z);
      const double centre = im.lum(int(cx), int(cy));
      EXPECT_GT(centre, 40.0) << "cell centre at x " << x - 0.5 * finer << " z " << z;
      const auto [lx, ly] = project(x, z);
      const bool edge = std::abs(std::remainder(x, step)) < 1e-9;
      const double d = im.darkestNear(lx, ly);
      if (edge) EXPECT_LT(d, 0.25 * centre) << "no edge at x " << x << " z " << z;
      else EXPECT_GT(d, 0.6 * centre) << "an edge at x " << x << " z " << z << " that is no boundary";
    }
}

TEST(DebugView, ElementsViewIsDarkOnElementEdges) { expectEdgesAt(load(baked().out / "debug_elements.png"), 0.125, 0.125); }

TEST(DebugView, PatchesViewIsDarkOnPatchEdgesOnly) { expectEdgesAt(load(baked().out / "debug_patches.png"), 0.25, 0.125); }

TEST(DebugView, ShotCountsSumToRunJsonShots) {
  const auto rows = apptest::readCsv(baked().out / "debug_shots.csv");
  ASSERT_GT(rows.size(), 1u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"patch", "surface", "shots"}));
  const json run = json::parse(readFile(baked().out / "run.json"));
  long sum = 0;
  for (size_t r = 1; r < rows.size(); ++r) sum += std::stol(rows[r][2]);
  EXPECT_EQ(sum, run["result"]["shots"].get<long>());
  EXPECT_EQ(rows.size() - 1, run["counts"]["patches"].get<size_t>());
}

TEST(DebugView, UnknownViewAndNoCameraAreUsageErrors) {
  std::string log;
  EXPECT_EQ(runRadiosity("bake x.json --debug-view edges", &log), 2);
  EXPECT_NE(log.find("--debug-view: expected elements, patches, shots or leaks, got 'edges'"), std::string::npos) << log;
  TempDir dir("nocamera");
  json scene = json::parse(kScene);
  scene.erase("camera");
  std::ofstream(dir.path / "scene.json") << scene.dump();
  EXPECT_EQ(runRadiosity("bake " + (dir.path / "scene.json").string() + " --quiet --out " + (dir.path / "out").string() +
                             " --debug-view shots",
                         &log),
            2);
  EXPECT_NE(log.find("/camera: --debug-view needs a camera"), std::string::npos) << log;
}

}  // namespace
