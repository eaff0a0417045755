// Reading inputs (base/input_file.h), the output directory as a set (output/output_set.h), and
// the solver's and diagnostics' refusals of nonsense (issue 12). Each test says what it expects.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/error.h"
#include "base/input_file.h"
#include "base/stop.h"
#include "formfactor/form_factors.h"
#include "mesh/diagnostics.h"
#include "mesh/geometry.h"
#include "output/mesh_export.h"
#include "output/output_set.h"
#include "scene/scene.h"
#include "solve/progressive.h"

namespace fs = std::filesystem;
using namespace rad;

namespace {

fs::path freshDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("radiosity_input_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string errorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

const char* kRoom = R"({
  "materials": {"white": {"reflectance": [0.5, 0.5, 0.5]}, "light": {"reflectance": [0, 0, 0], "emission": [1, 1, 1]}},
  "surfaces": [
    {"name": "floor", "material": "white", "polygon": [[0,0,0],[0,0,1],[1,0,1],[1,0,0]]},
    {"name": "lamp", "material": "light", "polygon": [[0,1,0],[1,1,0],[1,1,1],[0,1,1]]}],
  "solver": {"patch_size": 0.5, "element_size": 0.5}})";

}  // namespace

TEST(InputFile, ReadsARegularFileWhole) {
  fs::path d = freshDir("regular");
  std::ofstream(d / "a.txt") << "hello\nworld";
  EXPECT_EQ(readInputFile((d / "a.txt").string()), "hello\nworld");
  std::ofstream(d / "empty.txt").close();
  EXPECT_EQ(readInputFile((d / "empty.txt").string()), "");
  fs::remove_all(d);
}

TEST(InputFile, RefusesEveryKindOfSpecialFileAtOnceNamingIt) {
  fs::path d = freshDir("special");
  ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0644), 0);
  EXPECT_EQ(errorOf([&] { readInputFile((d / "fifo").string()); }),
            (d / "fifo").string() +
                ": cannot read file: it is a FIFO (named pipe), not a regular file (inputs are read only from regular "
                "files)");
  EXPECT_NE(errorOf([] { readInputFile("/dev/zero"); }).find("/dev/zero: cannot read file: it is a character device"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { readInputFile(d.string()); }).find("it is a directory, not a regular file"), std::string::npos);
  // A socket cannot be opened at all (ENXIO): refused by open, with its errno text.
  int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::string sock = (d / "sock").string();
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", sock.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_NE(errorOf([&] { readInputFile(sock); }).find(sock + ": cannot read file: "), std::string::npos);
  ::close(fd);
  // With a location, as the OBJ importer reports it.
  EXPECT_EQ(errorOf([&] { readInputFile((d / "fifo").string(), "s.json: /surfaces/0/mesh/file: ", "pipe.obj"); })
                .rfind("s.json: /surfaces/0/mesh/file: cannot read 'pipe.obj': it is a FIFO", 0),
            0u);
  fs::remove_all(d);
}

TEST(InputFile, RefusesAFileOverTheLimitBeforeReadingIt) {
  fs::path d = freshDir("limit");
  std::ofstream(d / "big.txt") << std::string(1000, 'x');
  EXPECT_EQ(errorOf([&] { readInputFile((d / "big.txt").string(), "", "", 999); }),
            (d / "big.txt").string() + ": cannot read file: it is 1000 bytes, more than the 999 bytes an input file may have");
  EXPECT_EQ(readInputFile((d / "big.txt").string(), "", "", 1000).size(), 1000u);
  EXPECT_EQ(kMaxInputBytes, uint64_t(1) << 30);  // what docs/scene-format.md states
  fs::remove_all(d);
}

TEST(OutputSetTest, TheLockRefusesASecondHolderNamingThePid) {
  fs::path d = freshDir("lock");
  OutputSet first((d / "out").string());
  std::string e = errorOf([&] { OutputSet second((d / "out").string()); });
  EXPECT_NE(e.find("another bake (pid " + std::to_string(::getpid()) + ") is writing into this output directory"),
            std::string::npos)
      << e;
  EXPECT_EQ(lockOwner((d / ".out.lock").string()), long(::getpid()));
  fs::remove_all(d);
}

