// A VkPipelineCache kept on disk between runs, so a second bake skips shader compilation (on
// an H100 the first run spent 0.1 s compiling pipelines). The file lives in
// $XDG_CACHE_HOME/radiosity (else ~/.cache/radiosity), one per device and driver:
// pipelines-VENDOR-DEVICE-DRIVERVERSION-UUID.bin. It starts with a header of our own (magic,
// version, the same four keys, payload size, FNV-1a checksum of the payload), then the driver's
// data, whose own header must name the same vendor, device and cache UUID. A file that fails
// any check is ignored with a note on stderr (the bake compiles as if there were none) and
// replaced after the pipelines are built, atomically (written beside it, renamed into place).
// RADIOSITY_PIPELINE_CACHE=0 turns it off.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace rad::vk {

struct Context;

// What the driver's cache data must match, from VkPhysicalDeviceProperties.
struct PipelineCacheKey {
  uint32_t vendorID = 0, deviceID = 0, driverVersion = 0;
  uint8_t uuid[VK_UUID_SIZE] = {};
};
PipelineCacheKey pipelineCacheKey(const VkPhysicalDeviceProperties& props);

// The directory ("" when neither XDG_CACHE_HOME nor HOME is set) and the file for a key.
std::string pipelineCacheDirectory();
std::string pipelineCacheFileName(const PipelineCacheKey& key);

// A cache file's bytes: our header then the driver's data.
std::vector<uint8_t> encodePipelineCache(const PipelineCacheKey& key, const std::vector<uint8_t>& driverData);
// The driver's data when `file` is a valid cache for `key`; otherwise empty, with `why` saying
// what was wrong ("bad magic", "checksum mismatch", "made by another driver version", ...).
std::vector<uint8_t> decodePipelineCache(const PipelineCacheKey& key, const std::vector<uint8_t>& file,
                                         std::string& why);

// Creates ctx.pipelineCache, seeded from the file when it is valid; sets ctx.pipelineCacheState
// ("off", "none", "loaded", "ignored: WHY"). Never throws for a bad file.
void openPipelineCache(Context& ctx);
// Writes the cache file when the driver's data changed since it was loaded (a note on stderr,
// and no error, when it cannot be written). Call after the pipelines are built.
void savePipelineCache(Context& ctx);

}  // namespace rad::vk
