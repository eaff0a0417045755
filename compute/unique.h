// Move-only owners of Vulkan handles (the niagara/Granite way: a handle and the device that
// destroys it, nothing more). A struct made of them (vk::Buffer, vk::Image, ...) needs no
// destructor of its own, and a constructor that throws halfway destroys what it had made.
// Each kind keeps a count of live objects, so tests can check that nothing is left behind.
#pragma once
#include <cstdint>
#include <utility>

#include <vulkan/vulkan.h>

// Non-dispatchable handles are distinct pointer types only with 64-bit pointers; on 32-bit
// builds they are all uint64_t and the overloads below would collide.
static_assert(sizeof(void*) == 8, "compute/unique.h needs distinct Vulkan handle types (64-bit)");

namespace rad::vk {

enum class Kind : int {
  Buffer,
  Memory,
  Image,
  ImageView,
  ShaderModule,
  Pipeline,
  PipelineLayout,
  DescriptorSetLayout,
  DescriptorPool,
  CommandPool,
  Fence,
  QueryPool,
  Sampler,
  Count
};
const char* kindName(Kind k);

// Objects of a kind created through compute/ and not yet destroyed; all kinds with no argument.
int64_t liveObjects(Kind k);
int64_t liveObjects();

// Device memory allocated through compute/ and not yet freed, in bytes, and the most held at
// once since the last reset (run.json "peak_device_bytes"); process-wide, over all devices.
uint64_t deviceMemoryBytes();
uint64_t peakDeviceMemoryBytes();
void resetPeakDeviceMemory();  // the peak starts again from what is held now

namespace detail {
void countCreated(Kind k);
void countDestroyed(Kind k);
void memoryAllocated(VkDeviceMemory m, uint64_t bytes);
void memoryFreed(VkDeviceMemory m);
}  // namespace detail

// Test hook: the n-th object creation from now on (counted from 1, any kind) fails with
// VK_ERROR_OUT_OF_DEVICE_MEMORY as a driver would report it, and later ones succeed again;
// n <= 0 turns it off. Lets a test make a constructor throw at every point it can.
void failCreationAfter(int64_t n);
bool injectedCreationFailure();  // consumes one creation; true where it is to fail

inline Kind kindOf(VkBuffer) { return Kind::Buffer; }
inline Kind kindOf(VkDeviceMemory) { return Kind::Memory; }
inline Kind kindOf(VkImage) { return Kind::Image; }
inline Kind kindOf(VkImageView) { return Kind::ImageView; }
inline Kind kindOf(VkShaderModule) { return Kind::ShaderModule; }
inline Kind kindOf(VkPipeline) { return Kind::Pipeline; }
inline Kind kindOf(VkPipelineLayout) { return Kind::PipelineLayout; }
inline Kind kindOf(VkDescriptorSetLayout) { return Kind::DescriptorSetLayout; }
inline Kind kindOf(VkDescriptorPool) { return Kind::DescriptorPool; }
inline Kind kindOf(VkCommandPool) { return Kind::CommandPool; }
inline Kind kindOf(VkFence) { return Kind::Fence; }
inline Kind kindOf(VkQueryPool) { return Kind::QueryPool; }
inline Kind kindOf(VkSampler) { return Kind::Sampler; }

inline void destroyHandle(VkDevice d, VkBuffer h) { vkDestroyBuffer(d, h, nullptr); }
inline void destroyHandle(VkDevice d, VkDeviceMemory h) {
  detail::memoryFreed(h);
  vkFreeMemory(d, h, nullptr);
}
inline void destroyHandle(VkDevice d, VkImage h) { vkDestroyImage(d, h, nullptr); }
inline void destroyHandle(VkDevice d, VkImageView h) { vkDestroyImageView(d, h, nullptr); }
inline void destroyHandle(VkDevice d, VkShaderModule h) { vkDestroyShaderModule(d, h, nullptr); }
inline void destroyHandle(VkDevice d, VkPipeline h) { vkDestroyPipeline(d, h, nullptr); }
inline void destroyHandle(VkDevice d, VkPipelineLayout h) { vkDestroyPipelineLayout(d, h, nullptr); }
inline void destroyHandle(VkDevice d, VkDescriptorSetLayout h) { vkDestroyDescriptorSetLayout(d, h, nullptr); }
// Frees the sets allocated from it too.
inline void destroyHandle(VkDevice d, VkDescriptorPool h) { vkDestroyDescriptorPool(d, h, nullptr); }
// Frees the command buffers allocated from it too.
inline void destroyHandle(VkDevice d, VkCommandPool h) { vkDestroyCommandPool(d, h, nullptr); }
inline void destroyHandle(VkDevice d, VkFence h) { vkDestroyFence(d, h, nullptr); }
inline void destroyHandle(VkDevice d, VkQueryPool h) { vkDestroyQueryPool(d, h, nullptr); }
inline void destroyHandle(VkDevice d, VkSampler h) { vkDestroySampler(d, h, nullptr); }

// Converts to the raw handle, so owners pass straight to vkCmd* calls; ptr() is for the
// calls that take an array of handles.
template <class Handle>
class Unique {
 public:
  Unique() = default;
  Unique(VkDevice device, Handle h) : device_(device), handle_(h) {
    if (handle_) detail::countCreated(kindOf(handle_));
  }
  Unique(Unique&& o) noexcept : device_(o.device_), handle_(std::exchange(o.handle_, Handle(VK_NULL_HANDLE))) {}
  Unique& operator=(Unique&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = o.device_;
      handle_ = std::exchange(o.handle_, Handle(VK_NULL_HANDLE));
    }
    return *this;
  }
  Unique(const Unique&) = delete;
  Unique& operator=(const Unique&) = delete;
  ~Unique() { reset(); }

  void reset() {
    if (handle_) {
      destroyHandle(device_, handle_);
      detail::countDestroyed(kindOf(handle_));
    }
    handle_ = VK_NULL_HANDLE;
  }
  Handle get() const { return handle_; }
  operator Handle() const { return handle_; }
  const Handle* ptr() const { return &handle_; }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  Handle handle_ = VK_NULL_HANDLE;
};

}  // namespace rad::vk

// Wraps a vkCreate*/vkAllocate* call: the creation-failure hook can fail it before it runs
// (so nothing is made that the error path would have to know about); otherwise VK_CHECK.
#define VK_CREATE(call) \
  VK_CHECK(::rad::vk::injectedCreationFailure() ? VK_ERROR_OUT_OF_DEVICE_MEMORY : (call))
