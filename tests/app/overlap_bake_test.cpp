// Rows in flight on the device (solve/rows_in_flight.h): a bake whose hemicube batches render on
// a worker thread while the solver shoots writes the same files, bit for bit, as one that makes
// each batch at once (RADIOSITY_OVERLAP=0), in the adaptive default and with a row budget so
// tight that rows are evicted and rendered again.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "app/run_radiosity.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using apptest::readFile;

json runJson(const fs::path& dir) { return json::parse(std::ifstream(dir / "run.json")); }

void expectSameBake(const json& scene, const std::string& name, bool expectEvictions) {
  apptest::TempDir tmp(name);
  const fs::path path = tmp.path / "scene.json";
  std::ofstream(path) << scene.dump();
  const fs::path on = tmp.path / "on", off = tmp.path / "off";
  std::string log;
  // On lavapipe the overlap is off by default (bake.cpp rowsOverlap): asked for here.
  ASSERT_EQ(apptest::runRadiosity("bake " + path.string() + " --quiet --out " + on.string(), &log, "RADIOSITY_OVERLAP=4 "), 0)
      << log;
  ASSERT_EQ(apptest::runRadiosity("bake " + path.string() + " --quiet --out " + off.string(), &log, "RADIOSITY_OVERLAP=0 "), 0)
      << log;
  for (const char* f : {"surfaces.csv", "radiance.exr", "preview.png", "baked.ply", "render.bin"}) {
    EXPECT_FALSE(readFile(on / f).empty()) << f;
    EXPECT_EQ(readFile(on / f), readFile(off / f)) << f << " differs with the overlap on";
  }
  const json a = runJson(on), b = runJson(off);
  EXPECT_EQ(a["settings"]["overlap"], 4);
  EXPECT_EQ(b["settings"]["overlap"], 0);
  for (const char* k : {"shots", "hemicubes", "row_evictions", "matrix_bytes", "matrix_peak_bytes"})
    EXPECT_EQ(a["result"][k], b["result"][k]) << k;
  if (expectEvictions) {
    EXPECT_GT(a["result"]["row_evictions"].get<uint64_t>(), 0u);
  }
  // Without overlap the solver waits for all of the making.
  EXPECT_NEAR(b["timings"]["rows_s"].get<double>(), b["timings"]["row_making_s"].get<double>(), 1e-3);
  EXPECT_GT(a["timings"]["row_making_s"].get<double>(), 0.0);
}

TEST(OverlapBake, OffByDefaultOnACpuDevice) {
  apptest::TempDir tmp("overlap_default");
  const fs::path path = tmp.path / "scene.json";
  std::ofstream(path) << apptest::kSmallLitBox;
  std::string log;
  ASSERT_EQ(apptest::runRadiosity("bake " + path.string() + " --device cpu --quiet --out " + (tmp.path / "o").string(), &log), 0)
      << log;
  EXPECT_EQ(runJson(tmp.path / "o")["settings"]["overlap"], 0) << "lavapipe's rasterizer fills the cores already";
}

TEST(OverlapBake, TheAdaptiveDefaultIsTheSameBitForBit) {
  expectSameBake(json::parse(apptest::kSmallLitBox), "overlap_adaptive", false);
}

TEST(OverlapBake, ATightRowBudgetEvictsTheSameRowsAndGivesTheSameFiles) {
  json scene = json::parse(apptest::kSmallLitBox);
  // 3,328 elements of 208 patches, whose rows take 1.6 MiB together: in 1.25 MiB a few hundred
  // are evicted and rendered again.
  scene["solver"]["patch_size"] = 0.125;
  scene["solver"]["element_size"] = 0.035;
  scene["solver"]["matrix_budget_mb"] = 1.25;
  scene["solver"]["refinement"] = "uniform";
  expectSameBake(scene, "overlap_tight", true);
}

}  // namespace
