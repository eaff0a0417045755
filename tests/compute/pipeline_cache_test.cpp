// compute/pipeline_cache.h: the on-disk pipeline cache. The file checks need no device; on the
// default device (lavapipe in CI) a corrupt or stale file is ignored with a note and replaced,
// and a valid one is loaded.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>

#include "context.h"
#include "ff_kernels.h"
#include "formfactor/hemicube.h"
#include "pipeline_cache.h"
#include "resources.h"

using namespace rad;
using namespace rad::vk;
namespace fs = std::filesystem;

namespace {

PipelineCacheKey someKey() {
  PipelineCacheKey k;
  k.vendorID = 0x10de, k.deviceID = 0x2330, k.driverVersion = 0x87654321;
  for (uint32_t i = 0; i < VK_UUID_SIZE; ++i) k.uuid[i] = uint8_t(i * 7 + 1);
  return k;
}

// What a driver's data starts with (VkPipelineCacheHeaderVersionOne), then a body.
std::vector<uint8_t> driverBlob(const PipelineCacheKey& k, size_t body) {
  std::vector<uint8_t> d(32 + body);
  const uint32_t head[4] = {32, VK_PIPELINE_CACHE_HEADER_VERSION_ONE, k.vendorID, k.deviceID};
  std::memcpy(d.data(), head, 16);
  std::memcpy(d.data() + 16, k.uuid, VK_UUID_SIZE);
  for (size_t i = 32; i < d.size(); ++i) d[i] = uint8_t(i * 31);
  return d;
}

std::string whyRejected(const PipelineCacheKey& k, const std::vector<uint8_t>& file) {
  std::string why;
  std::vector<uint8_t> data = decodePipelineCache(k, file, why);
  EXPECT_TRUE(data.empty());
  return why;
}

}  // namespace

TEST(PipelineCacheFile, RoundTripsTheDriverDataForItsKey) {
  const PipelineCacheKey k = someKey();
  const std::vector<uint8_t> blob = driverBlob(k, 1000);
  std::string why;
  EXPECT_EQ(decodePipelineCache(k, encodePipelineCache(k, blob), why), blob) << why;
  EXPECT_EQ(pipelineCacheFileName(k), "pipelines-10de-2330-87654321-01080f161d242b323940474e555c636a.bin");
}

// Each way a file can be wrong is refused, and says which: a bake then compiles as if there
// were no file (the driver is never handed bytes that fail a check).
TEST(PipelineCacheFile, RefusesCorruptTruncatedStaleAndForeignFiles) {
  const PipelineCacheKey k = someKey();
  const std::vector<uint8_t> good = encodePipelineCache(k, driverBlob(k, 1000));

  std::vector<uint8_t> flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  EXPECT_NE(whyRejected(k, flipped).find("checksum mismatch"), std::string::npos);

  std::vector<uint8_t> truncated(good.begin(), good.end() - 10);
  EXPECT_NE(whyRejected(k, truncated).find("truncated"), std::string::npos);
  EXPECT_NE(whyRejected(k, std::vector<uint8_t>(good.begin(), good.begin() + 20)).find("shorter than its header"),
            std::string::npos);

  std::vector<uint8_t> magic = good;
  magic[0] = 'X';
  EXPECT_NE(whyRejected(k, magic).find("bad magic"), std::string::npos);

  PipelineCacheKey newer = k;
  newer.driverVersion += 1;
  EXPECT_NE(whyRejected(newer, good).find("another driver version"), std::string::npos);
  PipelineCacheKey other = k;
  other.uuid[3] ^= 1;
  EXPECT_NE(whyRejected(other, good).find("another device"), std::string::npos);

  // Our header intact, the driver's inside naming another device.
  PipelineCacheKey foreign = k;
  foreign.deviceID = 1;
  EXPECT_NE(whyRejected(k, encodePipelineCache(k, driverBlob(foreign, 100))).find("driver's header"),
            std::string::npos);
}

// On the default device, in a cache directory of the test's own: no file, then the file the
// first context wrote, then a corrupt one (ignored with a note naming it, and replaced).
TEST(PipelineCacheDevice, CorruptFileIsIgnoredWithANoteAndReplaced) {
  const fs::path dir = fs::temp_directory_path() / ("radiosity_pcache_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ASSERT_EQ(::setenv("XDG_CACHE_HOME", dir.c_str(), 1), 0);
  ASSERT_EQ(::unsetenv("RADIOSITY_PIPELINE_CACHE"), 0);
  auto build = [](Context& ctx) {  // the fixed-point kernels' two pipelines
    Image items = createImage(ctx, VK_FORMAT_R32_UINT, 16, 16, 5, VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    FormFactorKernels k(ctx, 16, 8, 1, items.view, fixedPointWeights(16), Accumulation::FixedPoint, 1);
    savePipelineCache(ctx);
  };
  std::string path;
  {
    auto ctx = createContext("auto");
    EXPECT_EQ(ctx->pipelineCacheState, "none");
    path = ctx->pipelineCachePath;
    EXPECT_EQ(fs::path(path).parent_path(), dir / "radiosity");
    build(*ctx);
  }
  if (!fs::exists(path)) GTEST_SKIP() << "the driver keeps no pipeline cache data; nothing to load";
  {
    auto ctx = createContext("auto");
    EXPECT_EQ(ctx->pipelineCacheState, "loaded");
  }
  std::vector<uint8_t> bytes;
  {
    std::ifstream f(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  bytes[bytes.size() - 5] ^= 0xff;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  testing::internal::CaptureStderr();
  {
    auto ctx = createContext("auto");
    EXPECT_EQ(ctx->pipelineCacheState, "ignored: checksum mismatch (corrupt)");
    build(*ctx);
  }
  const std::string note = testing::internal::GetCapturedStderr();
  EXPECT_NE(note.find("note: pipeline cache " + path + " ignored: checksum mismatch"), std::string::npos) << note;
  EXPECT_EQ(createContext("auto")->pipelineCacheState, "loaded");  // replaced by a good one

  ASSERT_EQ(::setenv("RADIOSITY_PIPELINE_CACHE", "0", 1), 0);
  EXPECT_EQ(createContext("auto")->pipelineCacheState, "off");
  ::unsetenv("RADIOSITY_PIPELINE_CACHE");
  ::unsetenv("XDG_CACHE_HOME");
  fs::remove_all(dir);
}