TEST(OutputSetTest, CommitReplacesTheSetAndKeepsOtherFiles) {
  fs::path d = freshDir("swap");
  fs::path out = d / "out";
  fs::create_directories(out / "sub");
  std::ofstream(out / "run.json") << "old";
  std::ofstream(out / "audit.json") << "kept";
  std::ofstream(out / "sub" / "x") << "deep";
  {
    OutputSet set(out.string());
    std::ofstream(set.stagePath("run.json")) << "new";
    std::ofstream(set.stagePath("surfaces.csv")) << "csv";
    EXPECT_EQ(slurp(out / "run.json"), "old");  // nothing changes before commit
    EXPECT_FALSE(fs::exists(out / "surfaces.csv"));
    set.commit();
  }
  EXPECT_EQ(slurp(out / "run.json"), "new");
  EXPECT_EQ(slurp(out / "surfaces.csv"), "csv");
  EXPECT_EQ(slurp(out / "audit.json"), "kept");
  EXPECT_EQ(slurp(out / "sub" / "x"), "deep");
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(d)) entries += e.path().filename() != ".out.lock";
  EXPECT_EQ(entries, 1u);  // only out/: no stage, no old set left
  fs::remove_all(d);
}

TEST(OutputSetTest, AnEarlierRunsOutputThatThisOneDidNotWriteGoes) {
  fs::path d = freshDir("owned");
  fs::path out = d / "out";
  fs::create_directories(out);
  std::ofstream(out / "lightmap.exr") << "stale";  // an earlier --lightmap bake's
  std::ofstream(out / "notes.txt") << "mine";      // the user's own
  {
    OutputSet set(out.string());
    std::ofstream(set.stagePath("run.json")) << "new";
    set.commit({"run.json", "lightmap.exr"});
  }
  EXPECT_EQ(slurp(out / "run.json"), "new");
  EXPECT_FALSE(fs::exists(out / "lightmap.exr"));
  EXPECT_EQ(slurp(out / "notes.txt"), "mine");
  fs::remove_all(d);
}

TEST(OutputSetTest, WithoutCommitNothingChangesAndNothingIsLeft) {
  fs::path d = freshDir("abandon");
  fs::path out = d / "out";
  fs::create_directories(out);
  std::ofstream(out / "run.json") << "old";
  {
    OutputSet set(out.string());
    std::ofstream(set.stagePath("run.json")) << "half";
  }
  EXPECT_EQ(slurp(out / "run.json"), "old");
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_TRUE(e.path().filename() == "out" || e.path().filename() == ".out.lock") << e.path();
  // A stage a killed bake left is removed by the next one that takes the lock.
  fs::create_directories(d / ".out.tmp-STALE1");
  { OutputSet set(out.string()); }
  EXPECT_FALSE(fs::exists(d / ".out.tmp-STALE1"));
  fs::remove_all(d);
}

TEST(OutputSetTest, AnInputAtAnOutputPathIsRefused) {
  fs::path d = freshDir("inout");
  fs::create_directories(d / "out");
  std::ofstream(d / "out" / "run.json") << "{}";
  OutputSet set((d / "out").string());
  std::string e = errorOf([&] { set.checkInputs({(d / "out" / "." / "run.json").string()}, {"run.json"}); });
  EXPECT_NE(e.find("this input is also the output"), std::string::npos) << e;
  fs::create_hard_link(d / "out" / "run.json", d / "linked.json");  // the same file by another name
  EXPECT_NE(errorOf([&] { set.checkInputs({(d / "linked.json").string()}, {"run.json"}); }), "");
  EXPECT_EQ(errorOf([&] { set.checkInputs({(d / "linked.json").string()}, {"surfaces.csv"}); }), "");
  fs::remove_all(d);
}

TEST(OutputSetTest, TheCurrentDirectoryAndFilesAreNotOutputDirectories) {
  fs::path d = freshDir("cwd");
  std::ofstream(d / "file") << "x";
  EXPECT_NE(errorOf([&] { OutputSet set((d / "file").string()); }).find("it exists and is not a directory"),
            std::string::npos);
  fs::path was = fs::current_path();
  fs::current_path(d);
  EXPECT_NE(errorOf([] { OutputSet set("."); }).find("the current directory"), std::string::npos);
  fs::current_path(was);
  fs::remove_all(d);
}

namespace {

// Rows of NaN: what a broken source would give. The solver must refuse, not "converge".
class NanSource final : public FormFactorSource {
 public:
  explicit NanSource(const Geometry& g) : g_(g) {}
  std::string name() const override { return "nan"; }
  size_t preferredBatch() const override { return 1; }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) override {
    for (size_t s = 0; s < shooters.size(); ++s) {
      rows[s].element.assign(1, 0);
      rows[s].factor.assign(1, NAN);
      ++rows_;
    }
  }
  uint64_t rowsComputed() const override { return rows_; }

 private:
  const Geometry& g_;
  uint64_t rows_ = 0;
};

}  // namespace

