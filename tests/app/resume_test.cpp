// radiosity bake --resume: a bake stopped early (a looser tolerance, or a signal) and resumed
// to a tolerance ends where a straight bake to that tolerance ends, computing fewer rows; a state that is not this
// bake's (another scene, a setting that changes the mesh, another version, a truncated or
// corrupt file) is refused, exit 2, with the file named and what differs.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "base/version.h"
#include "output/output.h"
#include "solve/solver_state.h"

#include "app/run_radiosity.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using apptest::readFile;

// The small lit box, finer, so that a bake to 1e-4 takes a few hundred shots.
json scene() {
  json j = json::parse(apptest::kSmallLitBox);
  j["solver"]["element_size"] = 0.0625;
  return j;
}

json runJson(const fs::path& dir) { return json::parse(std::ifstream(dir / "run.json")); }

rad::SolverState state(const fs::path& dir) {
  return rad::readState((dir / "state.bin").string(), RADIOSITY_VERSION);
}

// Progressive refinement leaves the unshot power U (sum over channels of unshot B x A) to be
// shot; were it all shot, element i could gain at most rho_max U / ((1 - rho_max) A_i) in a
// channel (all of it landing on i, then every interreflection). Two bakes each within that of
// the converged answer are within the sum of theirs of each other: the "tolerance's error".
double unshotPower(const rad::SolverState& s) {
  double u = 0.0;
  for (double p : s.patchUnshotPower) u += p;
  return u;
}

struct Compared {
  double maxDiff = 0.0, maxRelative = 0.0;  // |B_a - B_b| per element and channel, and / bound
};

Compared compare(const rad::SolverState& a, const rad::SolverState& b, const std::vector<double>& area, double rhoMax) {
  Compared c;
  const double u = unshotPower(a) + unshotPower(b);
  for (size_t i = 0; i < a.B.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const double d = std::abs(a.B[i][k] - b.B[i][k]);
      const double bound = rhoMax * u / ((1.0 - rhoMax) * area[i]);
      c.maxDiff = std::max(c.maxDiff, d);
      c.maxRelative = std::max(c.maxRelative, d / bound);
    }
  return c;
}

// Element areas of the small box at element_size 0.0625: every element is a square of it.
std::vector<double> areas(size_t n) { return std::vector<double>(n, 0.0625 * 0.0625); }

double imageMaxDiff(const fs::path& a, const fs::path& b) {
  rad::ImageRGB x = rad::readExr(a.string()), y = rad::readExr(b.string());
  double d = 0.0;
  for (size_t i = 0; i < x.rgb.size() && i < y.rgb.size(); ++i) d = std::max(d, double(std::abs(x.rgb[i] - y.rgb[i])));
  return d;
}

}  // namespace

TEST(Resume, GoesOnToTheSameAnswerAsAStraightBakeInLessTime) {
  for (const char* refinement : {"uniform", "adaptive"}) {
    const fs::path dir = apptest::freshDir(std::string("resume_") + refinement, true);
    json j = scene();
    j["solver"]["refinement"] = refinement;
    std::ofstream(dir / "s.json") << j.dump(1);
    const std::string s = (dir / "s.json").string(), straight = (dir / "straight").string(),
                      resumed = (dir / "resumed").string();
    std::string log;
    ASSERT_EQ(apptest::runRadiosity("bake " + s + " --quiet --tolerance 1e-4 --out " + straight, &log), 0) << log;
    ASSERT_EQ(apptest::runRadiosity("bake " + s + " --quiet --tolerance 1e-2 --out " + resumed, &log), 0) << log;
    const rad::SolverState early = state(resumed);
    ASSERT_EQ(apptest::runRadiosity("bake " + s + " --quiet --tolerance=1e-4 --resume " + resumed + " --out " + resumed,
                                    &log),
              0)
        << log;
    const rad::SolverState a = state(straight), b = state(resumed);
    const json ra = runJson(straight), rb = runJson(resumed);
    EXPECT_GT(early.shots, 0);
    EXPECT_EQ(rb["resumed_from"]["shots"], early.shots);
    EXPECT_GT(b.shots, early.shots);
    // The rows the early bake kept are not made again.
    EXPECT_LT(rb["result"]["hemicubes"].get<uint64_t>(), ra["result"]["hemicubes"].get<uint64_t>());
    EXPECT_TRUE(rb["result"]["converged"].get<bool>());
    EXPECT_LT(rb["result"]["unshot_fraction"].get<double>(), 1e-4);
    ASSERT_EQ(a.B.size(), b.B.size());
    const Compared c = compare(a, b, areas(a.B.size()), 0.5);
    EXPECT_LE(c.maxRelative, 1.0) << refinement << ": max |dB| " << c.maxDiff;
    // The images are made from the same solution (and, adaptive, the same direct rows).
    const double img = imageMaxDiff(fs::path(straight) / "radiance.exr", fs::path(resumed) / "radiance.exr");
    double peak = 0.0;
    for (float v : rad::readExr((fs::path(straight) / "radiance.exr").string()).rgb) peak = std::max(peak, double(v));
    EXPECT_LE(img, 1e-3 * peak) << refinement;
    std::printf("%s: straight %lld shots %.2f s solve %.2f s; early %lld shots, resumed +%lld shots %.2f s solve %.2f s; "
                "max |dB| %.3g (%.3g of the bound), image max |dL| %.3g of peak %.3g\n",
                refinement, (long long)a.shots, ra["timings"]["total_s"].get<double>(),
                ra["timings"]["solve_s"].get<double>(), (long long)early.shots, (long long)(b.shots - early.shots),
                rb["timings"]["total_s"].get<double>(), rb["timings"]["solve_s"].get<double>(), c.maxDiff,
                c.maxRelative, img, peak);
    fs::remove_all(dir);
  }
}

