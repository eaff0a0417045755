// `radiosity audit` end to end on the default device: the Cornell box's item buffers agree with
// Embree's first hits, a near-plane leak built on purpose is caught, and bad usage exits 2.
#include <gtest/gtest.h>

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

int run(const std::string& args, std::string* out = nullptr) { return apptest::runRadiosity(args, out); }

fs::path tempDir(const std::string& name) { return apptest::freshDir("audit_" + name); }

}  // namespace

TEST(Audit, CornellBoxRasterAgreesWithEmbreeAtR128) {
  // 64 shooters' hemicubes at R = 128 against one Embree ray per pixel centre: under 0.5% of
  // the form-factor weight may disagree. What does disagree is almost all "neighbour": a
  // pixel centre within the rasterizer's sub-pixel precision of an edge between two elements
  // of one surface, which moves weight between neighbours and loses none.
  fs::path out = tempDir("cornell");
  std::string log;
  ASSERT_EQ(run("audit " + std::string(RADIOSITY_SCENES_DIR) + "/cornell_box.json --hemicube 128 --quiet " +
                    "--fail-above 0.001 --out " + out.string(),
                &log),
            0)
      << log;
  EXPECT_NE(log.find("passed: "), std::string::npos) << log;
  nlohmann::json a = nlohmann::json::parse(std::ifstream(out / "audit.json"));
  const auto& c = a["counts"];
  EXPECT_EQ(c["shooters"].get<int>(), 64);
  EXPECT_EQ(c["hemicubes"].get<int>(), 64);
  EXPECT_EQ(c["pixels"].get<uint64_t>(), 64ull * 3 * 128 * 128) << "top face R^2, four half sides R^2/2";
  EXPECT_EQ(a["hemicube"]["resolution"].get<int>(), 128);
  double weight = a["weight_mismatch"].get<double>(), pixels = a["pixel_mismatch"].get<double>();
  std::printf("cornell audit: %.4f%% of pixels, %.4f%% of form-factor weight mismatched\n", 100 * pixels,
              100 * weight);
  EXPECT_LT(weight, 0.005);
  EXPECT_GE(weight, 0.0);
  // The kinds add up to the mismatched pixels; the worst list is sorted and names surfaces.
  uint64_t sum = 0;
  double kindWeight = 0.0;
  for (auto& [kind, v] : a["kinds"].items()) {
    sum += v["pixels"].get<uint64_t>();
    kindWeight += v["weight_fraction"].get<double>();
  }
  EXPECT_EQ(sum, c["mismatched_pixels"].get<uint64_t>());
  EXPECT_NEAR(kindWeight, weight, 1e-9);
  ASSERT_EQ(a["worst"].size(), 10u);
  for (size_t k = 1; k < a["worst"].size(); ++k)
    EXPECT_GE(a["worst"][k - 1]["weight_mismatch"].get<double>(), a["worst"][k]["weight_mismatch"].get<double>());
  EXPECT_FALSE(a["worst"][0]["surface"].get<std::string>().empty());
  EXPECT_EQ(a["shooters"].size(), 64u);
  fs::remove_all(out);
}

