// The one Vulkan device a raster test binary shares (lavapipe in CI).
#pragma once
#include <memory>

#include "context.h"

inline rad::vk::Context& device() {
  static std::unique_ptr<rad::vk::Context> ctx = rad::vk::createContext("auto");
  return *ctx;
}
