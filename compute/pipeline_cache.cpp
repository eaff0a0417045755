#include "pipeline_cache.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "context.h"
#include "output/output.h"
#include "vk_check.h"

namespace rad::vk {

namespace {

constexpr char kMagic[8] = {'R', 'A', 'D', 'P', 'C', 'A', 'C', 'H'};
constexpr uint32_t kVersion = 1;

// Our header, written field by field (little-endian hosts only, like the driver's data).
struct Header {
  char magic[8];
  uint32_t version, vendorID, deviceID, driverVersion;
  uint8_t uuid[VK_UUID_SIZE];
  uint64_t payloadBytes, checksum;
};
static_assert(sizeof(Header) == 56, "the cache header is packed as written");

uint64_t fnv1a(const uint8_t* p, size_t n) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

uint32_t readU32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

std::vector<uint8_t> reject(std::string& why, std::string what) {
  why = std::move(what);
  return {};
}

bool envDisabled() {
  const char* e = std::getenv("RADIOSITY_PIPELINE_CACHE");
  return e && (std::strcmp(e, "0") == 0 || std::strcmp(e, "off") == 0);
}

std::vector<uint8_t> readAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return {};
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::vector<uint8_t> driverData(const Context& ctx) {
  size_t n = 0;
  VK_CHECK(vkGetPipelineCacheData(ctx.device, ctx.pipelineCache, &n, nullptr));
  std::vector<uint8_t> data(n);
  VK_CHECK(vkGetPipelineCacheData(ctx.device, ctx.pipelineCache, &n, data.data()));
  data.resize(n);
  return data;
}

}  // namespace

PipelineCacheKey pipelineCacheKey(const VkPhysicalDeviceProperties& props) {
  PipelineCacheKey k;
  k.vendorID = props.vendorID;
  k.deviceID = props.deviceID;
  k.driverVersion = props.driverVersion;
  std::memcpy(k.uuid, props.pipelineCacheUUID, VK_UUID_SIZE);
  return k;
}

std::string pipelineCacheDirectory() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && *xdg == '/') return std::string(xdg) + "/radiosity";  // the spec: relative ones are ignored
  const char* home = std::getenv("HOME");
  return home && *home ? std::string(home) + "/.cache/radiosity" : std::string();
}

std::string pipelineCacheFileName(const PipelineCacheKey& key) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "pipelines-%04x-%04x-%08x-", key.vendorID, key.deviceID, key.driverVersion);
  std::string name = buf;
  for (uint8_t b : key.uuid) {
    std::snprintf(buf, sizeof buf, "%02x", b);
    name += buf;
  }
  return name + ".bin";
}

std::vector<uint8_t> encodePipelineCache(const PipelineCacheKey& key, const std::vector<uint8_t>& data) {
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.version = kVersion;
  h.vendorID = key.vendorID, h.deviceID = key.deviceID, h.driverVersion = key.driverVersion;
  std::memcpy(h.uuid, key.uuid, VK_UUID_SIZE);
  h.payloadBytes = data.size();
  h.checksum = fnv1a(data.data(), data.size());
  std::vector<uint8_t> out(sizeof h + data.size());
  std::memcpy(out.data(), &h, sizeof h);
  if (!data.empty()) std::memcpy(out.data() + sizeof h, data.data(), data.size());
  return out;
}

