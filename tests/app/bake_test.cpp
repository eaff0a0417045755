// The radiosity command end to end: the Cornell box on the default device, its output files,
// and the exit codes for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "app/bake_report.h"
#include "output/output.h"

#include "app/run_radiosity.h"

namespace fs = std::filesystem;

namespace {

std::string scenes() { return RADIOSITY_SCENES_DIR; }

int run(const std::string& args, std::string* err = nullptr) { return apptest::runRadiosity(args, err); }

using apptest::readCsv;

fs::path tempDir(const std::string& name) { return apptest::freshDir(name); }

}  // namespace

TEST(Bake, CornellBoxConvergesAndWritesEveryOutput) {
  fs::path out = tempDir("cornell");
  std::string log;
  ASSERT_EQ(run("bake " + scenes() + "/cornell_box.json --quiet --out " + out.string(), &log), 0) << log;
  for (const char* f : {"radiance.exr", "preview.png", "surfaces.csv", "convergence.csv", "run.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;

  nlohmann::json run = nlohmann::json::parse(std::ifstream(out / "run.json"));
  EXPECT_TRUE(run["result"]["converged"].get<bool>());
  EXPECT_LT(run["result"]["unshot_fraction"].get<double>(), 1e-3);
  EXPECT_GT(run["counts"]["elements"].get<int>(), 1000);
  EXPECT_FALSE(run["device"]["name"].get<std::string>().empty());

  // surfaces.csv: the header, one row per surface name, finite non-negative values.
  auto rows = readCsv(out / "surfaces.csv");
  ASSERT_GE(rows.size(), 2u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"surface", "area", "B_r", "B_g", "B_b", "elements"}));
  EXPECT_EQ(rows.size(), 1u + 8u) << "floor, ceiling, back, right, left walls, light, two blocks";
  for (size_t i = 1; i < rows.size(); ++i)
    for (size_t c = 1; c < 5; ++c) {
      double v = std::stod(rows[i][c]);
      EXPECT_TRUE(std::isfinite(v) && v >= 0) << rows[i][0] << " column " << c;
    }
  auto convergence = readCsv(out / "convergence.csv");
  EXPECT_EQ(convergence[0], (std::vector<std::string>{"shot", "seconds", "unshot_fraction"}));
  EXPECT_EQ(convergence.size() - 1, run["result"]["shots"].get<size_t>());
  for (size_t i = 1; i < convergence.size(); ++i) {
    double u = std::stod(convergence[i][2]);
    EXPECT_TRUE(std::isfinite(u) && u >= 0);
  }

  // The image: no NaN, infinite or negative pixel; the floor near the red (left) wall is redder
  // than near the green (right) wall: colour bleeding.
  rad::ImageRGB img = rad::readExr((out / "radiance.exr").string());
  ASSERT_EQ(img.width, 512);
  for (float v : img.rgb) ASSERT_TRUE(std::isfinite(v) && v >= 0.0f);
  auto redness = [&](double fx, double fy) {
    int x = int(fx * img.width), y = int(fy * img.height);
    double r = 0, g = 0;
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx) {
        const float* p = &img.rgb[(size_t(y + dy) * img.width + (x + dx)) * 3];
        r += p[0];
        g += p[1];
      }
    return r / g;
  };
  double nearRed = redness(0.12, 0.92), nearGreen = redness(0.88, 0.92);
  std::printf("floor red/green ratio: near the red wall %.3f, near the green wall %.3f\n", nearRed, nearGreen);
  EXPECT_GT(nearRed, nearGreen * 1.1);
  fs::remove_all(out);
}

TEST(Bake, BadInputExitsWithCode2AndNamesThePath) {
  fs::path dir = tempDir("bad");
  fs::create_directories(dir);
  std::ofstream(dir / "bad.json") << R"({"materials": {"white": {"reflectance": [0.5, 0.5, 0.5]}},
    "surfaces": [{"name": "floor", "material": "whte", "polygon": [[0,0,0],[1,0,0],[1,1,0]]}]})";
  std::string log;
  EXPECT_EQ(run("bake " + (dir / "bad.json").string() + " --out " + (dir / "out").string(), &log), 2);
  EXPECT_NE(log.find("/surfaces/0/material"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "out" / "run.json"));
  EXPECT_EQ(run("bake " + (dir / "missing.json").string(), &log), 2);
  EXPECT_EQ(run("bake --no-such-flag x.json", &log), 2);
  EXPECT_EQ(run("frobnicate", &log), 2);
  EXPECT_EQ(run("--help", &log), 0);
  EXPECT_NE(log.find("radiosity bake"), std::string::npos);
  EXPECT_EQ(run("bake --help", &log), 0);
  for (const char* flag : {"--device", "--out", "--hemicube", "--patch-size", "--element-size", "--tolerance",
                           "--max-shots", "--accumulate"})
    EXPECT_NE(log.find(flag), std::string::npos) << flag;
  fs::remove_all(dir);
}