TEST(Resume, AStateThatIsNotThisBakesIsRefusedNamingTheFileAndWhatDiffers) {
  const fs::path dir = apptest::freshDir("resume_refused", true);
  std::ofstream(dir / "s.json") << scene().dump(1);
  json other = scene();
  other["surfaces"][0]["polygon"][2] = {1.5, 0, 1};  // the floor changes shape
  std::ofstream(dir / "other.json") << other.dump(1);
  const std::string s = (dir / "s.json").string(), out = (dir / "out").string();
  std::string log;
  ASSERT_EQ(apptest::runRadiosity("bake " + s + " --quiet --tolerance 1e-2 --out " + out, &log), 0) << log;
  const std::string bytes = readFile(dir / "out" / "state.bin");
  const std::string good = (dir / "good").string();
  fs::copy(dir / "out", good);

  auto refused = [&](const std::string& why, const std::string& args, const std::string& expect) {
    std::string err;
    const int rc = apptest::runRadiosity("bake " + args + " --quiet --out " + (dir / "o2").string(), &err);
    EXPECT_EQ(rc, 2) << why << ": " << err;
    EXPECT_NE(err.find(expect), std::string::npos) << why << ": " << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << why << ": one line: " << err;
  };
  auto withState = [&](const std::string& name, const std::string& body) {
    fs::create_directories(dir / name);
    std::ofstream(dir / name / "state.bin", std::ios::binary) << body;
    return (dir / name).string();
  };
  const std::string statePath = (dir / "x" / "state.bin").string();
  refused("another scene", (dir / "other.json").string() + " --resume " + good, "another mesh or materials");
  refused("a setting that changes the mesh", s + " --element-size 0.125 --resume " + good,
          "solver.element_size 0.0625 in the state, 0.125 here");
  refused("another form-factor method", s + " --form-factors raycast --resume " + good, "solver.form_factors");
  rad::SolverState older = state(good);  // rows made before rows_revision 2 (a build of before)
  json key = json::parse(older.keySettings);
  key.erase("rows_revision");
  older.keySettings = key.dump();
  refused("rows made by an older build", s + " --resume " + withState("x", rad::encodeState(older)),
          "rows_revision unset in the state, 2 here");
  std::string version = bytes;
  version[16] ^= 0x01;  // the version string's first byte, after magic, format and its length
  refused("another version", s + " --resume " + withState("x", version), statePath + ": written by radiosity ");
  std::string format = bytes;
  format[8] = 9;
  refused("another format", s + " --resume " + withState("x", format), statePath + ": state format version 9");
  refused("truncated", s + " --resume " + withState("x", bytes.substr(0, bytes.size() / 2)), statePath + ": truncated");
  std::string corrupt = bytes;
  corrupt[bytes.size() - 5] ^= 0x40;
  refused("corrupt", s + " --resume " + withState("x", corrupt), statePath + ": corrupt");
  refused("not a state", s + " --resume " + withState("x", "{\"json\": 1}"), "not a radiosity state file");
  refused("no state", s + " --resume " + (dir / "nothing").string(), "--resume: ");
  fs::remove_all(dir);
}

TEST(Resume, AnInterruptedBakeWritesItsStateAndResumesToTheSameAnswer) {
  // SIGINT once the first shot is reported (base/stop.h: the batch in flight finishes, the
  // state reached is written, exit 1); the resumed bake goes on from there.
  const fs::path dir = apptest::freshDir("resume_interrupted", true);
  json j = scene();
  j["solver"]["element_size"] = 0.03125;  // more shots, so the signal lands mid-bake
  std::ofstream(dir / "s.json") << j.dump(1);
  const std::string s = (dir / "s.json").string(), cut = (dir / "cut").string(), straight = (dir / "straight").string();
  const fs::path log = dir / "log.txt";
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 2);
    dup2(fd, 1);
    execl(RADIOSITY_BINARY, RADIOSITY_BINARY, "bake", s.c_str(), "--out", cut.c_str(), "--tolerance", "1e-5",
          (char*)nullptr);
    _exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (readFile(log).find("shot ") == std::string::npos && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 1) << "the bake ended before the signal: " << readFile(log);
  const rad::SolverState early = state(cut);
  EXPECT_EQ(early.reason, rad::StopReason::Interrupted);
  EXPECT_GT(early.shots, 0);
  std::string out;
  ASSERT_EQ(apptest::runRadiosity("bake " + s + " --quiet --tolerance 1e-5 --resume " + cut + " --out " + cut, &out), 0)
      << out;
  ASSERT_EQ(apptest::runRadiosity("bake " + s + " --quiet --tolerance 1e-5 --out " + straight, &out), 0) << out;
  const rad::SolverState a = state(straight), b = state(cut);
  EXPECT_EQ(runJson(cut)["resumed_from"]["stop_reason"], "interrupted");
  ASSERT_EQ(a.B.size(), b.B.size());
  std::vector<double> area(a.B.size(), 0.03125 * 0.03125);
  const Compared c = compare(a, b, area, 0.5);
  EXPECT_LE(c.maxRelative, 1.0) << "max |dB| " << c.maxDiff;
  std::printf("interrupted after %lld shots, resumed to %lld (straight %lld): max |dB| %.3g (%.3g of the bound)\n",
              (long long)early.shots, (long long)b.shots, (long long)a.shots, c.maxDiff, c.maxRelative);
  fs::remove_all(dir);
}
