// The radiosity command against hostile inputs and concurrent use (issue 12): special files are
// refused at once by name (never a blocked open or an unbounded read), unbounded work is refused
// from its count before it starts, emission a float cannot hold is refused at load, the output
// directory is locked and replaced as a set (a failed swap keeps the old set byte for byte), an
// input is never an output, and suspicious scenes warn with their JSON path. Each case states
// its expectation; each runs in about a second or less on lavapipe.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <thread>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "output/output_set.h"

#include "app/run_radiosity.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using apptest::readFile;

// The shared small scene, smaller still: 32 x 32 pixels, R = 16, patches 0.5, elements 0.25.
json smallScene() {
  json j = json::parse(apptest::kSmallLitBox);
  j["camera"]["width"] = 32, j["camera"]["height"] = 32;
  j["solver"] = {{"hemicube_resolution", 16}, {"patch_size", 0.5}, {"element_size", 0.25}};
  return j;
}

struct Timed {
  int code = 0;
  double seconds = 0.0;
  std::string log;
};

Timed bake(const std::string& args, const std::string& env = "") {
  Timed t;
  auto t0 = std::chrono::steady_clock::now();
  // timeout: a regression that blocks (a FIFO) fails the test instead of hanging it.
  t.code = apptest::runCommand(env + "timeout -s KILL 60 " + std::string(RADIOSITY_BINARY) + " bake " + args, &t.log);
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files[e.path().filename().string()] = readFile(e.path());
  return files;
}

fs::path writeScene(const fs::path& dir, const std::string& name, const json& scene) {
  fs::path p = dir / name;
  std::ofstream(p) << scene.dump(1);
  return p;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Leftover stages (".out.tmp-XXXXXX") beside an output directory.
int stagesBeside(const fs::path& out) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    if (e.path().filename().string().rfind("." + out.filename().string() + ".tmp-", 0) == 0) ++n;
  return n;
}

}  // namespace

TEST(SpecialFiles, AFifoOrADeviceAsTheSceneIsRefusedAtOnceByName) {
  // A FIFO with no writer blocked open() forever; /dev/zero ran out of memory. Expected: exit 2
  // within 5 s (the limit allows a loaded machine; it takes milliseconds), naming what it is.
  fs::path dir = apptest::freshDir("rel_fifo", true);
  fs::path fifo = dir / "scene.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  Timed t = bake(fifo.string() + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(t.code, 2) << t.log;
  EXPECT_LT(t.seconds, 5.0);
  EXPECT_TRUE(contains(t.log, fifo.string() + ": cannot read file: it is a FIFO (named pipe), not a regular file"))
      << t.log;
  t = bake("/dev/zero --quiet --out " + (dir / "out").string());
  EXPECT_EQ(t.code, 2) << t.log;
  EXPECT_LT(t.seconds, 5.0);
  EXPECT_TRUE(contains(t.log, "/dev/zero: cannot read file: it is a character device")) << t.log;
  fs::remove_all(dir);
}

TEST(SpecialFiles, AFifoOrADeviceAsAnObjIsRefusedAtOnceAtItsJsonPath) {
  fs::path dir = apptest::freshDir("rel_objfifo", true);
  ASSERT_EQ(::mkfifo((dir / "pipe.obj").c_str(), 0644), 0);
  for (std::string file : {"/dev/zero", "pipe.obj"}) {
    json s = smallScene();
    s["surfaces"].push_back({{"name", "m"}, {"material", "white"}, {"mesh", {{"file", file}}}});
    Timed t = bake(writeScene(dir, "s.json", s).string() + " --quiet --out " + (dir / "out").string());
    EXPECT_EQ(t.code, 2) << t.log;
    EXPECT_LT(t.seconds, 5.0);
    EXPECT_TRUE(contains(t.log, "/surfaces/4/mesh/file: cannot read '" + file + "': it is a")) << t.log;
    EXPECT_TRUE(contains(t.log, "not a regular file")) << t.log;
  }
  fs::remove_all(dir);
}

