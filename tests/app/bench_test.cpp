// `radiosity bench` end to end on a tiny experiment: two parallel unit squares one unit apart,
// the emitter black with E = 1, the receiver grey (rho = 0.5), so the receiver's mean radiosity
// is rho * F(receiver -> emitter) * E = 0.5 * 0.1998243 (the closed form for parallel squares;
// Howell's catalogue, C-11). Two hemicube resolutions, 8 and 32, on 0.1-wide patches: at R = 8
// the pixel aliasing dominates the error (0.7% measured), at R = 32 it is 5 times smaller, so
// "error falls as R grows" is a real check here, not luck in the noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "app/run_radiosity.h"

namespace fs = std::filesystem;

namespace {

int run(const std::string& args, std::string* log = nullptr) { return apptest::runRadiosity(args, log); }

// RFC 4180 rows: quoted cells may hold commas (the device name does).
std::vector<std::vector<std::string>> readCsv(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> cells(1);
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
      char c = line[i];
      if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') cells.back() += '"', ++i;
      else if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) cells.emplace_back();
      else cells.back() += c;
    }
    rows.push_back(cells);
  }
  return rows;
}

bool isPng(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  char sig[8] = {};
  f.read(sig, 8);
  return f && std::string(sig, 8) == std::string("\x89PNG\r\n\x1a\n", 8) && fs::file_size(p) > 1000;
}

fs::path tempDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("radiosity_bench_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

const char* kExperiment = R"({
  "description": "CI: error and time against the hemicube resolution, parallel squares",
  "scene": "SCENES/parallel_squares.json",
  "base": {"solver.patch_size": 0.1, "solver.element_size": 0.1, "solver.refinement": "uniform"},
  "sweep": {"solver.hemicube_resolution": [8, 32]},
  "reference": {"analytic": {"receiver": [0.09991215, 0.09991215, 0.09991215]}},
  "repeat": 1,
  "plots": [
    {"x": "solver.hemicube_resolution", "y": "error_max_surface", "logx": true, "logy": true, "file": "error.png"},
    {"x": "solve_s", "y": "error_max_surface", "label": "solver.hemicube_resolution"}
  ]
})";

std::string experimentText(const std::string& text) {
  std::string s = text;
  s.replace(s.find("SCENES"), 6, RADIOSITY_SCENES_DIR);
  return s;
}

}  // namespace

