// Always-on Vulkan result checks: a failing call throws rad::RuntimeError naming the call,
// file:line and the VkResult, so the bake can stop cleanly, keep its last complete outputs and
// exit 1. Programmer errors use assert().
#pragma once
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