TEST(BoundedWork, APolygonOfTooManyVerticesIsRefusedBeforeItsQuadraticCheck) {
  // 200,000 vertices on a circle (the O(n^2) diameter alone took minutes at 1M). Expected:
  // exit 2 in under 10 s (parsing the 8 MB file is most of it), with the count and the limit.
  fs::path dir = apptest::freshDir("rel_poly", true);
  json s = smallScene();
  json poly = json::array();
  const int n = 200000;
  for (int i = 0; i < n; ++i)
    poly.push_back({0.5 + 0.2 * std::cos(2 * M_PI * i / n), 0.01, 0.5 - 0.2 * std::sin(2 * M_PI * i / n)});
  s["surfaces"].push_back({{"name", "disc"}, {"material", "white"}, {"polygon", poly}});
  Timed t = bake(writeScene(dir, "s.json", s).string() + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(t.code, 2) << t.log;
  EXPECT_LT(t.seconds, 10.0);
  EXPECT_TRUE(contains(t.log, "/surfaces/4/polygon: a polygon may have at most 10000 vertices, this one has 200000"))
      << t.log;
  fs::remove_all(dir);
}

TEST(BoundedWork, TooManyPatchesAreRefusedFromTheCountWithTheLargestSurface) {
  fs::path dir = apptest::freshDir("rel_patches", true);
  json s = smallScene();
  s["solver"]["patch_size"] = 0.0005;  // 2000 x 2000 patches on each 1 x 1 wall
  s["solver"]["element_size"] = 0.0005;
  Timed t = bake(writeScene(dir, "s.json", s).string() + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(t.code, 2) << t.log;
  EXPECT_LT(t.seconds, 5.0);
  EXPECT_TRUE(contains(t.log, "/solver/patch_size: patch size 0.0005 would make 13000000 patches (the most: "
                              "surface 'floor' /surfaces/0 with 4000000), more than the 1000000"))
      << t.log;
  fs::remove_all(dir);
}

TEST(NonFinite, EmissionBeyondWhatFloatOutputsHoldIsRefusedAtLoadWithTheLimit) {
  // 1e300 "converged" to inf radiance and a black preview, exit 0. Expected: exit 2, the path.
  fs::path dir = apptest::freshDir("rel_emission", true);
  json s = smallScene();
  s["materials"]["light"]["emission"] = {1e300, 1e300, 1e300};
  Timed t = bake(writeScene(dir, "s.json", s).string() + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(t.code, 2) << t.log;
  EXPECT_TRUE(contains(t.log, "/materials/light/emission/0: expected an emission of at most 1e+30 W/m^2")) << t.log;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST(OutputDirectory, ASecondBakeIntoALockedDirectoryFailsAtOnceNamingTheFirst) {
  // The lock is held here by this process, as a first bake would hold it for its whole run.
  // Expected: exit 2 within 5 s naming this pid; the earlier outputs byte for byte.
  fs::path dir = apptest::freshDir("rel_lock", true);
  fs::path scene = writeScene(dir, "s.json", smallScene()), out = dir / "out";
  Timed t = bake(scene.string() + " --quiet --out " + out.string());
  ASSERT_EQ(t.code, 0) << t.log;
  const auto before = snapshot(out);
  {
    rad::OutputSet held(out.string());
    t = bake(scene.string() + " --quiet --out " + out.string());
    EXPECT_EQ(t.code, 2) << t.log;
    EXPECT_LT(t.seconds, 5.0);
    EXPECT_TRUE(contains(t.log, "another bake (pid " + std::to_string(::getpid()) + ") is writing into this output"))
        << t.log;
    EXPECT_EQ(snapshot(out), before);
  }
  t = bake(scene.string() + " --quiet --out " + out.string());  // released: bakes again
  EXPECT_EQ(t.code, 0) << t.log;
  fs::remove_all(dir);
}

TEST(OutputDirectory, TwoConcurrentBakesNeverMixTheirFiles) {
  // Two bakes started together into one --out: one wins the lock, the other exits 2 at once;
  // the directory holds one complete set (run.json's scene is the winner's).
  fs::path dir = apptest::freshDir("rel_concurrent", true);
  json a = smallScene(), b = smallScene();
  b["materials"]["light"]["emission"] = {9, 9, 9};
  fs::path sa = writeScene(dir, "a.json", a), sb = writeScene(dir, "b.json", b), out = dir / "out";
  std::string cmd = "( " + std::string(RADIOSITY_BINARY) + " bake " + sa.string() + " --quiet --out " + out.string() +
                    " & " + std::string(RADIOSITY_BINARY) + " bake " + sb.string() + " --quiet --out " + out.string() +
                    " & wait )";
  std::string log;
  apptest::runCommand(cmd, &log);
  json run = json::parse(readFile(out / "run.json"));
  const std::string winner = run["scene"].get<std::string>();
  EXPECT_TRUE(winner == sa.string() || winner == sb.string());
  // surfaces.csv's lamp radiosity is the winner's emission (5 or 9, the lamp is black).
  std::string csv = readFile(out / "surfaces.csv");
  EXPECT_TRUE(contains(csv, winner == sa.string() ? "lamp,0.25,5,5,5" : "lamp,0.25,9,9,9")) << csv << log;
  EXPECT_EQ(stagesBeside(out), 0);
  fs::remove_all(dir);
}

TEST(OutputDirectory, AFailedSwapLeavesTheOldSetByteForByte) {
  // RADIOSITY_FAULT_OUTPUT=swap fails the swap as a failed rename would, after every file of
  // the new set is complete. Expected: exit 1, the old set unchanged, no stage left behind.
  fs::path dir = apptest::freshDir("rel_swap", true);
  fs::path scene = writeScene(dir, "s.json", smallScene()), out = dir / "out";
  ASSERT_EQ(bake(scene.string() + " --quiet --out " + out.string()).code, 0);
  std::ofstream(out / "notes.txt") << "mine";  // a file the bake does not write is kept
  const auto before = snapshot(out);
  json brighter = smallScene();
  brighter["materials"]["light"]["emission"] = {7, 7, 7};
  writeScene(dir, "s.json", brighter);
  Timed t = bake(scene.string() + " --quiet --out " + out.string(), "RADIOSITY_FAULT_OUTPUT=swap ");
  EXPECT_EQ(t.code, 1) << t.log;
  EXPECT_TRUE(contains(t.log, "cannot swap the new outputs in")) << t.log;
  EXPECT_EQ(snapshot(out), before);
  EXPECT_EQ(stagesBeside(out), 0);
  // Without the fault the new set replaces the old as a whole, and notes.txt stays.
  t = bake(scene.string() + " --quiet --out " + out.string());
  EXPECT_EQ(t.code, 0) << t.log;
  EXPECT_EQ(readFile(out / "notes.txt"), "mine");
  EXPECT_TRUE(contains(readFile(out / "surfaces.csv"), "lamp,0.25,7,7,7"));
  EXPECT_EQ(stagesBeside(out), 0);
  fs::remove_all(dir);
}

TEST(OutputDirectory, AnInputAtAnOutputsPathIsRefusedBeforeAnyWork) {
  // The scene named run.json inside --out was overwritten by the bake. Expected: exit 2, unchanged.
  fs::path dir = apptest::freshDir("rel_inout", true);
  fs::path scene = writeScene(dir, "run.json", smallScene());
  const std::string text = readFile(scene);
  Timed t = bake(scene.string() + " --quiet --out " + dir.string() + "/.");
  EXPECT_EQ(t.code, 2) << t.log;
  EXPECT_TRUE(contains(t.log, "this input is also the output")) << t.log;
  EXPECT_EQ(readFile(scene), text);
  fs::remove_all(dir);
}

TEST(OutputDirectory, AVirtualFilesystemIsRefusedSayingWhy) {
  // --out /proc said "No such file or directory".
  Timed t = bake(std::string(RADIOSITY_SCENES_DIR) + "/cornell_box.json --quiet --out /proc/radiosity_out");
  EXPECT_EQ(t.code, 2) << t.log;
  EXPECT_TRUE(contains(t.log, "virtual filesystem (proc)")) << t.log;
  t = bake(std::string(RADIOSITY_SCENES_DIR) + "/cornell_box.json --quiet --out /proc");
  EXPECT_EQ(t.code, 2) << t.log;
  EXPECT_TRUE(contains(t.log, "/proc: cannot write output directory: it is a mount point")) << t.log;
}

TEST(Warnings, SuspiciousScenesWarnOnceEachWithTheirJsonPath) {
  fs::path dir = apptest::freshDir("rel_warn", true);
  std::ofstream(dir / "tri.obj") << "v 0 0.5 0\nv 0 0.5 1\nv 0 1 0\nusemtl brass\nf 1 2 3\n";
  json s = smallScene();
  s["materials"]["unused"] = {{"reflectance", {0.1, 0.1, 0.1}}};
  s["surfaces"][2]["name"] = "floor";  // the name of /surfaces/0, not next to it
  // A second lamp under the floor, facing down: its light reaches nothing.
  s["surfaces"].push_back({{"name", "lost lamp"}, {"material", "light"},
                           {"polygon", {{0.25, -0.5, 0.25}, {0.25, -0.5, 0.75}, {0.75, -0.5, 0.75}, {0.75, -0.5, 0.25}}}});
  s["surfaces"].push_back({{"name", "obj"}, {"material", "white"}, {"mesh", {{"file", "tri.obj"}}}});
  fs::path scene = writeScene(dir, "s.json", s);
  // Not --quiet: that prints nothing but errors, and warnings are not errors.
  Timed t = bake(scene.string() + " --out " + (dir / "out").string() + " --max-shots 3");
  EXPECT_EQ(t.code, 0) << t.log;
  const std::string f = scene.string() + ": ";
  for (std::string w : {f + "/surfaces/2/name: surface name 'floor' is also the name of /surfaces/0, not next to it",
                        f + "/materials/unused: material 'unused' is used by no surface",
                        f + "/surfaces/5/mesh/file: 'tri.obj': 1 faces use the OBJ material 'brass' (usemtl), which "
                            "neither mesh.materials maps nor a .mtl defines",
                        f + "/surfaces/4: emitter surface 'lost lamp' reaches no receiver",
                        f + "/surfaces: ",  // the openings: most of the light leaves the open box
                        f + "/solver/max_shots: stopped at max_shots 3 before the tolerance"})
    EXPECT_TRUE(contains(t.log, "warning: " + w)) << w << "\n" << t.log;
  EXPECT_TRUE(contains(t.log, "% of the emitted power leaves the scene through openings (1 - absorbed/emitted = "))
      << t.log;
  json run = json::parse(readFile(dir / "out" / "run.json"));
  bool listed = false;
  for (const auto& w : run["warnings"]) listed = listed || contains(w.get<std::string>(), "stopped at max_shots 3");
  EXPECT_TRUE(listed) << run["warnings"].dump(1);
  // --require-converged turns stopping at max_shots into exit 3 (the outputs are still written).
  t = bake(scene.string() + " --quiet --out " + (dir / "out").string() + " --max-shots 3 --require-converged");
  EXPECT_EQ(t.code, 3) << t.log;
  EXPECT_TRUE(contains(t.log, "--require-converged")) << t.log;
  fs::remove_all(dir);
}

TEST(Signals, SigintDuringLoadingStopsTheBakeAtOnceWritingNothing) {
  // 90,000 triangles take seconds to load and mesh; SIGINT 0.3 s in. Expected: exit 1 within
  // 5 s of the signal, "interrupted by signal 2 while loading the scene" (or "while meshing"
  // on a fast machine), no output directory made. Loading ignored SIGINT before.
  fs::path dir = apptest::freshDir("rel_sigint", true);
  json s = json::parse(R"({"materials": {"w": {"reflectance": [0.5, 0.5, 0.5]},
                                          "l": {"reflectance": [0, 0, 0], "emission": [1, 1, 1]}},
                           "surfaces": [], "solver": {"patch_size": 10, "element_size": 10}})");
  for (int j = 0; j < 300; ++j)
    for (int i = 0; i < 300; ++i)
      s["surfaces"].push_back({{"name", "t"}, {"material", "w"}, {"polygon", {{i, j, 0}, {i + 1, j, 0}, {i + 1, j + 1, 0}}}});
  s["surfaces"].push_back({{"name", "lamp"}, {"material", "l"}, {"polygon", {{0, 0, 5}, {0, 300, 5}, {300, 300, 5}, {300, 0, 5}}}});
  fs::path scene = writeScene(dir, "s.json", s), out = dir / "out", log = dir / "log.txt";
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(RADIOSITY_BINARY, RADIOSITY_BINARY, "bake", scene.c_str(), "--quiet", "--out", out.c_str(), (char*)nullptr);
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, SIGINT);
  auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string err = readFile(log);
  ASSERT_TRUE(WIFEXITED(status)) << err;
  EXPECT_EQ(WEXITSTATUS(status), 1) << err;
  EXPECT_LT(seconds, 5.0);
  EXPECT_TRUE(contains(err, "interrupted by signal 2 while loading the scene") ||
              contains(err, "interrupted by signal 2 while meshing"))
      << err;
  EXPECT_FALSE(fs::exists(out));
  std::printf("SIGINT 0.3 s into loading: exit %d, %.2f s after the signal\n", WEXITSTATUS(status), seconds);
  fs::remove_all(dir);
}