TEST(Bench, TinyExperimentEndToEnd) {
  fs::path dir = tempDir("tiny");
  std::ofstream(dir / "tiny.json") << experimentText(kExperiment);
  std::string log;
  ASSERT_EQ(run("bench " + (dir / "tiny.json").string() + " --out " + (dir / "out").string(), &log), 0) << log;
  // One progress line per run on stderr.
  EXPECT_NE(log.find("[1/2] hemicube_resolution=8"), std::string::npos) << log;
  EXPECT_NE(log.find("[2/2] hemicube_resolution=32"), std::string::npos) << log;
  // The device is opened once for the experiment, not per run (NVIDIA's driver refuses new
  // instances after ~30 in one process): one "device:" line, before the first run.
  size_t firstDevice = log.find("device: ");
  ASSERT_NE(firstDevice, std::string::npos) << log;
  EXPECT_EQ(log.find("device: ", firstDevice + 1), std::string::npos) << "device opened more than once:\n" << log;
  EXPECT_LT(firstDevice, log.find("[1/2]")) << log;

  auto rows = readCsv(dir / "out" / "results.csv");
  ASSERT_EQ(rows.size(), 1u + 2u) << "a header and one row per run";
  const auto& head = rows[0];
  ASSERT_GE(head.size(), 6u);
  EXPECT_EQ((std::vector<std::string>(head.begin(), head.begin() + 5)),
            (std::vector<std::string>{"run", "point", "repeat", "solver.hemicube_resolution", "status"}));
  auto col = [&](const std::string& name) {
    auto it = std::find(head.begin(), head.end(), name);
    EXPECT_NE(it, head.end()) << name;
    return size_t(it - head.begin());
  };
  for (const char* name : {"wall_s", "raster_gpu_s", "accumulate_gpu_s", "readback_cpu_s", "shooting_s",
                           "gpu_cpu_ratio", "hemicubes_per_s", "shots", "matrix_bytes", "peak_rss_bytes",
                           "error_rms", "device", "driver", "git_revision"})
    col(name);
  std::vector<double> error;
  for (size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), head.size()) << "row " << r;
    EXPECT_EQ(rows[r][col("status")], "ok");
    EXPECT_EQ(rows[r][col("solver.hemicube_resolution")], r == 1 ? "8" : "32");
    for (const char* positive : {"wall_s", "solve_s", "time_per_vertex_s", "hemicubes_per_s", "peak_rss_bytes"})
      EXPECT_GT(std::stod(rows[r][col(positive)]), 0.0) << positive;
    EXPECT_EQ(rows[r][col("hemicubes")], "200") << "100 emitter and 100 receiver patches, one hemicube each";
    EXPECT_FALSE(rows[r][col("device")].empty());
    EXPECT_EQ(rows[r][col("error_rms")], "") << "analytic values are per surface: no RMS over elements";
    double e = std::stod(rows[r][col("error_max_surface")]);
    EXPECT_TRUE(std::isfinite(e) && e >= 0.0);
    EXPECT_LT(e, 0.03) << "the hemicube's receiver B is within 3% of the closed form";
    error.push_back(e);
  }
  EXPECT_LT(error[1], error[0] / 2) << "error falls as R grows: R=8 " << error[0] << ", R=32 " << error[1];

  nlohmann::json results = nlohmann::json::parse(std::ifstream(dir / "out" / "results.json"));
  EXPECT_EQ(results["format"], "radiosity-bench");
  EXPECT_EQ(results["runs"].size(), 2u);
  EXPECT_EQ(results["reference"]["kind"], "analytic");
  EXPECT_FALSE(results["device"].get<std::string>().empty());
  std::ifstream summary(dir / "out" / "summary.md");
  std::stringstream md;
  md << summary.rdbuf();
  EXPECT_NE(md.str().find("| hemicube_resolution |"), std::string::npos) << md.str();

  ASSERT_EQ(std::system("gnuplot --version >/dev/null 2>&1"), 0) << "gnuplot (Debian gnuplot-nox) draws the plots";
  EXPECT_TRUE(isPng(dir / "out" / "error.png"));
  EXPECT_TRUE(isPng(dir / "out" / "error_max_surface_vs_solve_s.png"));
  EXPECT_TRUE(fs::exists(dir / "out" / "error.gp"));

  // --replot redraws from results.json without running anything.
  fs::remove(dir / "out" / "error.png");
  ASSERT_EQ(run("bench " + (dir / "tiny.json").string() + " --replot --quiet --out " + (dir / "out").string(), &log), 0)
      << log;
  EXPECT_TRUE(isPng(dir / "out" / "error.png"));

  // An experiment that names no plots gets the default ones: time and error against each swept key.
  std::string noPlots = experimentText(kExperiment);
  noPlots.erase(noPlots.find(",\n  \"plots\""), noPlots.rfind(']') + 1 - noPlots.find(",\n  \"plots\""));
  std::ofstream(dir / "tiny.json") << noPlots;
  ASSERT_EQ(run("bench " + (dir / "tiny.json").string() + " --replot --quiet --out " + (dir / "out").string(), &log), 0)
      << log << noPlots;
  EXPECT_TRUE(isPng(dir / "out" / "wall_s_vs_solver_hemicube_resolution.png")) << log;
  EXPECT_TRUE(isPng(dir / "out" / "error_max_surface_vs_solver_hemicube_resolution.png")) << log;
  fs::remove_all(dir);
}

TEST(Bench, BadExperimentExitsWithCode2AndNamesThePath) {
  fs::path dir = tempDir("bad");
  std::string text = experimentText(kExperiment);
  auto bad = [&](const std::string& from, const std::string& to, const std::string& path) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    std::ofstream(dir / "bad.json") << t;
    std::string log;
    EXPECT_EQ(run("bench " + (dir / "bad.json").string() + " --out " + (dir / "out").string(), &log), 2) << log;
    EXPECT_NE(log.find("bad.json: " + path + ": "), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir / "out" / "results.csv")) << "nothing runs before the file is valid";
  };
  bad("[8, 32]", "[8, 32, 3]", "/sweep/solver.hemicube_resolution/2");         // odd R, refused by the scene rules
  bad("\"solver.hemicube_resolution\": [8", "\"solver.hemicube_res\": [8", "/sweep/solver.hemicube_res/0");
  bad("\"repeat\": 1", "\"repat\": 1", "/repat");                               // unknown key
  bad("\"y\": \"error_max_surface\", \"logx\"", "\"y\": \"eror\", \"logx\"", "/plots/0/y");
  bad("\"receiver\":", "\"recever\":", "/reference/analytic/recever");
  bad("\"repeat\": 1,", "\"repeat\": 1,,", "line 7, column 15");  // bad JSON: line and column

  std::string log;
  EXPECT_EQ(run("bench " + (dir / "missing.json").string(), &log), 2);
  EXPECT_EQ(run("bench --no-such-flag x.json", &log), 2);
  EXPECT_EQ(run("bench --help", &log), 0);
  for (const char* flag : {"--out", "--device", "--repeat", "--quiet", "--replot"})
    EXPECT_NE(log.find(flag), std::string::npos) << flag;
  fs::remove_all(dir);
}

