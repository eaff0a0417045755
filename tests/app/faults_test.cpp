// The radiosity command under bad input and faults: every bad input is one line naming the
// file, the JSON path and what was expected, exit 2, and an earlier good result in --out stays
// byte for byte; device loss and running out of device memory (injected through the
// RADIOSITY_FAULT_INJECT test hook) exit 1 and keep the last complete outputs; SIGINT and
// SIGTERM stop the bake with consistent outputs marked not converged; the same input gives
// bitwise-identical outputs; an HDR emitter is stored unclipped.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "output/output.h"

#include "app/run_radiosity.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string scenes() { return RADIOSITY_SCENES_DIR; }

using apptest::readFile;

// Runs the binary with `env` prepended (e.g. "VAR=x "); stdout and stderr to `log`.
int run(const std::string& args, std::string* out = nullptr, const std::string& env = "") {
  return apptest::runRadiosity(args, out, env);
}

fs::path tempDir(const std::string& name) { return apptest::freshDir("faults_" + name, true); }

json smallScene() { return json::parse(apptest::kSmallLitBox); }

std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files[e.path().filename().string()] = readFile(e.path());
  return files;
}

using apptest::readCsv;

}  // namespace

TEST(BadInput, EachIsOneLineNamingFileAndPathExitsTwoAndKeepsTheEarlierResult) {
  fs::path dir = tempDir("bad");
  fs::path out = dir / "out";
  std::ofstream(dir / "good.json") << smallScene().dump(1);
  std::string log;
  ASSERT_EQ(run("bake " + (dir / "good.json").string() + " --quiet --out " + out.string(), &log), 0) << log;
  const auto good = snapshot(out);
  ASSERT_GE(good.size(), 5u);

  struct Case {
    const char* name;
    std::function<std::string()> text;
    std::string where;  // what the message must contain after the file name
  };
  auto edit = [](std::function<void(json&)> f) {
    return [f] {
      json j = smallScene();
      f(j);
      return j.dump(1);
    };
  };
  const std::vector<Case> cases = {
      {"malformed JSON", [] { return std::string(R"({"materials": {"white": )"); }, "line 1, column"},
      {"NaN", [] { return std::string(R"({"materials": {"w": {"reflectance": [NaN, 0, 0]}}})"); }, "line 1, column"},
      {"infinite", [] { return std::string(R"({"materials": {"w": {"reflectance": [1e400, 0, 0]}}})"); },
       "number overflow"},
      {"wrong type", edit([](json& j) { j["materials"]["white"]["reflectance"] = "grey"; }),
       "/materials/white/reflectance: expected an array of 3 numbers, got a string"},
      {"unknown key", edit([](json& j) { j["materials"]["white"]["colour"] = 1; }),
       "/materials/white/colour: unknown key 'colour'"},
      {"unknown material", edit([](json& j) { j["surfaces"][0]["material"] = "whte"; }),
       "/surfaces/0/material: unknown material 'whte'"},
      {"reflectance 1", edit([](json& j) { j["materials"]["white"]["reflectance"][1] = 1.0; }),
       "/materials/white/reflectance/1: expected a number in [0, 1), got 1"},
      {"reflectance < 0", edit([](json& j) { j["materials"]["white"]["reflectance"][0] = -0.1; }),
       "/materials/white/reflectance/0: expected a number in [0, 1), got -0.1"},
      {"negative emission", edit([](json& j) { j["materials"]["light"]["emission"][2] = -5; }),
       "/materials/light/emission/2: expected a finite number >= 0, got -5"},
      {"two vertices", edit([](json& j) { j["surfaces"][1]["polygon"] = json::parse("[[0,0,1],[0,1,1]]"); }),
       "/surfaces/1/polygon: expected an array of at least 3 points, got 2"},
      {"non-convex",
       edit([](json& j) { j["surfaces"][1]["polygon"] = json::parse("[[0,0,1],[0,1,1],[0.5,0.5,1],[1,1,1],[1,0,1]]"); }),
       "/surfaces/1/polygon/2: polygon is not convex or is folded"},
      {"folded", edit([](json& j) { j["surfaces"][1]["polygon"] = json::parse("[[0,0,1],[0,1,1],[1,0,1],[1,1,1]]"); }),
       "/surfaces/1/polygon"},
      {"zero area", edit([](json& j) { j["surfaces"][1]["polygon"] = json::parse("[[0,0,1],[0.5,0,1],[1,0,1]]"); }),
       "/surfaces/1/polygon: polygon has zero area"},
      {"hemicube 0", edit([](json& j) { j["solver"]["hemicube_resolution"] = 0; }),
       "/solver/hemicube_resolution: expected an integer in [2, 8192], got 0"},
      {"element size 0", edit([](json& j) { j["solver"]["element_size"] = 0; }),
       "/solver/element_size: expected a finite number > 0, got 0"},
      {"element count beyond memory", edit([](json& j) { j["solver"]["element_size"] = 1e-7; }),
       "/solver/element_size: element size 1e-07 would make 325000000000000 elements"},
      {"no emitter", edit([](json& j) { j["materials"]["light"]["emission"] = json::array({0, 0, 0}); }),
       "/surfaces: no surface has a material with emission > 0"},
  };
  for (const Case& c : cases) {
    fs::path file = dir / "bad.json";
    std::ofstream(file) << c.text();
    auto t0 = std::chrono::steady_clock::now();
    int rc = run("bake " + file.string() + " --quiet --out " + out.string(), &log);
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(rc, 2) << c.name << ": " << log;
    EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << c.name << ": not one line: " << log;
    EXPECT_TRUE(log.starts_with("radiosity: " + file.string() + ": ")) << c.name << ": " << log;
    EXPECT_NE(log.find(c.where), std::string::npos) << c.name << ": " << log;
    EXPECT_LT(seconds, 10.0) << c.name << ": refused only after " << seconds << " s";
    EXPECT_EQ(snapshot(out), good) << c.name << ": the earlier result changed";
    std::printf("%-28s exit %d in %.2f s: %s", c.name, rc, seconds, log.c_str());
  }

  // Files: missing, unreadable (a directory), and an output directory that cannot be written.
  EXPECT_EQ(run("bake " + (dir / "missing.json").string() + " --quiet --out " + out.string(), &log), 2);
  EXPECT_NE(log.find("missing.json: cannot read file: No such file or directory"), std::string::npos) << log;
  fs::create_directories(dir / "adir.json");
  EXPECT_EQ(run("bake " + (dir / "adir.json").string() + " --quiet --out " + out.string(), &log), 2);
  EXPECT_NE(log.find("adir.json: cannot read file"), std::string::npos) << log;
  std::ofstream(dir / "plainfile") << "x";
  EXPECT_EQ(run("bake " + (dir / "good.json").string() + " --quiet --out " + (dir / "plainfile" / "out").string(), &log),
            2);
  EXPECT_NE(log.find("plainfile/out: cannot write output directory"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_EQ(snapshot(out), good);
  fs::remove_all(dir);
}

TEST(Faults, NoVulkanDriverIsAClearRuntimeError) {
  // With the loader pointed at no driver: exit 1 and a message that says what is missing and
  // how to get it.
  fs::path dir = tempDir("novk");
  std::ofstream(dir / "s.json") << smallScene().dump();
  std::string log;
  int rc = run("bake " + (dir / "s.json").string() + " --quiet --out " + (dir / "out").string(), &log,
               "VK_DRIVER_FILES=/nonexistent/icd.json VK_ICD_FILENAMES=/nonexistent/icd.json ");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_NE(log.find("Vulkan"), std::string::npos) << log;
  EXPECT_NE(log.find("mesa-vulkan-drivers"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "out" / "run.json"));
  std::printf("no driver: %s", log.c_str());
  fs::remove_all(dir);
}

TEST(Faults, DeviceLostOrOutOfMemoryMidBakeExitsOneAndKeepsTheLastCompleteOutputs) {
  // RADIOSITY_FAULT_INJECT=device_lost_after_submissions=1: the second device submission fails
  // as a lost device would (VK_ERROR_DEVICE_LOST), after the bake has begun shooting. The older
  // spelling (_after_batches) is an alias and must keep working.
  fs::path dir = tempDir("lost");
  fs::path out = dir / "out";
  std::ofstream(dir / "s.json") << smallScene().dump();
  std::string log;
  ASSERT_EQ(run("bake " + (dir / "s.json").string() + " --quiet --out " + out.string(), &log), 0) << log;
  const auto good = snapshot(out);
  for (auto [spec, words] : {std::pair<const char*, const char*>{"device_lost_after_submissions=1", "device lost"},
                             {"out_of_device_memory_after_submissions=1", "out of device memory"},
                             {"device_lost_after_batches=1", "device lost"}}) {
    int rc = run("bake " + (dir / "s.json").string() + " --quiet --out " + out.string(), &log,
                 std::string("RADIOSITY_FAULT_INJECT=") + spec + " ");
    EXPECT_EQ(rc, 1) << spec << ": " << log;
    EXPECT_NE(log.find(words), std::string::npos) << log;
    EXPECT_NE(log.find("Earlier outputs were left as they were"), std::string::npos) << log;
    EXPECT_EQ(snapshot(out), good) << spec << ": the earlier result changed";
    std::printf("%s: exit %d: %s", spec, rc, log.c_str());
  }
  EXPECT_EQ(run("bake " + (dir / "s.json").string() + " --quiet --out " + out.string(), &log,
                "RADIOSITY_FAULT_INJECT=sometimes "),
            1);
  EXPECT_NE(log.find("RADIOSITY_FAULT_INJECT: expected"), std::string::npos) << log;
  fs::remove_all(dir);
}

TEST(Faults, SigintAndSigtermStopTheBakeWithConsistentOutputsMarkedNotConverged) {
  // The Cornell box takes tens of seconds on lavapipe. Once the first shot is reported, the
  // signal arrives; the batch in flight finishes, the outputs of the state reached are written
  // (run.json: converged false, stop_reason interrupted; one convergence row per shot) and the
  // exit status is 1.
  for (int sig : {SIGINT, SIGTERM}) {
    fs::path dir = tempDir(sig == SIGINT ? "int" : "term");
    fs::path log = dir / "stderr.txt";
    pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 2);
      dup2(fd, 1);
      std::string scene = scenes() + "/cornell_box.json", outDir = (dir / "out").string();
      execl(RADIOSITY_BINARY, RADIOSITY_BINARY, "bake", scene.c_str(), "--out", outDir.c_str(), "--set",
            "camera.width=64", "--set", "camera.height=64", (char*)nullptr);
      _exit(127);
    }
    auto t0 = std::chrono::steady_clock::now();
    while (readFile(log).find("shot ") == std::string::npos &&
           std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ::kill(pid, sig);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string err = readFile(log);
    ASSERT_TRUE(WIFEXITED(status)) << err;
    EXPECT_EQ(WEXITSTATUS(status), 1) << err;
    EXPECT_NE(err.find("interrupted by signal " + std::to_string(sig)), std::string::npos) << err;
    EXPECT_NE(err.find("stopping after the batch in flight"), std::string::npos) << "said at once:\n" << err;
    json r = json::parse(std::ifstream(dir / "out" / "run.json"));
    EXPECT_FALSE(r["result"]["converged"].get<bool>());
    EXPECT_EQ(r["result"]["stop_reason"], "interrupted");
    int64_t shots = r["result"]["shots"].get<int64_t>();
    EXPECT_GT(shots, 0);
    EXPECT_EQ(int64_t(readCsv(dir / "out" / "convergence.csv").size()) - 1, shots);
    auto surfaces = readCsv(dir / "out" / "surfaces.csv");
    EXPECT_EQ(surfaces.size(), 9u);
    rad::ImageRGB img = rad::readExr((dir / "out" / "radiance.exr").string());
    for (float v : img.rgb) ASSERT_TRUE(std::isfinite(v) && v >= 0);
    std::printf("signal %d: stopped after %lld shots (unshot %.3g), %.1f s from start to exit\n", sig,
                (long long)shots, r["result"]["unshot_fraction"].get<double>(), seconds);
    fs::remove_all(dir);
  }
}

TEST(Determinism, TheSameInputGivesBitwiseIdenticalOutputs) {
  // Two bakes of the same scene on the same device: radiance.exr, preview.png and
  // surfaces.csv byte for byte; convergence.csv and run.json equal outside their timings.
  fs::path dir = tempDir("det");
  std::ofstream(dir / "s.json") << smallScene().dump();
  std::string log;
  for (const char* o : {"a", "b"})
    ASSERT_EQ(run("bake " + (dir / "s.json").string() + " --quiet --out " + (dir / o).string(), &log), 0) << log;
  for (const char* f : {"radiance.exr", "preview.png", "surfaces.csv"}) {
    std::string a = readFile(dir / "a" / f), b = readFile(dir / "b" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between runs";
  }
  auto ca = readCsv(dir / "a" / "convergence.csv"), cb = readCsv(dir / "b" / "convergence.csv");
  ASSERT_EQ(ca.size(), cb.size());
  for (size_t i = 0; i < ca.size(); ++i) {
    EXPECT_EQ(ca[i][0], cb[i][0]);  // shot
    EXPECT_EQ(ca[i][2], cb[i][2]);  // unshot_fraction (column 1 is seconds)
  }
  json ra = json::parse(std::ifstream(dir / "a" / "run.json")), rb = json::parse(std::ifstream(dir / "b" / "run.json"));
  for (json* r : {&ra, &rb}) {
    r->erase("timings");
    r->erase("command_line");    // names the --out, which differs
    r->erase("start_time_utc");
    (*r)["result"].erase("hemicubes_per_second");
    (*r)["result"].erase("peak_host_bytes");       // measured, like the timings
    (*r)["device"].erase("pipeline_cache");        // the second bake loads what the first wrote
  }
  EXPECT_EQ(ra, rb) << ra.dump(1) << "\n" << rb.dump(1);
  std::printf("two bakes: %zu shots, outputs identical\n", ca.size() - 1);
  fs::remove_all(dir);
}

TEST(Determinism, TheFarPartBySourceAtContactsIsTheSameRunToRun) {
  // scenes/hard/contact.json (a box on a floor) with solver.adaptive.contact_sources: its shadow
  // rays and factors per display vertex are summed in a fixed order whatever the threads do, so
  // two bakes give radiance.exr byte for byte; and it changes the image from contact_reach alone.
  fs::path dir = tempDir("detsrc");
  const std::string reach = " --set solver.adaptive.contact_reach=4";
  std::string log;
  for (const char* o : {"a", "b"})
    ASSERT_EQ(run("bake " + scenes() + "/hard/contact.json --quiet --out " + (dir / o).string() + reach +
                      " --set solver.adaptive.contact_sources=1", &log), 0) << log;
  ASSERT_EQ(run("bake " + scenes() + "/hard/contact.json --quiet --out " + (dir / "r").string() + reach, &log), 0) << log;
  const std::string a = readFile(dir / "a" / "radiance.exr"), b = readFile(dir / "b" / "radiance.exr");
  EXPECT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "radiance.exr differs between runs";
  EXPECT_TRUE(readFile(dir / "a" / "surfaces.csv") == readFile(dir / "b" / "surfaces.csv"));
  EXPECT_FALSE(a == readFile(dir / "r" / "radiance.exr")) << "contact_sources changed nothing";
  fs::remove_all(dir);
}

TEST(Hdr, AnEmitterAHundredTimesWhiteIsStoredUnclippedAndToneMappedSensibly) {
  // scenes/hard/hdr_room.json: the thesis's emitter (100.4, 96.8, 90.0) W/m^2 with reflectance
  // 0 in a room of reflectance 0.1. The emitter's radiance is exactly E/pi (B = E): the
  // brightest pixel of radiance.exr is 100.4/pi = 31.96 within 1e-5 relative (float, no clip
  // at 1). preview.png: the emitter maps to its own warm white (red saturated, green >= 230,
  // blue >= 220: hue kept, 96.8/100.4 and 90/100.4 of red before encoding), the dim walls stay
  // visible (median pixel above 8/255), and no more pixels saturate than the emitter covers.
  fs::path dir = tempDir("hdr");
  std::string log;
  ASSERT_EQ(run("bake " + scenes() + "/hard/hdr_room.json --quiet --out " + dir.string(), &log), 0) << log;
  rad::ImageRGB img = rad::readExr((dir / "radiance.exr").string());
  float maxR = 0.0f;
  size_t bright = 0;
  for (size_t p = 0; p < img.rgb.size() / 3; ++p) {
    for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(img.rgb[3 * p + c]) && img.rgb[3 * p + c] >= 0);
    maxR = std::max(maxR, img.rgb[3 * p]);
    bright += img.rgb[3 * p] > 0.5 * 100.4 / M_PI;
  }
  EXPECT_NEAR(maxR, 100.4 / M_PI, 1e-5 * 100.4 / M_PI);
  int w = 0, h = 0;
  std::vector<uint8_t> png = rad::readPng((dir / "preview.png").string(), w, h);
  ASSERT_EQ(size_t(w) * h * 3, png.size());
  size_t saturated = 0, whiteEmitter = 0;
  std::vector<int> lum;
  for (size_t p = 0; p < size_t(w) * h; ++p) {
    const uint8_t* c = &png[3 * p];
    saturated += c[0] == 255 || c[1] == 255 || c[2] == 255;
    bool emitter = img.rgb[3 * p] > 0.5 * 100.4 / M_PI;
    if (emitter) whiteEmitter += c[0] == 255 && c[1] >= 230 && c[2] >= 220;
    lum.push_back((c[0] + c[1] + c[2]) / 3);
  }
  std::nth_element(lum.begin(), lum.begin() + lum.size() / 2, lum.end());
  std::printf("hdr: max radiance %.4f (E/pi = %.4f), emitter pixels %zu (%zu warm white in the preview), saturated %zu, "
              "median preview value %d\n",
              maxR, 100.4 / M_PI, bright, whiteEmitter, saturated, lum[lum.size() / 2]);
  EXPECT_GT(bright, 0u);
  EXPECT_GE(whiteEmitter, bright * 9 / 10);
  EXPECT_GT(lum[lum.size() / 2], 8);
  EXPECT_LE(saturated, bright + size_t(w) * h / 100);
  fs::remove_all(dir);
}

TEST(MaxShots, AClosedBoxOfReflectance0999StopsCleanlyAtTheCap) {
  // Reflectance 0.999 would need ~100000 shots per patch-worth of light; with --max-shots 2000
  // the bake stops there: exit 0, run.json converged false, stop_reason max_shots, finite B.
  fs::path dir = tempDir("cap");
  std::string log;
  ASSERT_EQ(run("bake " + scenes() + "/hard/closed_box_rho099.json --quiet --max-shots 2000 --out " + dir.string() +
                    " --set 'materials.wall.reflectance=[0.999,0.999,0.999]' --set "
                    "'materials.glow.reflectance=[0.999,0.999,0.999]'",
                &log),
            0)
      << log;
  json r = json::parse(std::ifstream(dir / "run.json"));
  EXPECT_FALSE(r["result"]["converged"].get<bool>());
  EXPECT_EQ(r["result"]["stop_reason"], "max_shots");
  EXPECT_EQ(r["result"]["shots"], 2000);
  for (const auto& row : readCsv(dir / "surfaces.csv"))
    if (row[0] != "surface") EXPECT_TRUE(std::isfinite(std::stod(row[2]))) << row[0];
  fs::remove_all(dir);
}
