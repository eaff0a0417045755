// Two tiers of checks (pbrt's CHECK / DCHECK). VK_CHECK is always on: a failing Vulkan call
// throws rad::RuntimeError naming the call, file:line and the VkResult, so the bake can stop
// cleanly, keep its last complete outputs and exit 1. RAD_DCHECK is for programmer errors
// (a caller breaking a documented precondition): it aborts with the condition and file:line in
// debug builds and is compiled out where NDEBUG is defined (Release, RelWithDebInfo).
#pragma once
#include <cstdio>
#include <cstdlib>
#include <string>

#include <vulkan/vulkan.h>

#include "base/error.h"

namespace rad::vk {

const char* resultName(VkResult r);

// Thrown for VK_ERROR_DEVICE_LOST and out-of-memory results, which the caller may report
// differently from other failures.
struct DeviceError : RuntimeError {
  DeviceError(const std::string& what, VkResult r) : RuntimeError(what), result(r) {}
  VkResult result;
};

[[noreturn]] void fail(VkResult r, const char* call, const char* file, int line);

}  // namespace rad::vk

#define VK_CHECK(call)                                                   \
  do {                                                                   \
    VkResult vk_check_result_ = (call);                                  \
    if (vk_check_result_ < 0) ::rad::vk::fail(vk_check_result_, #call, __FILE__, __LINE__); \
  } while (0)

#ifdef NDEBUG
#define RAD_DCHECK(cond) ((void)sizeof(!(cond)))  // not evaluated; still compiled
#else
#define RAD_DCHECK(cond)                                                                      \
  do {                                                                                        \
    if (!(cond)) {                                                                            \
      std::fprintf(stderr, "RAD_DCHECK failed: %s at %s:%d\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                           \
    }                                                                                         \
  } while (0)
#endif