TEST(Bake, EveryStageAndCounterASourceReportsIsOneTheReportKnows) {
  // The sources name their stages and counters by string (FormFactorSource::stageTimes,
  // counters); the report (solver/app/bake_report.h) knows them as enumerators, which bench
  // reads. A name a source reports that the enum lacks is still written to run.json, but a
  // reader of the enum would see 0 for it: so every method, on every accumulation path, must
  // report only known names.
  fs::path dir = tempDir("stages");
  const std::string squares = scenes() + "/parallel_squares.json";
  const char* variants[] = {"--set solver.form_factors=hemicube",
                            "--set solver.form_factors=hemicube --accumulate cpu",
                            "--set solver.form_factors=hemicube --set solver.hemicube_culling=false",
                            "--set solver.form_factors=raycast", "--set solver.form_factors=hybrid"};
  // What run.json's "result" holds besides the sources' counters (bake_report.cpp).
  const std::set<std::string> fixed = {"converged", "stop_reason", "shots", "hemicubes", "hemicubes_per_second",
                                       "unshot_fraction", "emitted_power", "matrix_bytes", "matrix_peak_bytes",
                                       "row_evictions", "source", "device_bytes", "peak_host_bytes",
                                       "peak_device_bytes"};
  for (const char* v : variants) {
    std::string log;
    // A coarse mesh and a few shots: the names, not the answer, are checked.
    ASSERT_EQ(run("bake " + squares + " --quiet --patch-size 0.25 --element-size 0.25 --max-shots 8 " + v +
                      " --out " + dir.string(),
                  &log),
              0)
        << v << "\n"
        << log;
    nlohmann::json run = nlohmann::json::parse(std::ifstream(dir / "run.json"));
    size_t stages = 0;
    const nlohmann::json reported = run["timings"].value("stages", nlohmann::json::object());
    for (const auto& [key, value] : reported.items()) {
      ASSERT_TRUE(key.ends_with("_s")) << key;
      EXPECT_TRUE(rad::parseKey<rad::SourceStage>(key.substr(0, key.size() - 2))) << v << ": stage " << key;
      ++stages;
    }
    EXPECT_GT(stages, 0u) << v;
    for (const auto& [key, value] : run["result"].items())
      if (!fixed.count(key)) EXPECT_TRUE(rad::parseKey<rad::SourceCounter>(key)) << v << ": counter " << key;
    for (rad::BakeStage s : rad::allKeys<rad::BakeStage>())
      EXPECT_TRUE(run["timings"].contains(std::string(rad::name(s)) + "_s")) << v << ": " << rad::name(s);
  }
  fs::remove_all(dir);
}

namespace {

// Issue 11: the adaptive display splits elements where a shadow's edge crosses them and leaves a
// wall with no shadow on it whole. Two floors side by side under a lamp high above; a square
// plate hangs over the first and shadows it. From run.json's per-surface refinement counts.
TEST(Bake, AdaptiveRefinementSplitsAtAShadowEdgeAndNotAcrossAnOpenFloor) {
  const fs::path dir = apptest::freshDir("adaptive_split", true);
  std::ofstream(dir / "scene.json") << R"({
    "materials": {"white": {"reflectance": [0.5, 0.5, 0.5]},
                  "lamp": {"reflectance": [0, 0, 0], "emission": [20, 20, 20]}},
    "surfaces": [
      {"name": "shadowed", "material": "white", "polygon": [[0,0,0],[0,0,1],[1,0,1],[1,0,0]]},
      {"name": "open", "material": "white", "polygon": [[3,0,0],[3,0,1],[4,0,1],[4,0,0]]},
      {"name": "plate", "material": "white", "polygon": [[0.3,0.3,0.3],[0.3,0.3,0.7],[0.7,0.3,0.7],[0.7,0.3,0.3]]},
      {"name": "plate_under", "material": "white", "polygon": [[0.3,0.3,0.3],[0.7,0.3,0.3],[0.7,0.3,0.7],[0.3,0.3,0.7]]},
      {"name": "lamp", "material": "lamp", "polygon": [[1.9,4,0.4],[2.1,4,0.4],[2.1,4,0.6],[1.9,4,0.6]]}],
    "solver": {"hemicube_resolution": 32, "patch_size": 0.25, "element_size": 0.0625}})";
  std::string log;
  ASSERT_EQ(apptest::runRadiosity("bake " + (dir / "scene.json").string() + " --quiet --out " + (dir / "out").string(), &log), 0)
      << log;
  const nlohmann::json run = nlohmann::json::parse(std::ifstream(dir / "out" / "run.json"));
  const nlohmann::json& surfaces = run["refinement"]["surfaces"];
  ASSERT_EQ(run["refinement"]["mode"], "adaptive");
  EXPECT_GT(surfaces["shadowed"]["split_elements"].get<int>(), 0) << surfaces.dump();
  EXPECT_GT(surfaces["shadowed"]["display_cells"].get<int>(), surfaces["shadowed"]["elements"].get<int>());
  EXPECT_EQ(surfaces["open"]["split_elements"].get<int>(), 0) << surfaces.dump();
  EXPECT_EQ(surfaces["open"]["display_cells"], surfaces["open"]["elements"]);
}

}  // namespace
