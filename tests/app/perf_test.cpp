// Issue 15's fixed costs, end to end: the on-disk pipeline cache changes no output byte, and a
// corrupt cache file is ignored with a note; run.json reports peak host and device memory.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "app/run_radiosity.h"

namespace fs = std::filesystem;
using apptest::readFile;

namespace {

struct Baked {
  int code = -1;
  std::string log;
  nlohmann::json run;
  std::string exr, png, csv, glb, ply;
};

// Bakes the small lit box into `out` with the cache in `cache` (env: extra variables).
Baked bake(const fs::path& scene, const fs::path& out, const fs::path& cache, const std::string& env = "") {
  Baked b;
  b.code = apptest::runRadiosity("bake " + scene.string() + " --out " + out.string() + " --quiet", &b.log,
                                 "XDG_CACHE_HOME=" + cache.string() + " " + env + " ");
  if (b.code != 0) return b;
  b.run = nlohmann::json::parse(readFile(out / "run.json"));
  b.exr = readFile(out / "radiance.exr"), b.png = readFile(out / "preview.png");
  b.csv = readFile(out / "surfaces.csv"), b.glb = readFile(out / "baked.glb"), b.ply = readFile(out / "baked.ply");
  return b;
}

void expectSameBytes(const Baked& a, const Baked& b, const std::string& what) {
  EXPECT_TRUE(a.exr == b.exr) << what << ": radiance.exr differs";
  EXPECT_TRUE(a.png == b.png) << what << ": preview.png differs";
  EXPECT_TRUE(a.csv == b.csv) << what << ": surfaces.csv differs";
  EXPECT_TRUE(a.glb == b.glb) << what << ": baked.glb differs";
  EXPECT_TRUE(a.ply == b.ply) << what << ": baked.ply differs";
}

}  // namespace

// A bake with no cache file writes one; a bake that finds it corrupt says so on stderr,
// compiles the pipelines again and replaces it; with the cache off none is read. Every one of
// them writes the same bytes (the outputs also written in parallel, in any order).
TEST(PipelineCache, CorruptFileIsIgnoredAndTheBakeGivesTheSameBytes) {
  const fs::path dir = apptest::freshDir("pcache", true), cache = dir / "xdg", scene = dir / "box.json";
  std::ofstream(scene) << apptest::kSmallLitBox;
  const Baked cold = bake(scene, dir / "cold", cache);
  ASSERT_EQ(cold.code, 0) << cold.log;
  EXPECT_EQ(cold.run["device"]["pipeline_cache"], "none");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(cache / "radiosity")) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u) << "one cache file per device and driver";
  EXPECT_EQ(files[0].extension(), ".bin");

  const Baked warm = bake(scene, dir / "warm", cache);
  ASSERT_EQ(warm.code, 0) << warm.log;
  EXPECT_EQ(warm.run["device"]["pipeline_cache"], "loaded");
  expectSameBytes(cold, warm, "warm cache");

  std::string bytes = readFile(files[0]);
  bytes[bytes.size() - 1] ^= 0x5a;  // in the driver's data, past both headers' fields
  std::ofstream(files[0], std::ios::binary | std::ios::trunc) << bytes;
  const Baked corrupt = bake(scene, dir / "corrupt", cache);
  ASSERT_EQ(corrupt.code, 0) << corrupt.log;
  EXPECT_NE(corrupt.log.find("note: pipeline cache " + files[0].string() + " ignored: checksum mismatch"),
            std::string::npos)
      << corrupt.log;
  EXPECT_EQ(corrupt.run["device"]["pipeline_cache"], "ignored: checksum mismatch (corrupt)");
  expectSameBytes(cold, corrupt, "corrupt cache");
  EXPECT_EQ(bake(scene, dir / "again", cache).run["device"]["pipeline_cache"], "loaded") << "replaced by a good file";

  const Baked off = bake(scene, dir / "off", cache, "RADIOSITY_PIPELINE_CACHE=0");
  ASSERT_EQ(off.code, 0) << off.log;
  EXPECT_EQ(off.run["device"]["pipeline_cache"], "off");
  expectSameBytes(cold, off, "cache off");
  fs::remove_all(dir);
}

// Peak memory in run.json bounds what the bake is known to have held: the device peak at least
// what the form-factor source holds at the end (the peak also counts the camera view and
// staging buffers), the host peak at least the rows kept (they live in host memory).
TEST(PeakMemory, RunJsonReportsPeaksThatBoundWhatTheBakeHeld) {
  const fs::path dir = apptest::freshDir("peakmem", true), scene = dir / "box.json";
  std::ofstream(scene) << apptest::kSmallLitBox;
  const Baked b = bake(scene, dir / "out", dir / "xdg");
  ASSERT_EQ(b.code, 0) << b.log;
  const auto& r = b.run["result"];
  ASSERT_TRUE(r.contains("peak_host_bytes") && r.contains("peak_device_bytes")) << r.dump();
  EXPECT_GE(r["peak_device_bytes"].get<uint64_t>(), r["device_bytes"].get<uint64_t>());
  EXPECT_GT(r["device_bytes"].get<uint64_t>(), 0u);
  EXPECT_GE(r["peak_host_bytes"].get<uint64_t>(), r["matrix_peak_bytes"].get<uint64_t>());
  EXPECT_GT(r["peak_host_bytes"].get<uint64_t>(), uint64_t(8) << 20) << "a process with Vulkan and Embree loaded";
  fs::remove_all(dir);
}