TEST(NonFiniteRadiosity, IsAnErrorNamingTheShotAndTheSurfaces) {
  Scene scene = parseScene(kRoom, "room.json");
  Geometry g = buildGeometry(scene);
  NanSource source(g);
  ProgressiveSolver solver(scene, g, source, SolveOptions{});
  std::string e = errorOf([&] { solver.solve(); });
  EXPECT_NE(e.find("room.json: shot 1 (patch "), std::string::npos) << e;
  EXPECT_NE(e.find("of surface 'lamp' /surfaces/1) made the radiosity of element 0 of surface 'floor' /surfaces/0"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("not finite or beyond the 3.4e38"), std::string::npos) << e;
}

TEST(Diagnostics, EmissionLimitIsCheckedWhereBakeAndAuditBothLook) {
  std::string text = kRoom;
  text.replace(text.find("\"emission\": [1, 1, 1]"), 21, "\"emission\": [1, 1e31, 1]");
  Scene scene = parseScene(text, "room.json");
  EXPECT_EQ(errorOf([&] { checkRepresentable(scene); }),
            "room.json: /materials/light/emission/1: expected an emission of at most 1e+30 W/m^2: the outputs hold "
            "radiance as 32-bit floats (at most 3.4e38) and interreflection and area sums multiply it; got 1e+31");
  text.replace(text.find("1e31"), 4, "1e30");
  EXPECT_EQ(errorOf([&] { checkRepresentable(parseScene(text, "room.json")); }), "");
}

TEST(Diagnostics, DuplicateSurfacesAreCountedOnceEach) {
  // 30 copies of one polygon: 29 are duplicates; 20 are listed, "... and 9 more" (it said the
  // number of pairs, 415).
  nlohmann::json s = nlohmann::json::parse(kRoom);
  for (int i = 0; i < 29; ++i) s["surfaces"].push_back(s["surfaces"][0]);
  for (size_t i = 0; i < s["surfaces"].size(); ++i) s["surfaces"][i]["name"] = "s" + std::to_string(i);
  std::vector<std::string> w = sceneWarnings(parseScene(s.dump(), "dup.json"));
  size_t listed = 0;
  bool more = false;
  for (const std::string& line : w) {
    listed += line.find(" duplicates ") != std::string::npos;
    more = more || line == "dup.json: ... and 9 more duplicate surfaces";
  }
  EXPECT_EQ(listed, 20u);
  EXPECT_TRUE(more) << ::testing::PrintToString(w);
}

TEST(Slivers, ATriangleWithAMicroradianCornerIsASliverNotAFold) {
  // Angle 1e-6 rad at vertex 0, area over longest edge squared 5e-7: above the zero-area rule
  // (1e-12), so accepted; sceneWarnings calls it a sliver (below 1e-3).
  nlohmann::json s = nlohmann::json::parse(kRoom);
  s["surfaces"].push_back({{"name", "sliver"}, {"material", "white"},
                           {"polygon", {{0, 0.5, 0}, {1, 0.5, 0}, {1, 0.5, -1e-6}}}});
  Scene scene;
  EXPECT_EQ(errorOf([&] { scene = parseScene(s.dump(), "sliver.json"); }), "");
  bool sliver = false;
  for (const std::string& line : sceneWarnings(scene)) sliver = sliver || line.find("is a sliver") != std::string::npos;
  EXPECT_TRUE(sliver);
}

TEST(StopRequest, LoadingAndMeshingPollIt) {
  // A signal handler sets stopRequest(); the per-surface loops of loading and meshing throw
  // Interrupted (exit 1, nothing written) instead of running to the end.
  Scene scene = parseScene(kRoom, "room.json");
  stopRequest().store(2);
  std::string loading = errorOf([] { parseScene(kRoom, "room.json"); });
  std::string meshing = errorOf([&] { buildGeometry(scene); });
  stopRequest().store(0);
  EXPECT_EQ(loading, "interrupted by signal 2 while loading the scene; no outputs were written (earlier ones are as "
                     "they were)");
  EXPECT_EQ(meshing.rfind("interrupted by signal 2 while meshing", 0), 0u) << meshing;
  EXPECT_EQ(errorOf([&] { buildGeometry(scene); }), "");
}

TEST(OutputErrors, AFullDiskAtThePlyNamesTheFileAndTheErrno) {
  // The temporary file is a link to /dev/full, which fails every write with ENOSPC, as a full
  // disk does. It said only "cannot write".
  fs::path d = freshDir("full");
  Scene scene = parseScene(kRoom, "room.json");
  Geometry g = buildGeometry(scene);
  std::vector<glm::dvec3> radiance(g.vertices.size(), glm::dvec3(1.0));
  for (const char* name : {"baked.ply", "baked.glb"}) {
    AtomicFile file((d / name).string());
    fs::create_symlink("/dev/full", file.tmpPath());
    std::string e = errorOf([&] {
      if (std::string(name) == "baked.ply") writePly(file, g, radiance);
      else writeGlb(file, scene, g, radiance, ToneMap{});
    });
    EXPECT_EQ(e, file.path() + ": cannot write: No space left on device") << name;
  }
  fs::remove_all(d);
}
