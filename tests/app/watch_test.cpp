// Watching a bake (solver/app/watch.h): snapshots of preview.png written complete into the live
// output directory while the solve runs, convergence.png, the exposure and view transform.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "output/output.h"

#include "app/run_radiosity.h"

namespace fs = std::filesystem;
using apptest::readFile;
using nlohmann::json;

namespace {

std::string scenes() { return RADIOSITY_SCENES_DIR; }

int run(const std::string& args, std::string* log = nullptr, const std::string& env = "") {
  return apptest::runRadiosity(args, log, env);
}

json runJson(const fs::path& dir) { return json::parse(std::ifstream(dir / "run.json")); }

// The small lit box with the lamp's emission scaled.
std::string litBox(double emission) {
  std::string s = apptest::kSmallLitBox;
  const std::string e = "\"emission\": [5, 5, 5]";
  const std::string v = std::to_string(emission);
  s.replace(s.find(e), e.size(), "\"emission\": [" + v + ", " + v + ", " + v + "]");
  return s;
}

}  // namespace

TEST(Watch, SnapshotsAppearDuringTheBakeAndEveryReadDecodesFully) {
  // The Cornell box (uniform display, a 96 x 96 camera, R = 64) solves for seconds on lavapipe; a
  // snapshot every 0.3 s. A reader polls preview.png every few ms while the bake runs: every
  // read must decode as a complete PNG (snapshots are renamed in whole), and it must see the
  // picture change (at least two different snapshots) before the bake ends. The final outputs
  // must be bitwise those of a bake without snapshots.
  const fs::path dir = apptest::freshDir("watch_snap", true), out = dir / "out", plain = dir / "plain";
  const std::string args = "bake " + scenes() + "/cornell_box.json --quiet --set solver.refinement=uniform "
                           "--set camera.width=96 --set camera.height=96 --hemicube 64 --tolerance 0.003 ";
  std::atomic<bool> done{false};
  int code = -1;
  std::string log;
  std::thread bake([&] {
    code = run(args + "--snapshot-every 0.3 --snapshot-exr --out " + out.string(), &log);
    done = true;
  });
  int reads = 0, failures = 0;
  std::set<std::string> seen;
  std::string failure;
  while (!done) {
    if (fs::exists(out / "preview.png") && !fs::exists(out / "run.json")) {  // a snapshot, not the final set
      try {
        int w = 0, h = 0;
        const std::vector<uint8_t> rgb = rad::readPng((out / "preview.png").string(), w, h);
        if (w != 96 || h != 96) throw std::runtime_error("size " + std::to_string(w) + "x" + std::to_string(h));
        seen.insert(std::string(rgb.begin(), rgb.end()));
        ++reads;
      } catch (const std::exception& e) {
        // The final swap may take DIR away between exists() and open(): only a decode failure counts.
        if (fs::exists(out / "preview.png") && std::string(e.what()).find("cannot read PNG") != std::string::npos)
          ++failures, failure = e.what();
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  bake.join();
  ASSERT_EQ(code, 0) << log;
  EXPECT_EQ(failures, 0) << failure;
  EXPECT_GE(reads, 5);
  EXPECT_GE(seen.size(), 2u) << "the snapshot changed while the bake ran";
  const json r = runJson(out);
  const double solve = r["timings"]["solve_s"].get<double>();
  EXPECT_GT(solve, 0.6) << "the bake must last longer than two periods for this test to mean anything";
  EXPECT_GE(r["display"]["snapshots"].get<int>(), 2);
  EXPECT_EQ(r["display"]["snapshot_every_s"].get<double>(), 0.3);
  std::printf("solve %.2f s, %d snapshots in %.3f s; the reader decoded %d reads, %zu different\n", solve,
              r["display"]["snapshots"].get<int>(), r["display"]["snapshot_s"].get<double>(), reads, seen.size());

  // Snapshots change nothing in the result.
  ASSERT_EQ(run(args + "--snapshot-every 0 --out " + plain.string(), &log), 0) << log;
  EXPECT_EQ(runJson(plain)["display"]["snapshots"].get<int>(), 0);
  for (const char* f : {"surfaces.csv", "radiance.exr", "preview.png", "baked.ply"})
    EXPECT_EQ(readFile(out / f), readFile(plain / f)) << f;
  // convergence.png: a complete PNG of the plot.
  int w = 0, h = 0;
  EXPECT_NO_THROW(rad::readPng((out / "convergence.png").string(), w, h));
  EXPECT_EQ(w, 900);
  EXPECT_EQ(h, 420);
  // No stage or kept-aside file is left beside the output directory.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".out.tmp-"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

TEST(Watch, AFailedBakePutsTheFilesItSnapshotOverBack) {
  // A snapshot after every shot, then the final swap fails (RADIOSITY_FAULT_OUTPUT=swap): the
  // output directory must hold the earlier bake's files exactly, and a directory the snapshots
  // created must be gone again.
  const fs::path dir = apptest::freshDir("watch_fail", true), out = dir / "out", fresh = dir / "fresh";
  std::ofstream(dir / "s.json") << apptest::kSmallLitBox;
  const std::string bake = "bake " + (dir / "s.json").string() + " --quiet ";
  std::string log;
  ASSERT_EQ(run(bake + "--out " + out.string(), &log), 0) << log;
  const std::string preview = readFile(out / "preview.png"), runText = readFile(out / "run.json");
  ASSERT_EQ(run(bake + "--snapshot-every 0.001 --out " + out.string(), &log, "RADIOSITY_FAULT_OUTPUT=swap "), 1) << log;
  EXPECT_EQ(readFile(out / "preview.png"), preview) << "the snapshot was not undone";
  EXPECT_EQ(readFile(out / "run.json"), runText);
  ASSERT_EQ(run(bake + "--snapshot-every 0.001 --out " + fresh.string(), &log, "RADIOSITY_FAULT_OUTPUT=swap "), 1)
      << log;
  EXPECT_FALSE(fs::exists(fresh)) << "the directory the snapshots created is left";
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

TEST(Watch, PlusOneEvAtFixedExposureIsTwiceTheEmission) {
  // Radiosity is linear in the emission and doubling is exact in floating point, so a bake with
  // twice the emission has exactly twice the radiance; at a fixed exposure its preview is then
  // byte for byte the preview of the first at +1 EV (the exposure doubles linear values before
  // the transform), for each view transform.
  const fs::path dir = apptest::freshDir("watch_ev", true);
  std::ofstream(dir / "one.json") << litBox(5);
  std::ofstream(dir / "two.json") << litBox(10);
  std::string log;
  for (const char* transform : {"reinhard", "pbr_neutral"}) {
    const std::string flags = std::string(" --quiet --fixed-exposure --view-transform ") + transform;
    ASSERT_EQ(run("bake " + (dir / "one.json").string() + flags + " --exposure 1 --out " + (dir / "a").string(), &log), 0)
        << log;
    ASSERT_EQ(run("bake " + (dir / "two.json").string() + flags + " --out " + (dir / "b").string(), &log), 0) << log;
    ASSERT_EQ(run("bake " + (dir / "one.json").string() + flags + " --out " + (dir / "c").string(), &log), 0) << log;
    const rad::ImageRGB a = rad::readExr((dir / "a" / "radiance.exr").string());
    const rad::ImageRGB b = rad::readExr((dir / "b" / "radiance.exr").string());
    ASSERT_EQ(a.rgb.size(), b.rgb.size());
    for (size_t i = 0; i < a.rgb.size(); ++i) ASSERT_EQ(2.0f * a.rgb[i], b.rgb[i]) << "radiance doubles exactly, " << i;
    EXPECT_EQ(readFile(dir / "a" / "preview.png"), readFile(dir / "b" / "preview.png")) << transform;
    EXPECT_NE(readFile(dir / "a" / "preview.png"), readFile(dir / "c" / "preview.png")) << transform;
    const json d = runJson(dir / "a")["display"];
    EXPECT_EQ(d["exposure_ev"].get<double>(), 1.0);
    EXPECT_EQ(d["exposure_scale"].get<double>(), 2.0);
    EXPECT_TRUE(d["fixed_exposure"].get<bool>());
    EXPECT_EQ(d["view_transform"], transform);
  }
  // Auto exposure: +1 EV on top of the image's exposure, recorded as such.
  ASSERT_EQ(run("bake " + (dir / "one.json").string() + " --quiet --out " + (dir / "auto0").string(), &log), 0) << log;
  ASSERT_EQ(run("bake " + (dir / "one.json").string() + " --quiet --exposure 1 --out " + (dir / "auto1").string(), &log), 0)
      << log;
  const json d0 = runJson(dir / "auto0")["display"], d1 = runJson(dir / "auto1")["display"];
  EXPECT_FALSE(d1["fixed_exposure"].get<bool>());
  EXPECT_EQ(d0["view_transform"], "reinhard");
  EXPECT_DOUBLE_EQ(d1["exposure_scale"].get<double>(), 2.0 * d0["exposure_scale"].get<double>());
  EXPECT_EQ(d1["white"].get<double>(), d0["white"].get<double>());
  fs::remove_all(dir);
}

TEST(Watch, EveryBakeWritesAConvergencePlotAndAnExrWithChromaticities) {
  const fs::path dir = apptest::freshDir("watch_plot", true);
  std::ofstream(dir / "s.json") << apptest::kSmallLitBox;
  std::string log;
  // Not --quiet: the summary lists the files written.
  ASSERT_EQ(run("bake " + (dir / "s.json").string() + " --snapshot-every 0 --out " + (dir / "out").string(), &log), 0)
      << log;
  int w = 0, h = 0;
  EXPECT_NO_THROW(rad::readPng((dir / "out" / "convergence.png").string(), w, h));
  EXPECT_GT(w, 0);
  EXPECT_NE(log.find("out/convergence.png"), std::string::npos) << "listed among the written files:\n" << log;
  const std::vector<float> c = rad::readExrChromaticities((dir / "out" / "radiance.exr").string());
  ASSERT_EQ(c.size(), 8u);
  EXPECT_NEAR(c[0], 0.64f, 1e-4);   // Rec. 709 red x
  EXPECT_NEAR(c[7], 0.329f, 1e-4);  // D65 y
  fs::remove_all(dir);
}

TEST(Watch, BadDisplayFlagsExitTwoNamingTheFlag) {
  const std::string scene = " " + scenes() + "/cornell_box.json --quiet ";
  struct Case {
    const char* flags;
    const char* expected;
  } cases[] = {{"--view-transform agx", "--view-transform: expected reinhard or pbr_neutral, got 'agx'"},
               {"--view-transform", "--view-transform: expected a value"},
               {"--exposure bright", "--exposure: expected a number of stops"},
               {"--exposure 100", "--exposure: expected a number of stops"},
               {"--snapshot-every -1", "--snapshot-every: expected seconds"}};
  for (const Case& c : cases) {
    std::string log;
    EXPECT_EQ(run("bake" + scene + c.flags, &log), 2) << c.flags << "\n" << log;
    EXPECT_NE(log.find(c.expected), std::string::npos) << c.flags << "\n" << log;
  }
}

TEST(Watch, HugeHemicubeOnTheCpuIsWarnedAboutBeforeTheSolve) {
  // R = 2048 on lavapipe: about 1.6 s per hemicube by the measured rate. The warning must come
  // before the first shot; --max-shots 1 keeps the bake to one batch. R = 1024 (0.4 s) is not warned.
  const fs::path dir = apptest::freshDir("watch_slow", true);
  std::ofstream(dir / "s.json") << apptest::kSmallLitBox;
  std::string log;
  ASSERT_EQ(run("bake " + (dir / "s.json").string() + " --device cpu --hemicube 2048 --batch 1 --max-shots 1 "
                "--set camera.width=8 --set camera.height=8 --out " + (dir / "a").string(), &log), 0) << log;
  const size_t warning = log.find("one hemicube of R = 2048 will take about");
  ASSERT_NE(warning, std::string::npos) << log;
  EXPECT_LT(warning, log.find("solve: shot 1")) << log;
  ASSERT_EQ(run("bake " + (dir / "s.json").string() + " --device cpu --hemicube 1024 --batch 1 --max-shots 1 "
                "--set camera.width=8 --set camera.height=8 --out " + (dir / "b").string(), &log), 0) << log;
  EXPECT_EQ(log.find("one hemicube of R"), std::string::npos) << log;
  fs::remove_all(dir);
}

TEST(Watch, TheProgressLineShowsToleranceLogPercentEtaAndRate) {
  // Off a terminal the line is printed once a second and at the end; the last one reads
  // "solve: shot N  unshot U (tolerance 1e-03) 100%  done  hemicubes H (R/s)  T s".
  const fs::path dir = apptest::freshDir("watch_line", true);
  std::ofstream(dir / "s.json") << apptest::kSmallLitBox;
  std::string log;
  ASSERT_EQ(run("bake " + (dir / "s.json").string() + " --out " + (dir / "out").string(), &log), 0) << log;
  const std::regex last(R"(solve: shot [0-9]+  unshot [0-9.e+-]+ \(tolerance 1e-03\) 100%  done  hemicubes [0-9]+ \([0-9]+/s\)  [0-9.]+ s)");
  EXPECT_TRUE(std::regex_search(log, last)) << log;
  fs::remove_all(dir);
}
