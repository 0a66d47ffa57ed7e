#pragma once
// Private: owned handles, buffers and images (move-only; destroyed with the device still
// alive).
// Buffers live in host-visible, coherent memory (device-local too where the device has such
// a heap, as lavapipe and ReBAR GPUs do), persistently mapped: the data is small and written
// by the CPU each frame, so no staging copies are needed.
#include <vulkan/vulkan.h>

#include <cstddef>
#include <utility>
#include <vector>

#include "vk_context.h"

namespace engine::vk {

// A device child object destroyed with Destroy when it goes (move-only). Holding these as
// members, declared after the Context, means a throw part-way through building a renderer
// releases what was built so far, in reverse order, before the device goes.
template <class T, void (*Destroy)(VkDevice, T, const VkAllocationCallbacks*)>
class Owned {
 public:
  Owned() = default;
  Owned(VkDevice device, T handle) : m_device(device), m_handle(handle) {}
  ~Owned() { reset(); }
  Owned(Owned&& o) noexcept
      : m_device(o.m_device), m_handle(std::exchange(o.m_handle, VK_NULL_HANDLE)) {}
  Owned& operator=(Owned&& o) noexcept {
    if (this != &o) {
      reset();
      m_device = o.m_device;
      m_handle = std::exchange(o.m_handle, VK_NULL_HANDLE);
    }
    return *this;
  }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  void reset() {
    if (m_handle != VK_NULL_HANDLE) Destroy(m_device, m_handle, nullptr);
    m_handle = VK_NULL_HANDLE;
  }
  T get() const { return m_handle; }
  operator T() const { return m_handle; }  // NOLINT: passed straight to vkCmd* calls
  // For the vk*(…, 1, &handle) calls that take an array of one.
  const T* ptr() const { return &m_handle; }

 private:
  VkDevice m_device = VK_NULL_HANDLE;
  T m_handle = VK_NULL_HANDLE;
};

using Pipeline = Owned<VkPipeline, vkDestroyPipeline>;
using PipelineLayout = Owned<VkPipelineLayout, vkDestroyPipelineLayout>;
using DescriptorSetLayout = Owned<VkDescriptorSetLayout, vkDestroyDescriptorSetLayout>;
using DescriptorPool = Owned<VkDescriptorPool, vkDestroyDescriptorPool>;
using Sampler = Owned<VkSampler, vkDestroySampler>;
using Fence = Owned<VkFence, vkDestroyFence>;
using ShaderModule = Owned<VkShaderModule, vkDestroyShaderModule>;

// An unsignalled fence.
Fence createFence(VkDevice device);

struct Buffer {
  VkDevice device = VK_NULL_HANDLE;
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;

  Buffer() = default;
  Buffer(Context& ctx, VkDeviceSize bytes, VkBufferUsageFlags usage);
  ~Buffer() { reset(); }
  Buffer(Buffer&& o) noexcept { *this = std::move(o); }
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  void reset();
  // Copies `bytes` from `data` at `offset` (bounds asserted).
  void write(const void* data, size_t bytes, size_t offset = 0);
};

struct Image {
  VkDevice device = VK_NULL_HANDLE;
  VkImage image = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0, height = 0, mipLevels = 1;

  Image() = default;
  Image(Context& ctx, uint32_t w, uint32_t h, VkFormat fmt, VkImageUsageFlags usage,
        VkSampleCountFlagBits samples, VkImageAspectFlags aspect, uint32_t mips = 1);
  ~Image() { reset(); }
  Image(Image&& o) noexcept { *this = std::move(o); }
  Image& operator=(Image&& o) noexcept;
  Image(const Image&) = delete;
  Image& operator=(const Image&) = delete;
  void reset();
};

// One image layout transition (or memory dependency) with synchronization2.
void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from,
                  VkImageLayout to, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                  VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess, uint32_t baseMip = 0,
                  uint32_t mipCount = VK_REMAINING_MIP_LEVELS);
void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess);

// Dependencies collected and recorded as ONE vkCmdPipelineBarrier2. Lavapipe finishes all
// prior work at every barrier command, so a frame's transitions go in as few calls as possible.
class BarrierBatch {
 public:
  void memory(VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
              VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess);
  void image(VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
             VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
             VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess, uint32_t baseMip = 0,
             uint32_t mipCount = VK_REMAINING_MIP_LEVELS);
  // Records everything collected (nothing when empty) and starts over.
  void record(VkCommandBuffer cmd);

 private:
  std::vector<VkMemoryBarrier2> m_memory;
  std::vector<VkImageMemoryBarrier2> m_images;
};

ShaderModule createShader(VkDevice device, const uint32_t* code, size_t bytes);

}  // namespace engine::vk
