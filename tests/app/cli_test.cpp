// The bake command's flags: "--x v" and "--x=v" are the same; --quiet prints nothing on
// success; a bad flag value blames the flag, not the scene file; run.json records the command
// line, the start time (UTC) and the inputs' absolute paths.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "app/run_radiosity.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json runJson(const fs::path& dir) { return json::parse(std::ifstream(dir / "run.json")); }

struct Fixture {
  fs::path dir = apptest::freshDir("cli", true);
  std::string scene = (dir / "s.json").string();
  Fixture() { std::ofstream(scene) << apptest::kSmallLitBox; }
  ~Fixture() { fs::remove_all(dir); }
};

}  // namespace

TEST(Cli, FlagsTakeTheirValueEitherWay) {
  Fixture f;
  const std::string a = (f.dir / "a").string(), b = (f.dir / "b").string();
  std::string log;
  ASSERT_EQ(apptest::runRadiosity("bake " + f.scene + " --quiet --tolerance 0.02 --samples 2 --form-factors hybrid "
                                  "--set solver.seed=3 --out " + a, &log), 0) << log;
  ASSERT_EQ(apptest::runRadiosity("bake " + f.scene + " --quiet --tolerance=0.02 --samples=2 --form-factors=hybrid "
                                  "--set=solver.seed=3 --out=" + b, &log), 0) << log;
  const json ra = runJson(a), rb = runJson(b);
  EXPECT_EQ(ra["settings"], rb["settings"]);
  EXPECT_EQ(ra["settings"]["solver"]["tolerance"], 0.02);
  EXPECT_EQ(ra["settings"]["solver"]["hemicube_samples"], 2);
  EXPECT_EQ(ra["settings"]["solver"]["form_factors"], "hybrid");
  EXPECT_EQ(ra["settings"]["solver"]["seed"], 3);
  EXPECT_EQ(apptest::readFile(fs::path(a) / "surfaces.csv"), apptest::readFile(fs::path(b) / "surfaces.csv"));
}

TEST(Cli, QuietPrintsNothingOnSuccess) {
  Fixture f;
  std::string log;
  ASSERT_EQ(apptest::runRadiosity("bake " + f.scene + " --quiet --out " + (f.dir / "q").string(), &log), 0);
  EXPECT_EQ(log, "");
  // Not quiet, the same bake says what it did.
  ASSERT_EQ(apptest::runRadiosity("bake " + f.scene + " --out " + (f.dir / "v").string(), &log), 0);
  EXPECT_NE(log.find("results in"), std::string::npos) << log;
}

TEST(Cli, ABadFlagValueNamesTheFlagNotTheSceneFile) {
  Fixture f;
  struct Case {
    std::string args, flag;
  };
  const std::vector<Case> cases = {
      {"--hemicube 7", "--hemicube: /solver/hemicube_resolution: expected an even integer"},
      {"--hemicube=abc", "--hemicube: /solver/hemicube_resolution"},
      {"--tolerance 2", "--tolerance: /solver/tolerance"},
      {"--form-factors bogus", "--form-factors: /solver/form_factors"},
      {"--samples 0", "--samples: /solver/hemicube_samples"},
      {"--set solver.patch_size=-1", "--set solver.patch_size: /solver/patch_size"},
      {"--set solver.nope=1", "--set solver.nope: /solver/nope: unknown key 'nope'"},
  };
  for (const Case& c : cases) {
    std::string log;
    EXPECT_EQ(apptest::runRadiosity("bake " + f.scene + " --quiet " + c.args + " --out " + (f.dir / "o").string(), &log), 2)
        << c.args << ": " << log;
    EXPECT_NE(log.find("radiosity: " + c.flag), std::string::npos) << c.args << ": " << log;
    EXPECT_EQ(log.find(f.scene), std::string::npos) << c.args << ": blames the scene file: " << log;
  }
}

TEST(Cli, RunJsonRecordsTheCommandLineStartTimeAndAbsoluteInputs) {
  Fixture f;
  const fs::path cwd = fs::current_path();
  fs::current_path(f.dir);  // a relative scene path, to see it made absolute
  std::string log;
  const int rc = apptest::runRadiosity("bake s.json --quiet --max-shots=5 --out r", &log);
  fs::current_path(cwd);
  ASSERT_EQ(rc, 0) << log;
  const json r = runJson(f.dir / "r");
  EXPECT_EQ(r["command_line"], "radiosity bake s.json --quiet --max-shots=5 --out r");
  EXPECT_TRUE(std::regex_match(r["start_time_utc"].get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")))
      << r["start_time_utc"];
  ASSERT_EQ(r["input_files"].size(), 1u);
  EXPECT_EQ(r["input_files"][0], f.scene);  // freshDir is absolute
  EXPECT_TRUE(r["resumed_from"].is_null());
}
