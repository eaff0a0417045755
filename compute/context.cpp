#include "context.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "pipeline_cache.h"
#include "vk_check.h"

namespace rad::vk {

const char* resultName(VkResult r) {
  switch (r) {
#define RAD_CASE(x) \
  case x:           \
    return #x;
    RAD_CASE(VK_SUCCESS)
    RAD_CASE(VK_NOT_READY)
    RAD_CASE(VK_TIMEOUT)
    RAD_CASE(VK_INCOMPLETE)
    RAD_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    RAD_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    RAD_CASE(VK_ERROR_INITIALIZATION_FAILED)
    RAD_CASE(VK_ERROR_DEVICE_LOST)
    RAD_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    RAD_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    RAD_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    RAD_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    RAD_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    RAD_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    RAD_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    RAD_CASE(VK_ERROR_FRAGMENTED_POOL)
    RAD_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    RAD_CASE(VK_ERROR_UNKNOWN)
#undef RAD_CASE
    default:
      return "VK_RESULT_UNKNOWN";
  }
}

void fail(VkResult r, const char* call, const char* file, int line) {
  std::ostringstream s;
  s << "Vulkan call failed with " << resultName(r) << " (" << int(r) << "): " << call << " at " << file << ":"
    << line;
  if (r == VK_ERROR_DEVICE_LOST || r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
    throw DeviceError(s.str(), r);
  throw RuntimeError(s.str());
}

const char* typeName(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

static int rank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

static bool isGpu(VkPhysicalDeviceType t) {
  return t == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU || t == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU ||
         t == VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU;
}

int chooseDevice(const std::vector<Candidate>& devices, const std::string& request, std::string& why) {
  std::ostringstream seen;
  for (size_t i = 0; i < devices.size(); ++i) {
    seen << "\n  [" << i << "] " << devices[i].name << " (" << typeName(devices[i].type) << "): ";
    if (devices[i].missing.empty()) {
      seen << "usable";
    } else {
      for (size_t k = 0; k < devices[i].missing.size(); ++k) seen << (k ? "; " : "") << devices[i].missing[k];
    }
  }
  if (devices.empty()) {
    why = "no Vulkan devices found: install a driver (Debian: mesa-vulkan-drivers gives the CPU driver lavapipe), "
          "or check VK_DRIVER_FILES / VK_ICD_FILENAMES";
    return -1;
  }
  char* end = nullptr;
  long index = std::strtol(request.c_str(), &end, 10);
  if (!request.empty() && end && *end == '\0') {
    if (index < 0 || size_t(index) >= devices.size()) {
      why = "--device " + request + ": no device with that index; devices seen:" + seen.str();
      return -1;
    }
    if (!devices[index].missing.empty()) {
      why = "--device " + request + ": device cannot run the baker; devices seen:" + seen.str();
      return -1;
    }
    return int(index);
  }
  int best = -1;
  for (size_t i = 0; i < devices.size(); ++i) {
    const Candidate& c = devices[i];
    if (!c.missing.empty()) continue;
    if (request == "gpu" && !isGpu(c.type)) continue;
    if (request == "cpu" && c.type != VK_PHYSICAL_DEVICE_TYPE_CPU) continue;
    if (best < 0 || rank(c.type) < rank(devices[best].type)) best = int(i);
  }
  if (best < 0) {
    std::string wanted = request == "gpu" ? "a GPU" : request == "cpu" ? "a CPU driver (lavapipe)" : "a device";
    why = "--device " + request + ": found no " + wanted.substr(wanted.find(' ') + 1) +
          " that can run the baker; devices seen:" + seen.str();
  }
  return best;
}

namespace {

struct Probe {
  Candidate candidate;
  uint32_t queueFamily = 0;
  bool timestamps = false;
  bool floatAtomics = false;
  bool indirectCulling = false;
};

bool formatHas(VkPhysicalDevice pd, VkFormat f, VkFormatFeatureFlags need) {
  VkFormatProperties p;
  vkGetPhysicalDeviceFormatProperties(pd, f, &p);
  return (p.optimalTilingFeatures & need) == need;
}

bool hasExtension(VkPhysicalDevice pd, const char* name) {
  uint32_t n = 0;
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> ext(n);
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, ext.data());
  for (auto& e : ext)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

Probe probe(VkPhysicalDevice pd) {
  Probe p;
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(pd, &props);
  p.candidate.name = props.deviceName;
  p.candidate.type = props.deviceType;
  auto& miss = p.candidate.missing;
  if (props.apiVersion < VK_API_VERSION_1_3) {
    miss.push_back("Vulkan " + std::to_string(VK_API_VERSION_MAJOR(props.apiVersion)) + "." +
                   std::to_string(VK_API_VERSION_MINOR(props.apiVersion)) + " < 1.3");
    return p;
  }
  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &f13};
  VkPhysicalDeviceFeatures2 f{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f12};
  vkGetPhysicalDeviceFeatures2(pd, &f);
  if (!f.features.shaderInt64) miss.push_back("no shaderInt64");
  if (!f12.shaderBufferInt64Atomics) miss.push_back("no shaderBufferInt64Atomics");
  if (!f12.shaderOutputLayer) miss.push_back("no shaderOutputLayer");
  if (!f13.dynamicRendering) miss.push_back("no dynamicRendering");
  p.indirectCulling = f.features.multiDrawIndirect && f.features.drawIndirectFirstInstance && f12.drawIndirectCount;
  if (!formatHas(pd, VK_FORMAT_R32_UINT,
                 VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT | VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT))
    miss.push_back("R32_UINT not usable as colour attachment and storage image");
  if (!formatHas(pd, VK_FORMAT_D32_SFLOAT, VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT))
    miss.push_back("no D32_SFLOAT depth attachment");
  if (!formatHas(pd, VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT))
    miss.push_back("R32G32B32A32_SFLOAT not usable as colour attachment");
  uint32_t nq = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, nullptr);
  std::vector<VkQueueFamilyProperties> q(nq);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, q.data());
  bool found = false;
  for (uint32_t i = 0; i < nq; ++i) {
    if ((q[i].queueFlags & (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) ==
        (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) {
      p.queueFamily = i;
      p.timestamps = q[i].timestampValidBits > 0 && props.limits.timestampComputeAndGraphics;
      found = true;
      break;
    }
  }
  if (!found) miss.push_back("no queue with graphics and compute");
  if (hasExtension(pd, VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME)) {
    VkPhysicalDeviceShaderAtomicFloatFeaturesEXT af{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT};
    VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &af};
    vkGetPhysicalDeviceFeatures2(pd, &f2);
    p.floatAtomics = af.shaderBufferFloat32AtomicAdd;
  }
  return p;
}

}  // namespace

Context::~Context() {
  if (device) {
    vkDeviceWaitIdle(device);
    if (pipelineCache) vkDestroyPipelineCache(device, pipelineCache, nullptr);
    vkDestroyDevice(device, nullptr);
  }
  if (instance) vkDestroyInstance(instance, nullptr);
}

uint64_t largestDeviceLocalHeap(const Context& ctx) {
  uint64_t largest = 0;
  for (uint32_t h = 0; h < ctx.memory.memoryHeapCount; ++h)
    if (ctx.memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      largest = std::max<uint64_t>(largest, ctx.memory.memoryHeaps[h].size);
  return largest;
}

std::string Context::description() const {
  return deviceName + " (" + typeName(props.deviceType) + "), driver " + driverName + " " + driverInfo;
}

namespace {

void createInstance(Context& ctx) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "radiosity";
  app.apiVersion = VK_API_VERSION_1_3;
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pApplicationInfo = &app;
  // RADIOSITY_VALIDATION=1 turns on the Khronos validation layer where it is installed.
  const char* layer = "VK_LAYER_KHRONOS_validation";
  const char* env = std::getenv("RADIOSITY_VALIDATION");
  if (env && std::strcmp(env, "1") == 0) {
    ici.enabledLayerCount = 1;
    ici.ppEnabledLayerNames = &layer;
  }
  VkResult r = vkCreateInstance(&ici, nullptr, &ctx.instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
    throw RuntimeError(
        "no Vulkan 1.3 driver found: looked for Vulkan ICDs through the loader (VK_DRIVER_FILES / VK_ICD_FILENAMES, "
        "else /usr/share/vulkan/icd.d and /etc/vulkan/icd.d) for a device with Vulkan 1.3, shaderInt64, "
        "shaderBufferInt64Atomics and shaderOutputLayer; install one "
        "(Debian: mesa-vulkan-drivers gives the CPU driver lavapipe)");
  VK_CHECK(r);
}

// Probes every physical device and takes the one `request` names (or the best); fills in
// what ctx knows of it and returns its probe.
Probe pickDevice(Context& ctx, const std::string& request) {
  uint32_t n = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(ctx.instance, &n, nullptr));
  std::vector<VkPhysicalDevice> pds(n);
  VK_CHECK(vkEnumeratePhysicalDevices(ctx.instance, &n, pds.data()));
  std::vector<Probe> probes;
  std::vector<Candidate> candidates;
  for (auto pd : pds) {
    probes.push_back(probe(pd));
    candidates.push_back(probes.back().candidate);
  }
  std::string why;
  int chosen = chooseDevice(candidates, request, why);
  if (chosen < 0) throw RuntimeError(why);

  const Probe& p = probes[chosen];
  ctx.physical = pds[chosen];
  ctx.deviceIndex = uint32_t(chosen);
  ctx.queueFamily = p.queueFamily;
  ctx.timestamps = p.timestamps;
  vkGetPhysicalDeviceProperties(ctx.physical, &ctx.props);
  vkGetPhysicalDeviceMemoryProperties(ctx.physical, &ctx.memory);
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
  vkGetPhysicalDeviceProperties2(ctx.physical, &props2);
  ctx.deviceName = ctx.props.deviceName;
  ctx.driverName = driver.driverName;
  ctx.driverInfo = driver.driverInfo;
  return p;
}

// The logical device and its queue, with the features and extensions the probe found.
void createDevice(Context& ctx, const Probe& p) {
  float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = ctx.queueFamily;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;

  VkPhysicalDeviceShaderAtomicFloatFeaturesEXT af{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT};
  af.shaderBufferFloat32AtomicAdd = VK_TRUE;
  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  f13.dynamicRendering = VK_TRUE;
  f13.synchronization2 = VK_FALSE;
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &f13};
  f12.shaderBufferInt64Atomics = VK_TRUE;
  f12.shaderOutputLayer = VK_TRUE;
  f12.drawIndirectCount = p.indirectCulling;
  VkPhysicalDeviceFeatures2 f{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f12};
  f.features.shaderInt64 = VK_TRUE;
  f.features.multiDrawIndirect = p.indirectCulling;
  f.features.drawIndirectFirstInstance = p.indirectCulling;
  ctx.indirectCulling = p.indirectCulling;
  std::vector<const char*> extensions;
  if (p.floatAtomics) {
    extensions.push_back(VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
    f13.pNext = &af;
    ctx.floatAtomics = true;
  }
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &f};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = uint32_t(extensions.size());
  dci.ppEnabledExtensionNames = extensions.data();
  VK_CHECK(vkCreateDevice(ctx.physical, &dci, nullptr, &ctx.device));
  vkGetDeviceQueue(ctx.device, ctx.queueFamily, 0, &ctx.queue);
}

}  // namespace

std::unique_ptr<Context> createContext(const std::string& request) {
  if (request != "auto" && request != "gpu" && request != "cpu" &&
      request.find_first_not_of("0123456789") != std::string::npos)
    throw InputError("--device: expected auto, cpu, gpu or a device index, got '" + request + "'");
  if (request.empty()) throw InputError("--device: expected auto, cpu, gpu or a device index, got ''");

  auto ctx = std::make_unique<Context>();
  createInstance(*ctx);
  const Probe p = pickDevice(*ctx, request);
  createDevice(*ctx, p);
  openPipelineCache(*ctx);
  return ctx;
}

}  // namespace rad::vk