std::vector<uint8_t> decodePipelineCache(const PipelineCacheKey& key, const std::vector<uint8_t>& file,
                                         std::string& why) {
  Header h{};
  if (file.size() < sizeof h) return reject(why, "shorter than its header (" + std::to_string(file.size()) + " bytes)");
  std::memcpy(&h, file.data(), sizeof h);
  if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) return reject(why, "not a radiosity pipeline cache (bad magic)");
  if (h.version != kVersion) return reject(why, "format version " + std::to_string(h.version) + ", expected 1");
  if (h.vendorID != key.vendorID || h.deviceID != key.deviceID || std::memcmp(h.uuid, key.uuid, VK_UUID_SIZE) != 0)
    return reject(why, "made for another device");
  if (h.driverVersion != key.driverVersion) return reject(why, "made by another driver version");
  if (h.payloadBytes != file.size() - sizeof h)
    return reject(why, "truncated or padded (" + std::to_string(file.size() - sizeof h) +
                           " bytes of data, the header says " + std::to_string(h.payloadBytes) + ")");
  const uint8_t* p = file.data() + sizeof h;
  if (fnv1a(p, h.payloadBytes) != h.checksum) return reject(why, "checksum mismatch (corrupt)");
  // The driver's own header (VkPipelineCacheHeaderVersionOne): length, version, vendor, device, UUID.
  if (h.payloadBytes < 32 || readU32(p) < 32 || readU32(p + 4) != VK_PIPELINE_CACHE_HEADER_VERSION_ONE ||
      readU32(p + 8) != key.vendorID || readU32(p + 12) != key.deviceID ||
      std::memcmp(p + 16, key.uuid, VK_UUID_SIZE) != 0)
    return reject(why, "the driver's header inside does not match this device");
  return {p, p + h.payloadBytes};
}

void openPipelineCache(Context& ctx) {
  std::vector<uint8_t> seed;
  if (envDisabled()) {
    ctx.pipelineCacheState = "off";
  } else if (std::string dir = pipelineCacheDirectory(); dir.empty()) {
    ctx.pipelineCacheState = "off: neither XDG_CACHE_HOME nor HOME is set";
  } else {
    const PipelineCacheKey key = pipelineCacheKey(ctx.props);
    ctx.pipelineCachePath = dir + "/" + pipelineCacheFileName(key);
    std::error_code ec;
    if (!std::filesystem::exists(ctx.pipelineCachePath, ec)) {
      ctx.pipelineCacheState = "none";
    } else {
      std::string why;
      seed = decodePipelineCache(key, readAll(ctx.pipelineCachePath), why);
      ctx.pipelineCacheState = seed.empty() ? "ignored: " + why : "loaded";
      if (seed.empty())
        std::fprintf(stderr, "note: pipeline cache %s ignored: %s; compiling the pipelines again\n",
                     ctx.pipelineCachePath.c_str(), why.c_str());
    }
  }
  VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  ci.initialDataSize = seed.size();
  ci.pInitialData = seed.empty() ? nullptr : seed.data();
  VkResult r = vkCreatePipelineCache(ctx.device, &ci, nullptr, &ctx.pipelineCache);
  if (r != VK_SUCCESS && !seed.empty()) {  // the driver refused the data after all: start empty
    ctx.pipelineCacheState = "ignored: the driver refused its data";
    ci.initialDataSize = 0, ci.pInitialData = nullptr;
    r = vkCreatePipelineCache(ctx.device, &ci, nullptr, &ctx.pipelineCache);
  }
  VK_CHECK(r);
  ctx.pipelineCacheHash = seed.empty() ? 0 : fnv1a(seed.data(), seed.size());
}

void savePipelineCache(Context& ctx) {
  if (ctx.pipelineCachePath.empty() || !ctx.pipelineCache) return;
  try {
    const std::vector<uint8_t> data = driverData(ctx);
    const uint64_t hash = fnv1a(data.data(), data.size());
    if (hash == ctx.pipelineCacheHash) return;  // nothing new since it was read or written
    std::filesystem::create_directories(std::filesystem::path(ctx.pipelineCachePath).parent_path());
    AtomicFile f(ctx.pipelineCachePath);
    const std::vector<uint8_t> bytes = encodePipelineCache(pipelineCacheKey(ctx.props), data);
    std::ofstream os(f.tmpPath(), std::ios::binary | std::ios::trunc);
    os.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    os.close();
    if (!os) throw RuntimeError(f.tmpPath() + ": cannot write: " + std::strerror(errno ? errno : EIO));
    f.commit();
    ctx.pipelineCacheHash = hash;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "note: pipeline cache not saved: %s\n", e.what());
    ctx.pipelineCachePath.clear();  // one note per run
  }
}

}  // namespace rad::vk
