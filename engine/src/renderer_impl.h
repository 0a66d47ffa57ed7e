#pragma once
// Private: the renderer's state, shared with the window path (viewer.cpp), which draws with
// the same passes and then blits the resolved image to the swapchain.
#include <array>
#include <memory>
#include <utility>
#include <vector>

#include "engine/renderer.h"
#include "gpu_layout.h"
#include "gpu_resources.h"
#include "vk_context.h"

namespace engine {

struct Renderer::Impl {
  RendererOptions options;
  std::unique_ptr<vk::Context> ctx;
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_4_BIT;
  static constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_UNORM;
  VkFormat depthFormat = VK_FORMAT_D32_SFLOAT;

  // Pipelines (owned: released before ctx, also when the constructor throws part-way).
  vk::DescriptorSetLayout deformSetLayout, normalsSetLayout, faceSetLayout, pointsSetLayout;
  vk::PipelineLayout deformLayout, normalsLayout, faceLayout, pointsLayout;
  vk::Pipeline deformPipeline, normalsPipeline, facePipeline, pointsPipeline, linesPipeline;
  vk::DescriptorPool descriptorPool;  // frees the sets with it
  VkDescriptorSet deformSet = VK_NULL_HANDLE, normalsSet = VK_NULL_HANDLE, faceSet = VK_NULL_HANDLE,
                  pointsSet = VK_NULL_HANDLE;
  vk::Sampler sampler;

  // Mesh data.
  bool hasMesh = false;
  bool hasTexture = false;
  uint32_t vertexCount = 0, renderIndexCount = 0, markedCount = 0, controlPointCount = 0;
  uint32_t coefficientCount = 0, boneCount = 0;
  vk::Buffer frameParams, rest, basisOffsets, basisEntries, mapOffsets, mapEntries, controlPoints,
      skin, positions, normals, adjOffsets, adjEdges, corners, renderIndices, marked;
  vk::Image texture;

  // Parts: index ranges into renderIndices and lineIndices; which are drawn, and which come
  // from the frozen layer (Renderer::setFrozenParts).
  struct PartRange {
    uint32_t firstIndex = 0, indexCount = 0, firstLineIndex = 0, lineIndexCount = 0;
  };
  std::vector<PartRange> partRanges;
  vk::Buffer lineIndices;
  uint32_t lineColor = 0xffffffffu;  // RGBA8, R in the low byte (unpackUnorm4x8)
  uint32_t visibleParts = ~0u, frozenParts = 0u;
  std::vector<uint32_t> markedVertices;  // what `marked` holds
  uint32_t partMask() const {
    return partRanges.size() >= 32 ? ~0u : (1u << partRanges.size()) - 1u;
  }

  // Targets.
  int width = 0, height = 0;
  vk::Image msaaColor, depth, resolved;
  // The frozen parts' colour + depth (same samples as the targets), valid for one camera.
  vk::Image layerColor, layerDepth;
  bool layerValid = false;
  std::array<float, 16> layerViewProj{};
  std::array<float, 3> layerPosition{};
  RgbaImage image;

  VkCommandBuffer frameCmd = VK_NULL_HANDLE;  // render(), deform(), the window path
  vk::Fence frameFence;

  // Pipelined offscreen frames (Renderer::submit/collect): each slot has its own command
  // buffer, fence and readback buffer; frame parameters travel inside the command buffer.
  struct Slot {
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    vk::Fence fence;
    vk::Buffer readback;
  };
  std::array<Slot, 2> slots;
  std::array<int, 2> inFlight{};  // slot indices, oldest first
  int inFlightCount = 0, nextSlot = 0;
  // Forgets frames in flight (after vkDeviceWaitIdle: their fences are signalled).
  void discardInFlight() { inFlightCount = 0; }

  explicit Impl(const RendererOptions& opts);
  ~Impl();

  void createPipelines();
  void createTargets(int w, int h);
  void updateDescriptors();
  void uploadTexture(int w, int h, const uint8_t* rgba);
  void writeFrame(const FrameInput& frame);  // into the host-mapped frameParams
  void fillFrameParams(const FrameInput& frame, gpu::FrameParams& p) const;
  // Dependencies not yet recorded: the record* calls leave their trailing barrier here so the
  // next one merges with it (lavapipe waits at every barrier command). Record before use.
  vk::BarrierBatch pending;
  // Deformation + normals; leaves positions/normals readable by vertex shaders and the host
  // once `pending` is recorded.
  void recordDeform(VkCommandBuffer cmd);
  // Draws into the targets; leaves `resolved` in TRANSFER_SRC_OPTIMAL once `pending` is recorded.
  void recordDraw(VkCommandBuffer cmd, const Camera& camera);
  // Inside a render pass: the given parts (bit p = part p) and, with withPoints, the overlay.
  void drawParts(VkCommandBuffer cmd, const Camera& camera, uint32_t parts, bool withPoints);
  VkCommandBuffer beginFrame();
  void submitFrame(VkCommandBuffer cmd, const VkSemaphoreSubmitInfo* wait = nullptr,
                   const VkSemaphoreSubmitInfo* signal = nullptr);
};

// The window path's way in: it draws with the same passes, then blits `resolved`.
struct RendererAccess {
  static Renderer::Impl& passes(Renderer& renderer) { return *renderer.m_impl; }
};

}  // namespace engine
