// The Vulkan instance and logical device: the one place that creates them. Device choice
// explains itself: when no device qualifies, the error lists each device seen and why it was
// rejected.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace rad::vk {

// What device choice needs to know about a physical device; filled from Vulkan, or by tests.
struct Candidate {
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  std::vector<std::string> missing;  // why it cannot run the baker; empty if it can
};

// request: "auto" (discrete GPU, then integrated, then virtual, then CPU), "gpu" (discrete or
// integrated only), "cpu" (a CPU driver such as lavapipe), or a device index N.
// Returns the index chosen, or -1 with `why` explaining, device by device.
int chooseDevice(const std::vector<Candidate>& devices, const std::string& request, std::string& why);
const char* typeName(VkPhysicalDeviceType t);

struct Context {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  VkPhysicalDeviceProperties props{};
  VkPhysicalDeviceMemoryProperties memory{};
  std::string deviceName, driverName, driverInfo;
  uint32_t deviceIndex = 0;
  bool timestamps = false;  // the queue supports timestamp queries
  bool floatAtomics = false;  // VK_EXT_shader_atomic_float enabled (shaderBufferFloat32AtomicAdd)
  // multiDrawIndirect, drawIndirectFirstInstance and drawIndirectCount enabled: hemicube faces
  // can draw only the triangle clusters a compute pass found in their frustum.
  bool indirectCulling = false;
  // Every pipeline is created through this cache (compute/pipeline_cache.h), kept on disk
  // between runs; state: "off", "none" (no file yet), "loaded" or "ignored: WHY".
  VkPipelineCache pipelineCache = VK_NULL_HANDLE;
  std::string pipelineCachePath, pipelineCacheState = "off";
  uint64_t pipelineCacheHash = 0;  // of the driver data last read or written; saves only what changed

  Context() = default;
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  ~Context();

  std::string description() const;  // "NAME (TYPE), driver DRIVER INFO"
};

// The size of the largest device-local memory heap, in bytes (0 when none is device-local): what
// the bake checks a mesh against and the hemicube source sizes its batch by.
uint64_t largestDeviceLocalHeap(const Context& ctx);

// Throws rad::InputError for a bad request string, rad::RuntimeError when no device fits.
std::unique_ptr<Context> createContext(const std::string& request);

}  // namespace rad::vk
