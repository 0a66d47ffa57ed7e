#pragma once
// Private: the Vulkan instance/device pair every renderer uses, and the VK_CHECK error path.
#include <vulkan/vulkan.h>

#include <atomic>
#include <string>
#include <vector>

#include "engine/renderer.h"

namespace engine::vk {

// Throws th::EnvironmentError "<call> failed: VK_ERROR_… (file:line)".
[[noreturn]] void fail(VkResult result, const char* call, const char* file, int line);
const char* resultName(VkResult result);

#define VK_CHECK(call)                                               \
  do {                                                               \
    VkResult vkCheckResult_ = (call);                                \
    if (vkCheckResult_ != VK_SUCCESS)                                \
      ::engine::vk::fail(vkCheckResult_, #call, __FILE__, __LINE__); \
  } while (0)

// Fences are waited with this timeout so a stuck device never hangs the program.
constexpr uint64_t kFenceTimeoutNs = 20'000'000'000ull;

struct ContextOptions {
  bool validation = false;
  std::vector<std::string> instanceExtensions;
  bool needSwapchain = false;
};

class Context {
 public:
  explicit Context(const ContextOptions& options);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  VkCommandPool commandPool = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties{};
  VkPhysicalDeviceMemoryProperties memory{};
  DeviceInfo info;
  bool largePoints = false;

  int validationMessages() const { return m_messages.load(); }
  uint32_t memoryType(uint32_t typeBits, VkMemoryPropertyFlags required,
                      VkMemoryPropertyFlags preferred = 0) const;
  // Records with `record`, submits, waits (with timeout). Throws on device loss.
  template <class F>
  void submitAndWait(F&& record);
  VkCommandBuffer beginOneShot();
  void endOneShotAndWait(VkCommandBuffer cmd);
  void waitFence(VkFence fence, const char* what);

 private:
  void init(const ContextOptions& options);
  void release();
  VkDebugUtilsMessengerEXT m_messenger = VK_NULL_HANDLE;
  std::atomic<int> m_messages{0};
  long m_fenceWaits = 0;  // for TH_VK_INJECT_DEVICE_LOST (vk_context.cpp)
  static VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                      VkDebugUtilsMessageTypeFlagsEXT,
                                                      const VkDebugUtilsMessengerCallbackDataEXT*,
                                                      void*);
};

template <class F>
void Context::submitAndWait(F&& record) {
  VkCommandBuffer cmd = beginOneShot();
  record(cmd);
  endOneShotAndWait(cmd);
}

}  // namespace engine::vk
