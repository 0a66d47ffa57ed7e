#include "gpu_resources.h"

#include <cassert>
#include <cstring>

namespace engine::vk {

Buffer::Buffer(Context& ctx, VkDeviceSize bytes, VkBufferUsageFlags usage) : device(ctx.device) {
  size = bytes < 16 ? 16 : bytes;  // a zero-sized binding is invalid; keep a dummy
  VkBufferCreateInfo bi{.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO,
                        .size = size,
                        .usage = usage,
                        .sharingMode = VK_SHARING_MODE_EXCLUSIVE};
  VK_CHECK(vkCreateBuffer(device, &bi, nullptr, &buffer));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device, buffer, &req);
  VkMemoryAllocateInfo ai{
      .sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO,
      .allocationSize = req.size,
      .memoryTypeIndex =
          ctx.memoryType(req.memoryTypeBits,
                         VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                         VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT)};
  VK_CHECK(vkAllocateMemory(device, &ai, nullptr, &memory));
  VK_CHECK(vkBindBufferMemory(device, buffer, memory, 0));
  VK_CHECK(vkMapMemory(device, memory, 0, VK_WHOLE_SIZE, 0, &mapped));
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    reset();
    std::swap(device, o.device);
    std::swap(buffer, o.buffer);
    std::swap(memory, o.memory);
    std::swap(size, o.size);
    std::swap(mapped, o.mapped);
  }
  return *this;
}

void Buffer::reset() {
  if (buffer) vkDestroyBuffer(device, buffer, nullptr);
  if (memory) vkFreeMemory(device, memory, nullptr);  // unmaps implicitly
  buffer = VK_NULL_HANDLE;
  memory = VK_NULL_HANDLE;
  mapped = nullptr;
  size = 0;
}

void Buffer::write(const void* data, size_t bytes, size_t offset) {
  assert(offset + bytes <= size);
  if (bytes) std::memcpy(static_cast<char*>(mapped) + offset, data, bytes);
}

Image::Image(Context& ctx, uint32_t w, uint32_t h, VkFormat fmt, VkImageUsageFlags usage,
             VkSampleCountFlagBits samples, VkImageAspectFlags aspect, uint32_t mips)
    : device(ctx.device), format(fmt), width(w), height(h), mipLevels(mips) {
  VkImageCreateInfo ii{.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO,
                       .imageType = VK_IMAGE_TYPE_2D,
                       .format = fmt,
                       .extent = {w, h, 1},
                       .mipLevels = mips,
                       .arrayLayers = 1,
                       .samples = samples,
                       .tiling = VK_IMAGE_TILING_OPTIMAL,
                       .usage = usage,
                       .sharingMode = VK_SHARING_MODE_EXCLUSIVE,
                       .initialLayout = VK_IMAGE_LAYOUT_UNDEFINED};
  VK_CHECK(vkCreateImage(device, &ii, nullptr, &image));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device, image, &req);
  VkMemoryAllocateInfo ai{.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO,
                          .allocationSize = req.size,
                          .memoryTypeIndex = ctx.memoryType(req.memoryTypeBits, 0,
                                                            VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT)};
  VK_CHECK(vkAllocateMemory(device, &ai, nullptr, &memory));
  VK_CHECK(vkBindImageMemory(device, image, memory, 0));
  VkImageViewCreateInfo vi{.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO,
                           .image = image,
                           .viewType = VK_IMAGE_VIEW_TYPE_2D,
                           .format = fmt,
                           .subresourceRange = {aspect, 0, mips, 0, 1}};
  VK_CHECK(vkCreateImageView(device, &vi, nullptr, &view));
}

Image& Image::operator=(Image&& o) noexcept {
  if (this != &o) {
    reset();
    std::swap(device, o.device);
    std::swap(image, o.image);
    std::swap(view, o.view);
    std::swap(memory, o.memory);
    std::swap(format, o.format);
    std::swap(width, o.width);
    std::swap(height, o.height);
    std::swap(mipLevels, o.mipLevels);
  }
  return *this;
}

void Image::reset() {
  if (view) vkDestroyImageView(device, view, nullptr);
  if (image) vkDestroyImage(device, image, nullptr);
  if (memory) vkFreeMemory(device, memory, nullptr);
  view = VK_NULL_HANDLE;
  image = VK_NULL_HANDLE;
  memory = VK_NULL_HANDLE;
}

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from,
                  VkImageLayout to, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                  VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess, uint32_t baseMip,
                  uint32_t mipCount) {
  BarrierBatch one;
  one.image(image, aspect, from, to, srcStage, srcAccess, dstStage, dstAccess, baseMip, mipCount);
  one.record(cmd);
}

void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
  BarrierBatch one;
  one.memory(srcStage, srcAccess, dstStage, dstAccess);
  one.record(cmd);
}

void BarrierBatch::memory(VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                          VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
  m_memory.push_back({.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER_2,
                      .srcStageMask = srcStage,
                      .srcAccessMask = srcAccess,
                      .dstStageMask = dstStage,
                      .dstAccessMask = dstAccess});
}

void BarrierBatch::image(VkImage image, VkImageAspectFlags aspect, VkImageLayout from,
                         VkImageLayout to, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                         VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess, uint32_t baseMip,
                         uint32_t mipCount) {
  m_images.push_back({.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2,
                      .srcStageMask = srcStage,
                      .srcAccessMask = srcAccess,
                      .dstStageMask = dstStage,
                      .dstAccessMask = dstAccess,
                      .oldLayout = from,
                      .newLayout = to,
                      .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                      .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                      .image = image,
                      .subresourceRange = {aspect, baseMip, mipCount, 0, 1}});
}

void BarrierBatch::record(VkCommandBuffer cmd) {
  if (m_memory.empty() && m_images.empty()) return;
  VkDependencyInfo di{.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO,
                      .memoryBarrierCount = static_cast<uint32_t>(m_memory.size()),
                      .pMemoryBarriers = m_memory.data(),
                      .imageMemoryBarrierCount = static_cast<uint32_t>(m_images.size()),
                      .pImageMemoryBarriers = m_images.data()};
  vkCmdPipelineBarrier2(cmd, &di);
  m_memory.clear();
  m_images.clear();
}

ShaderModule createShader(VkDevice device, const uint32_t* code, size_t bytes) {
  VkShaderModuleCreateInfo ci{
      .sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO, .codeSize = bytes, .pCode = code};
  VkShaderModule m;
  VK_CHECK(vkCreateShaderModule(device, &ci, nullptr, &m));
  return {device, m};
}

Fence createFence(VkDevice device) {
  VkFenceCreateInfo fi{.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence f;
  VK_CHECK(vkCreateFence(device, &fi, nullptr, &f));
  return {device, f};
}

}  // namespace engine::vk