TEST(Bench, EveryShippedExperimentPassesADryRun) {
  // bench/experiments/*.json as shipped: each loads, every point's scene loads with its values,
  // and --dry-run --no-calibration lists the runs without opening a device or writing anything.
  const fs::path dir = fs::path(RADIOSITY_SCENES_DIR).parent_path() / "bench" / "experiments";
  size_t checked = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    fs::path out = tempDir("dry_" + entry.path().stem().string());
    fs::remove_all(out);
    std::string log;
    EXPECT_EQ(run("bench " + entry.path().string() + " --dry-run --no-calibration --out " + out.string(), &log), 0)
        << log;
    EXPECT_EQ(log.find("calibration"), std::string::npos) << log;
    EXPECT_NE(log.find(" points x "), std::string::npos) << log;
    EXPECT_NE(log.find("  1: "), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(out)) << "a dry run writes nothing";
    ++checked;
  }
  EXPECT_GE(checked, 9u) << "the shipped experiments are in " << dir;
}

TEST(Bench, ADryRunEstimatesTheTimeFromAShortCalibrationAndWritesNothing) {
  // Two points of 2 repeats; each is calibrated by one bake of at most 8 shots, and the
  // estimate counts the four runs and the warm-up.
  fs::path dir = tempDir("estimate");
  std::ofstream(dir / "e.json") << experimentText(R"({
    "scene": "SCENES/parallel_squares.json",
    "base": {"solver.patch_size": 0.25, "solver.element_size": 0.25},
    "sweep": {"solver.hemicube_resolution": [8, 16]},
    "repeat": 2})");
  std::string log;
  ASSERT_EQ(run("bench " + (dir / "e.json").string() + " --dry-run --out " + (dir / "out").string(), &log), 0) << log;
  EXPECT_NE(log.find("calibration on "), std::string::npos) << log;
  EXPECT_NE(log.find("  2: about "), std::string::npos) << log;
  const size_t at = log.find("estimated time: ");
  ASSERT_NE(at, std::string::npos) << log;
  const double estimate = std::stod(log.substr(at + 16));
  EXPECT_GT(estimate, 0.0) << log;
  EXPECT_NE(log.find("(4 runs and a warm-up run)"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "out")) << "a dry run writes nothing";
}

TEST(Bench, DevicePointsRunFirstThenHostOnlyPointsAfterOneWarmUp) {
  // A ray-cast point (host only) listed before a hemicube point, twice each: the hemicube's
  // repeats run first, after the one warm-up, then the ray caster's, so no device run follows
  // seconds of an idle GPU (whose clocks drop); only the four measured runs are recorded.
  fs::path dir = tempDir("order");
  std::ofstream(dir / "mixed.json") << experimentText(R"({
    "scene": "SCENES/parallel_squares.json",
    "base": {"solver.patch_size": 0.25, "solver.element_size": 0.25},
    "sweep": [{"solver.form_factors": ["raycast"], "solver.raycast.shadow_rays": [1]},
              {"solver.form_factors": ["hemicube"], "solver.hemicube_resolution": [8]}],
    "repeat": 2})");
  std::string log;
  ASSERT_EQ(run("bench " + (dir / "mixed.json").string() + " --out " + (dir / "out").string(), &log), 0) << log;
  size_t warmups = 0;
  for (size_t at = log.find("warm-up (not recorded)"); at != std::string::npos; at = log.find("warm-up (not", at + 1))
    ++warmups;
  EXPECT_EQ(warmups, 1u) << log;
  EXPECT_NE(log.find("warm-up (not recorded): form_factors=hemicube"), std::string::npos) << log;
  auto rows = readCsv(dir / "out" / "results.csv");
  ASSERT_EQ(rows.size(), 1u + 4u) << "a header and the four measured runs";
  const auto& head = rows[0];
  const size_t ff = size_t(std::find(head.begin(), head.end(), "solver.form_factors") - head.begin());
  ASSERT_LT(ff, head.size());
  EXPECT_EQ(rows[1][ff], "hemicube");
  EXPECT_EQ(rows[2][ff], "hemicube");
  EXPECT_EQ(rows[3][ff], "raycast");
  EXPECT_EQ(rows[4][ff], "raycast");
}