TEST(Audit, CatchesAPolygonInsideTheNearPlane) {
  // A down-facing square hovering just above a floor, between each floor hemicube's eye
  // (1e-5 x the scene diagonal up) and its near plane (1e-6 x the diagonal further): the
  // raster clips it away and sees the sky, the rays hit it. The audit must report most of
  // the weight as mismatched, of kind near_plane: the Cornell threshold above can fail.
  fs::path dir = tempDir("nearplane");
  fs::create_directories(dir);
  const double diag = std::sqrt(3.0 * 3.0 * 2.0), eye = 1e-5 * diag, z = eye + 0.3e-6 * diag;
  // The emission is only there because the audit, like the bake, refuses a scene without light.
  std::ofstream(dir / "near.json") << R"({"materials": {"w": {"reflectance": [0.5, 0.5, 0.5], "emission": [1, 1, 1]}},
    "surfaces": [{"name": "floor", "material": "w", "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]},
                 {"name": "lid", "material": "w", "polygon": [[-1,-1,)"
                                   << z << "],[-1,2," << z << "],[2,2," << z << "],[2,-1," << z << R"(]]}],
    "solver": {"patch_size": 1, "element_size": 0.5, "hemicube_resolution": 32}})";
  std::string log;
  ASSERT_EQ(run("audit " + (dir / "near.json").string() + " --shooters 10 --quiet --out " + dir.string(), &log), 0)
      << log;
  nlohmann::json a = nlohmann::json::parse(std::ifstream(dir / "audit.json"));
  ASSERT_EQ(a["shooters"].size(), 10u) << "the floor's patch and the lid's nine";
  const nlohmann::json& floor = a["shooters"][0];
  ASSERT_EQ(floor["surface"], "floor");
  std::printf("near-plane leak: floor shooter %.1f%% of its weight mismatched, %.1f%% near_plane\n",
              100 * floor["weight_mismatch"].get<double>(),
              100 * floor["kinds"]["near_plane"]["weight_fraction"].get<double>());
  EXPECT_GT(floor["weight_mismatch"].get<double>(), 0.5);
  EXPECT_GT(floor["kinds"]["near_plane"]["weight_fraction"].get<double>(), 0.5);
  EXPECT_GT(a["weight_mismatch"].get<double>(), 0.005);
  EXPECT_EQ(a["passed"], true) << "no pass mark given";
  // With a pass mark of 0.1% the same audit fails: exit 1, audit.json still written.
  fs::remove(dir / "audit.json");
  EXPECT_EQ(run("audit " + (dir / "near.json").string() + " --shooters 10 --quiet --fail-above 0.001 --out " +
                    dir.string(),
                &log),
            1)
      << log;
  EXPECT_NE(log.find("audit failed"), std::string::npos) << log;
  nlohmann::json failed = nlohmann::json::parse(std::ifstream(dir / "audit.json"));
  EXPECT_EQ(failed["passed"], false);
  EXPECT_GT(failed["weight_mismatch_not_neighbour"].get<double>(), 0.001);
  EXPECT_EQ(failed["fail_above"].get<double>(), 0.001);
  fs::remove_all(dir);
}

TEST(Audit, UsageAndHelp) {
  std::string log;
  EXPECT_EQ(run("audit --help", &log), 0);
  for (const char* flag : {"--shooters", "--worst", "--device", "--out", "--hemicube", "--patch-size",
                           "--element-size", "--seed", "--set", "--fail-above", "--quiet", "--help"})
    EXPECT_NE(log.find(flag), std::string::npos) << flag;
  EXPECT_EQ(run("audit", &log), 2);
  EXPECT_EQ(run("audit --no-such-flag x.json", &log), 2);
  EXPECT_EQ(run("audit " + std::string(RADIOSITY_SCENES_DIR) + "/cornell_box.json --shooters 0", &log), 2);
  EXPECT_NE(log.find("--shooters"), std::string::npos) << log;
  for (const char* bad : {"2", "-0.1", "x", "nan"}) {
    EXPECT_EQ(run("audit " + std::string(RADIOSITY_SCENES_DIR) + "/cornell_box.json --fail-above " + bad, &log), 2)
        << bad;
    EXPECT_NE(log.find("--fail-above"), std::string::npos) << log;
  }
  EXPECT_EQ(run("audit /no/such/scene.json", &log), 2);
  EXPECT_EQ(run("--help", &log), 0);
  EXPECT_NE(log.find("radiosity audit"), std::string::npos) << log;
}

TEST(Audit, RefusesExactlyWhatBakeRefuses) {
  // The audit starts with the bake's own first step (prepare, solver/app/bake.h), so a scene
  // the bake refuses before solving is refused by the audit with the same message.
  fs::path dir = tempDir("refuses");
  fs::create_directories(dir);
  const std::string square = R"("polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]])";
  const std::pair<const char*, std::string> scenes[] = {
      {"dark", R"({"materials": {"w": {"reflectance": [0.5, 0.5, 0.5]}},
                  "surfaces": [{"name": "floor", "material": "w", )" + square + "}]}"},
      {"huge_mesh", R"({"materials": {"e": {"reflectance": [0.5, 0.5, 0.5], "emission": [1, 1, 1]}},
                       "surfaces": [{"name": "floor", "material": "e", )" + square + R"(}],
                       "solver": {"patch_size": 1, "element_size": 1e-7}})"},
      {"far", R"({"materials": {"e": {"reflectance": [0.5, 0.5, 0.5], "emission": [1, 1, 1]}},
                 "surfaces": [{"name": "floor", "material": "e",
                               "polygon": [[0,0,0],[1e31,0,0],[1e31,1e31,0],[0,1e31,0]]}]})"}};
  for (const auto& [name, text] : scenes) {
    const fs::path scene = dir / (std::string(name) + ".json");
    std::ofstream(scene) << text;
    std::string bakeLog, auditLog;
    EXPECT_EQ(run("bake " + scene.string() + " --quiet --out " + (dir / "bake").string(), &bakeLog), 2) << name;
    EXPECT_EQ(run("audit " + scene.string() + " --quiet --out " + (dir / "audit").string(), &auditLog), 2) << name;
    EXPECT_FALSE(bakeLog.empty()) << name;
    EXPECT_EQ(auditLog, bakeLog) << name;
  }
  fs::remove_all(dir);
}