// image_reference: every run renders its camera view and measures image_* against a reference
// directory. The reference here is the Cornell bake's own radiance.exr at R = 128 (beside a
// path tracer's surface ids, so interior pixels are known, and without its noise files): the
// same settings must give exactly 0 (bakes are deterministic), R = 16 a visibly larger error;
// a reference of another size is refused at its JSON path before anything runs.
TEST(Bench, ImageErrorIsMeasuredAgainstAReferenceDirectory) {
  fs::path dir = tempDir("image");
  const std::string scene = std::string(RADIOSITY_SCENES_DIR) + "/cornell_box.json";
  const std::string set = " --set camera.width=32 --set camera.height=32 --set solver.patch_size=120"
                          " --set solver.element_size=60 --set solver.refinement=\"uniform\"";
  std::string log;
  ASSERT_EQ(run("reference " + scene + " --spp 4 --out " + (dir / "ref").string() + set, &log), 0) << log;
  ASSERT_EQ(run("bake " + scene + " --out " + (dir / "bake").string() + set, &log), 0) << log;
  fs::copy_file(dir / "bake" / "radiance.exr", dir / "ref" / "radiance.exr", fs::copy_options::overwrite_existing);
  fs::remove(dir / "ref" / "noise.exr");
  fs::remove(dir / "ref" / "noise_y.exr");
  std::ofstream(dir / "image.json") << R"({"scene": ")" << scene << R"(",
    "base": {"camera.width": 32, "camera.height": 32, "solver.patch_size": 120, "solver.element_size": 60,
             "solver.refinement": "uniform"},
    "sweep": {"solver.hemicube_resolution": [128, 16]}, "image_reference": "ref", "warmup": false})";
  ASSERT_EQ(run("bench " + (dir / "image.json").string() + " --quiet --out " + (dir / "out").string(), &log), 0) << log;
  nlohmann::json results = nlohmann::json::parse(std::ifstream(dir / "out" / "results.json"));
  ASSERT_EQ(results["runs"].size(), 2u);
  const nlohmann::json& same = results["runs"][0];
  const nlohmann::json& coarse = results["runs"][1];
  ASSERT_TRUE(same["image_rms"].is_number()) << same.dump();
  EXPECT_EQ(same["image_rms"].get<double>(), 0.0) << "the reference's own settings reproduce it exactly";
  EXPECT_EQ(same["image_p99"].get<double>(), 0.0);
  EXPECT_GT(coarse["image_rms"].get<double>(), 1e-3) << "R = 16 differs from R = 128 visibly";
  EXPECT_GE(coarse["image_p99"].get<double>(), coarse["image_rms"].get<double>() * 0.5);
  EXPECT_TRUE(coarse["image_worst_surface"].is_number());

  std::ofstream(dir / "wrong.json") << R"({"scene": ")" << scene << R"(", "base": {"camera.width": 16,
    "camera.height": 16}, "image_reference": "ref"})";
  EXPECT_EQ(run("bench " + (dir / "wrong.json").string() + " --out " + (dir / "out2").string(), &log), 2) << log;
  EXPECT_NE(log.find("/image_reference"), std::string::npos) << log;
  EXPECT_NE(log.find("32x32"), std::string::npos) << log;
  fs::remove_all(dir);
}

TEST(Bench, SceneIsASweepKeyWhoseFilesAreRelativeToTheExperiment) {
  // Two scenes beside the experiment, the second cut into 4 x the elements: each point bakes
  // its own file (the element counts in results.csv differ by that factor), and a scene that
  // does not exist is refused at its place in the sweep before anything runs.
  fs::path dir = tempDir("scenes");
  std::string fine = apptest::kSmallLitBox;
  fine.replace(fine.find("\"element_size\": 0.125"), 21, "\"element_size\": 0.0625");
  std::ofstream(dir / "coarse.json") << apptest::kSmallLitBox;
  std::ofstream(dir / "fine.json") << fine;
  auto experiment = [&](const std::string& second) {
    std::ofstream(dir / "e.json") << R"({"scene": "coarse.json", "warmup": false,
      "sweep": {"scene": ["coarse.json", ")" + second + R"("]}})";
  };
  experiment("fine.json");
  std::string log;
  ASSERT_EQ(run("bench " + (dir / "e.json").string() + " --quiet --out " + (dir / "out").string(), &log), 0) << log;
  auto rows = readCsv(dir / "out" / "results.csv");
  ASSERT_EQ(rows.size(), 3u) << log;
  auto col = [&](const std::string& name) {
    return size_t(std::find(rows[0].begin(), rows[0].end(), name) - rows[0].begin());
  };
  ASSERT_LT(col("scene"), rows[0].size());
  ASSERT_LT(col("elements"), rows[0].size());
  EXPECT_EQ(rows[1][col("scene")], "coarse.json");
  EXPECT_EQ(rows[2][col("scene")], "fine.json");
  EXPECT_EQ(std::stoll(rows[2][col("elements")]), 4 * std::stoll(rows[1][col("elements")]));

  experiment("missing.json");
  EXPECT_EQ(run("bench " + (dir / "e.json").string() + " --dry-run", &log), 2) << log;
  EXPECT_NE(log.find("e.json: /sweep/scene/1: "), std::string::npos) << log;
  fs::remove_all(dir);
}
