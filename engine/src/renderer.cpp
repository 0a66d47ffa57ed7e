// The offscreen renderer (see engine/renderer.h): compute deformation, normals, MSAA shading,
// resolve and readback; one frame per submit, up to two submits in flight (submit/collect).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "common/error.h"
#include "deform_comp.h"
#include "face_frag.h"
#include "face_vert.h"
#include "lines_frag.h"
#include "lines_vert.h"
#include "mesh_packing.h"
#include "normals_comp.h"
#include "points_frag.h"
#include "points_vert.h"
#include "renderer_impl.h"

namespace engine {

using vk::Buffer;
using vk::Image;

void DeformableMesh::validate() const {
  const size_t V = rest.size() / 3;
  auto bad = [](const std::string& what) { throw std::logic_error("DeformableMesh: " + what); };
  if (rest.size() % 3 || V == 0) bad("rest must be #V×3 with #V > 0");
  if (triangles.size() % 3 || triangles.empty()) bad("triangles must be #F×3 with #F > 0");
  for (uint32_t t : triangles)
    if (t >= V) bad("triangle index out of range");
  if (!cornerUv.empty() && cornerUv.size() != triangles.size() * 2) bad("cornerUv must be #F×3×2");
  if (!material.empty() && material.size() != V) bad("material must have #V entries");
  if (coefficientCount < 0 || coefficientCount > kMaxCoefficients)
    bad("coefficientCount out of range");
  if (basis.size() != 3 * V * static_cast<size_t>(coefficientCount)) bad("basis must be 3·#V·K");
  if (boneCount < 0 || boneCount > kMaxBones) bad("boneCount out of range");
  if (!skinBone.empty() || boneCount > 0) {
    if (skinBone.size() != V * kSkinSlots || skinWeight.size() != V * kSkinSlots)
      bad("skinBone/skinWeight must be #V×4");
    for (int32_t b : skinBone)
      if (b >= boneCount) bad("skin bone index out of range");
  }
  if (!controlMap.offsets.empty()) {
    if (controlMap.offsets.size() != V + 1) bad("controlMap must have #V rows");
    if (controlMap.offsets.back() != controlMap.columns.size() ||
        controlMap.columns.size() != controlMap.values.size())
      bad("controlMap CSR arrays disagree");
    for (uint32_t c : controlMap.columns)
      if (c >= static_cast<uint32_t>(controlPointCount)) bad("controlMap column out of range");
  }
  if (lines.size() % 2) bad("lines must be #L×2");
  for (uint32_t l : lines)
    if (l >= V) bad("line index out of range");
  if (parts.size() > static_cast<size_t>(kMaxParts)) bad("more than kMaxParts parts");
  // Non-empty ranges must come in order without overlap (empty ones may sit anywhere).
  auto ranges = [&](uint32_t MeshPart::*first, uint32_t MeshPart::*count, size_t total,
                    const char* what) {
    size_t next = 0;
    for (const MeshPart& part : parts) {
      if (part.*count == 0) continue;
      if (part.*first < next || size_t{part.*first} + part.*count > total)
        bad(std::string("part ") + what +
            " must be in order, non-overlapping and within the mesh's " + what);
      next = size_t{part.*first} + part.*count;
    }
  };
  ranges(&MeshPart::firstTriangle, &MeshPart::triangleCount, triangles.size() / 3, "triangles");
  ranges(&MeshPart::firstLine, &MeshPart::lineCount, lines.size() / 2, "lines");
  if (!texture.empty() &&
      texture.size() != static_cast<size_t>(textureWidth) * static_cast<size_t>(textureHeight) * 4)
    bad("texture must be width·height·4 bytes");
}

Renderer::Impl::Impl(const RendererOptions& opts) : options(opts) {
  if (opts.width <= 0 || opts.height <= 0 || opts.width > 16384 || opts.height > 16384)
    throw std::logic_error("render size must be within 1..16384");
  vk::ContextOptions co;
  co.validation = opts.validation;
  co.instanceExtensions = opts.instanceExtensions;
  co.needSwapchain = !opts.instanceExtensions.empty();
  ctx = std::make_unique<vk::Context>(co);

  VkSampleCountFlags supported = ctx->properties.limits.framebufferColorSampleCounts &
                                 ctx->properties.limits.framebufferDepthSampleCounts;
  // 0 = auto: a CPU rasterizer (lavapipe) pays about 2× per frame for 4 samples, a GPU nothing.
  const int wanted = opts.samples == 0 ? (ctx->info.type == "cpu" ? 1 : 4) : opts.samples;
  samples = (wanted >= 4 && (supported & VK_SAMPLE_COUNT_4_BIT)) ? VK_SAMPLE_COUNT_4_BIT
                                                                 : VK_SAMPLE_COUNT_1_BIT;
  VkDevice dev = ctx->device;
  frameFence = vk::createFence(dev);
  VkCommandBufferAllocateInfo ai{.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
                                 .commandPool = ctx->commandPool,
                                 .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
                                 .commandBufferCount = 1};
  VK_CHECK(vkAllocateCommandBuffers(dev, &ai, &frameCmd));
  for (Slot& slot : slots) {
    slot.fence = vk::createFence(dev);
    VK_CHECK(vkAllocateCommandBuffers(dev, &ai, &slot.cmd));
  }
  VkSamplerCreateInfo si{
      .sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO,
      .magFilter = VK_FILTER_LINEAR,
      .minFilter = VK_FILTER_LINEAR,
      .mipmapMode =
          VK_SAMPLER_MIPMAP_MODE_NEAREST,  // one bilinear lookup: lavapipe samples on the CPU
      .addressModeU = VK_SAMPLER_ADDRESS_MODE_REPEAT,
      .addressModeV = VK_SAMPLER_ADDRESS_MODE_REPEAT,
      .addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT,
      .maxLod = VK_LOD_CLAMP_NONE};
  VkSampler rawSampler;
  VK_CHECK(vkCreateSampler(dev, &si, nullptr, &rawSampler));
  sampler = vk::Sampler(dev, rawSampler);
  frameParams = Buffer(*ctx, sizeof(gpu::FrameParams),
                       VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT);
  std::memset(frameParams.mapped, 0, sizeof(gpu::FrameParams));
  createPipelines();
  createTargets(opts.width, opts.height);
  const uint8_t white[4] = {255, 255, 255, 255};
  uploadTexture(1, 1, white);
  hasTexture = false;
}

Renderer::Impl::~Impl() {
  // The members release themselves (in reverse order, ctx last: it is declared first) once
  // the device has finished with them.
  if (ctx && ctx->device) vkDeviceWaitIdle(ctx->device);
}

namespace {
vk::DescriptorSetLayout storageLayout(VkDevice dev, uint32_t count, VkShaderStageFlags stages,
                                      bool withSampler = false) {
  std::vector<VkDescriptorSetLayoutBinding> b;
  for (uint32_t i = 0; i < count; ++i)
    b.push_back({i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, stages, nullptr});
  if (withSampler)
    b.push_back({count, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                 nullptr});
  VkDescriptorSetLayoutCreateInfo ci{.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                     .bindingCount = static_cast<uint32_t>(b.size()),
                                     .pBindings = b.data()};
  VkDescriptorSetLayout l;
  VK_CHECK(vkCreateDescriptorSetLayout(dev, &ci, nullptr, &l));
  return {dev, l};
}

vk::PipelineLayout pipelineLayout(VkDevice dev, VkDescriptorSetLayout set, uint32_t pushBytes,
                                  VkShaderStageFlags pushStages) {
  VkPushConstantRange range{pushStages, 0, pushBytes};
  VkPipelineLayoutCreateInfo ci{.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO,
                                .setLayoutCount = 1,
                                .pSetLayouts = &set,
                                .pushConstantRangeCount = pushBytes ? 1u : 0u,
                                .pPushConstantRanges = pushBytes ? &range : nullptr};
  VkPipelineLayout l;
  VK_CHECK(vkCreatePipelineLayout(dev, &ci, nullptr, &l));
  return {dev, l};
}

vk::Pipeline computePipeline(VkDevice dev, VkPipelineLayout layout, const uint32_t* code,
                             size_t bytes) {
  const vk::ShaderModule m = vk::createShader(dev, code, bytes);
  VkComputePipelineCreateInfo ci{
      .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
      .stage = {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                .stage = VK_SHADER_STAGE_COMPUTE_BIT,
                .module = m,
                .pName = "main"},
      .layout = layout};
  VkPipeline p;
  VkResult r = vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &ci, nullptr, &p);
  if (r != VK_SUCCESS) vk::fail(r, "vkCreateComputePipelines", __FILE__, __LINE__);
  return {dev, p};
}

struct GraphicsDesc {
  const uint32_t* vert;
  size_t vertBytes;
  const uint32_t* frag;
  size_t fragBytes;
  VkPrimitiveTopology topology;
  bool depthTest;
};

vk::Pipeline graphicsPipeline(VkDevice dev, VkPipelineLayout layout, const GraphicsDesc& d,
                              VkSampleCountFlagBits samples, VkFormat color, VkFormat depth) {
  // Owned: a throw creating the second module or the pipeline releases the first.
  const vk::ShaderModule vs = vk::createShader(dev, d.vert, d.vertBytes);
  const vk::ShaderModule fs = vk::createShader(dev, d.frag, d.fragBytes);
  VkPipelineShaderStageCreateInfo stages[2] = {
      {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
       .stage = VK_SHADER_STAGE_VERTEX_BIT,
       .module = vs,
       .pName = "main"},
      {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
       .stage = VK_SHADER_STAGE_FRAGMENT_BIT,
       .module = fs,
       .pName = "main"}};
  VkPipelineVertexInputStateCreateInfo vi{
      .sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  VkPipelineInputAssemblyStateCreateInfo ia{
      .sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO, .topology = d.topology};
  VkPipelineViewportStateCreateInfo vp{
      .sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO,
      .viewportCount = 1,
      .scissorCount = 1};
  // Back faces culled: on lavapipe this saves about a third of the frame (the far side of
  // the head is never rasterised), and an open mouth without a mouth bag shows a dark opening
  // instead of the inside of the skull. Points (overlay) are not culled.
  VkPipelineRasterizationStateCreateInfo rs{
      .sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO,
      .polygonMode = VK_POLYGON_MODE_FILL,
      .cullMode = d.topology == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST
                      ? VkCullModeFlags(VK_CULL_MODE_BACK_BIT)
                      : VkCullModeFlags(VK_CULL_MODE_NONE),
      .frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE,
      .lineWidth = 1.0f};
  VkPipelineMultisampleStateCreateInfo ms{
      .sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO,
      .rasterizationSamples = samples};
  VkPipelineDepthStencilStateCreateInfo ds{
      .sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO,
      .depthTestEnable = d.depthTest,
      .depthWriteEnable = d.depthTest,
      .depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL};
  VkPipelineColorBlendAttachmentState cba{.colorWriteMask = 0xF};
  VkPipelineColorBlendStateCreateInfo cb{
      .sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO,
      .attachmentCount = 1,
      .pAttachments = &cba};
  VkDynamicState dyn[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dy{.sType = VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO,
                                      .dynamicStateCount = 2,
                                      .pDynamicStates = dyn};
  VkPipelineRenderingCreateInfo ri{.sType = VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO,
                                   .colorAttachmentCount = 1,
                                   .pColorAttachmentFormats = &color,
                                   .depthAttachmentFormat = depth};
  VkGraphicsPipelineCreateInfo ci{.sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO,
                                  .pNext = &ri,
                                  .stageCount = 2,
                                  .pStages = stages,
                                  .pVertexInputState = &vi,
                                  .pInputAssemblyState = &ia,
                                  .pViewportState = &vp,
                                  .pRasterizationState = &rs,
                                  .pMultisampleState = &ms,
                                  .pDepthStencilState = &ds,
                                  .pColorBlendState = &cb,
                                  .pDynamicState = &dy,
                                  .layout = layout};
  VkPipeline p;
  VkResult r = vkCreateGraphicsPipelines(dev, VK_NULL_HANDLE, 1, &ci, nullptr, &p);
  if (r != VK_SUCCESS) vk::fail(r, "vkCreateGraphicsPipelines", __FILE__, __LINE__);
  return {dev, p};
}
}  // namespace

void Renderer::Impl::createPipelines() {
  VkDevice dev = ctx->device;
  const VkShaderStageFlags gfx = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  deformSetLayout = storageLayout(dev, 9, VK_SHADER_STAGE_COMPUTE_BIT);
  normalsSetLayout = storageLayout(dev, 4, VK_SHADER_STAGE_COMPUTE_BIT);
  faceSetLayout = storageLayout(dev, 3, VK_SHADER_STAGE_VERTEX_BIT, true);
  pointsSetLayout = storageLayout(dev, 2, VK_SHADER_STAGE_VERTEX_BIT);
  deformLayout = pipelineLayout(dev, deformSetLayout, 0, 0);
  normalsLayout = pipelineLayout(dev, normalsSetLayout, 4, VK_SHADER_STAGE_COMPUTE_BIT);
  faceLayout = pipelineLayout(dev, faceSetLayout, sizeof(gpu::ShadePush), gfx);
  pointsLayout = pipelineLayout(dev, pointsSetLayout, sizeof(gpu::ShadePush), gfx);
  deformPipeline = computePipeline(dev, deformLayout, spv_deform_comp, sizeof spv_deform_comp);
  normalsPipeline = computePipeline(dev, normalsLayout, spv_normals_comp, sizeof spv_normals_comp);
  facePipeline = graphicsPipeline(dev, faceLayout,
                                  {spv_face_vert, sizeof spv_face_vert, spv_face_frag,
                                   sizeof spv_face_frag, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, true},
                                  samples, kColorFormat, depthFormat);
  // The line overlay reads only binding 0 (positions) of the points set.
  linesPipeline = graphicsPipeline(dev, pointsLayout,
                                   {spv_lines_vert, sizeof spv_lines_vert, spv_lines_frag,
                                    sizeof spv_lines_frag, VK_PRIMITIVE_TOPOLOGY_LINE_LIST, false},
                                   samples, kColorFormat, depthFormat);
  pointsPipeline =
      graphicsPipeline(dev, pointsLayout,
                       {spv_points_vert, sizeof spv_points_vert, spv_points_frag,
                        sizeof spv_points_frag, VK_PRIMITIVE_TOPOLOGY_POINT_LIST, false},
                       samples, kColorFormat, depthFormat);

  VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 32},
                                   {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 2}};
  VkDescriptorPoolCreateInfo pci{.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO,
                                 .maxSets = 4,
                                 .poolSizeCount = 2,
                                 .pPoolSizes = sizes};
  VkDescriptorPool pool;
  VK_CHECK(vkCreateDescriptorPool(dev, &pci, nullptr, &pool));
  descriptorPool = vk::DescriptorPool(dev, pool);
  VkDescriptorSetLayout layouts[4] = {deformSetLayout, normalsSetLayout, faceSetLayout,
                                      pointsSetLayout};
  VkDescriptorSet sets[4];
  VkDescriptorSetAllocateInfo dai{.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                  .descriptorPool = descriptorPool,
                                  .descriptorSetCount = 4,
                                  .pSetLayouts = layouts};
  VK_CHECK(vkAllocateDescriptorSets(dev, &dai, sets));
  deformSet = sets[0];
  normalsSet = sets[1];
  faceSet = sets[2];
  pointsSet = sets[3];
}

void Renderer::Impl::createTargets(int w, int h) {
  vkDeviceWaitIdle(ctx->device);
  width = w;
  height = h;
  const auto uw = static_cast<uint32_t>(w), uh = static_cast<uint32_t>(h);
  // Transfer usage on the attachments: the frozen-parts layer is copied out of and into them.
  const VkImageUsageFlags copies =
      VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  if (samples != VK_SAMPLE_COUNT_1_BIT)
    msaaColor = Image(*ctx, uw, uh, kColorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | copies,
                      samples, VK_IMAGE_ASPECT_COLOR_BIT);
  depth = Image(*ctx, uw, uh, depthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | copies,
                samples, VK_IMAGE_ASPECT_DEPTH_BIT);
  resolved = Image(*ctx, uw, uh, kColorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | copies,
                   VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
  layerColor.reset();
  layerDepth.reset();
  layerValid = false;
  discardInFlight();
  for (Slot& slot : slots)
    slot.readback =
        Buffer(*ctx, static_cast<VkDeviceSize>(w) * h * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
  image.width = w;
  image.height = h;
  image.pixels.assign(static_cast<size_t>(w) * h * 4, 0);
}

void Renderer::Impl::uploadTexture(int w, int h, const uint8_t* rgba) {
  uint32_t mips = 1;
  while ((std::max(w, h) >> mips) > 0) ++mips;
  VkFormatProperties fp;
  vkGetPhysicalDeviceFormatProperties(ctx->physical, kColorFormat, &fp);
  if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT)) mips = 1;
  texture = Image(*ctx, static_cast<uint32_t>(w), static_cast<uint32_t>(h), kColorFormat,
                  VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                      VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                  VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_COLOR_BIT, mips);
  const size_t bytes = static_cast<size_t>(w) * h * 4;
  Buffer staging(*ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
  staging.write(rgba, bytes);
  ctx->submitAndWait([&](VkCommandBuffer cmd) {
    const VkImageAspectFlags color = VK_IMAGE_ASPECT_COLOR_BIT;
    vk::imageBarrier(cmd, texture.image, color, VK_IMAGE_LAYOUT_UNDEFINED,
                     VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_NONE, 0,
                     VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
    VkBufferImageCopy region{
        .imageSubresource = {color, 0, 0, 1},
        .imageExtent = {static_cast<uint32_t>(w), static_cast<uint32_t>(h), 1}};
    vkCmdCopyBufferToImage(cmd, staging.buffer, texture.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                           1, &region);
    // Mip chain by successive linear blits (texture minification at small render sizes).
    int mw = w, mh = h;
    for (uint32_t m = 1; m < mips; ++m) {
      vk::imageBarrier(cmd, texture.image, color, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                       VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                       VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                       VK_ACCESS_2_TRANSFER_READ_BIT, m - 1, 1);
      const int nw = std::max(1, mw / 2), nh = std::max(1, mh / 2);
      VkImageBlit blit{.srcSubresource = {color, m - 1, 0, 1},
                       .srcOffsets = {{0, 0, 0}, {mw, mh, 1}},
                       .dstSubresource = {color, m, 0, 1},
                       .dstOffsets = {{0, 0, 0}, {nw, nh, 1}}};
      vkCmdBlitImage(cmd, texture.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, texture.image,
                     VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
      mw = nw;
      mh = nh;
    }
    if (mips > 1)
      vk::imageBarrier(cmd, texture.image, color, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                       VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                       VK_ACCESS_2_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                       VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, 0, mips - 1);
    vk::imageBarrier(cmd, texture.image, color, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                     VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                     VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                     VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, mips - 1, 1);
  });
  hasTexture = true;
}

void Renderer::Impl::updateDescriptors() {
  std::vector<VkDescriptorBufferInfo> infos;
  std::vector<VkWriteDescriptorSet> writes;
  infos.reserve(32);
  auto add = [&](VkDescriptorSet set, uint32_t binding, const Buffer& b) {
    infos.push_back({b.buffer, 0, VK_WHOLE_SIZE});
    writes.push_back({.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET,
                      .dstSet = set,
                      .dstBinding = binding,
                      .descriptorCount = 1,
                      .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                      .pBufferInfo = &infos.back()});
  };
  const Buffer* deformBuffers[9] = {&frameParams,   &rest,       &basisOffsets,
                                    &basisEntries,  &mapOffsets, &mapEntries,
                                    &controlPoints, &skin,       &positions};
  for (uint32_t i = 0; i < 9; ++i) add(deformSet, i, *deformBuffers[i]);
  const Buffer* normalBuffers[4] = {&positions, &adjOffsets, &adjEdges, &normals};
  for (uint32_t i = 0; i < 4; ++i) add(normalsSet, i, *normalBuffers[i]);
  add(faceSet, 0, positions);
  add(faceSet, 1, normals);
  add(faceSet, 2, corners);
  add(pointsSet, 0, positions);
  add(pointsSet, 1, marked);
  VkDescriptorImageInfo ii{sampler, texture.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  writes.push_back({.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET,
                    .dstSet = faceSet,
                    .dstBinding = 3,
                    .descriptorCount = 1,
                    .descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
                    .pImageInfo = &ii});
  vkUpdateDescriptorSets(ctx->device, static_cast<uint32_t>(writes.size()), writes.data(), 0,
                         nullptr);
}

namespace {
template <class T>
Buffer uploadArray(vk::Context& ctx, const std::vector<T>& data, VkBufferUsageFlags usage) {
  Buffer b(ctx, data.size() * sizeof(T), usage);
  b.write(data.data(), data.size() * sizeof(T));
  return b;
}
}  // namespace

void Renderer::Impl::fillFrameParams(const FrameInput& frame, gpu::FrameParams& p) const {
  p.vertexCount = vertexCount;
  p.coefficientCount = coefficientCount;
  p.controlPointCount = controlPointCount;
  p.boneCount = boneCount;
  for (uint32_t k = 0; k < coefficientCount; ++k)
    p.coefficients[k] = k < frame.coefficients.size() ? frame.coefficients[k] : 0.0f;
  const Bone identity;
  for (uint32_t b = 0; b < boneCount; ++b) {
    const Bone& bone = b < frame.bones.size() ? frame.bones[b] : identity;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) p.bones[3 * b + static_cast<uint32_t>(r)][c] = bone.m[r * 4 + c];
  }
}

void Renderer::Impl::writeFrame(const FrameInput& frame) {
  fillFrameParams(frame, *static_cast<gpu::FrameParams*>(frameParams.mapped));
}

void Renderer::Impl::recordDeform(VkCommandBuffer cmd) {
  const uint32_t groups = (vertexCount + 63) / 64;
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, deformPipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, deformLayout, 0, 1, &deformSet, 0,
                          nullptr);
  vkCmdDispatch(cmd, groups, 1, 1);
  vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                    VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                    VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, normalsPipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, normalsLayout, 0, 1, &normalsSet, 0,
                          nullptr);
  vkCmdPushConstants(cmd, normalsLayout, VK_SHADER_STAGE_COMPUTE_BIT, 0, 4, &vertexCount);
  vkCmdDispatch(cmd, groups, 1, 1);
  pending.memory(VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                 VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_HOST_BIT,
                 VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_HOST_READ_BIT);
}

void Renderer::Impl::recordDraw(VkCommandBuffer cmd, const Camera& camera) {
  const VkImageAspectFlags color = VK_IMAGE_ASPECT_COLOR_BIT,
                           depthAspect = VK_IMAGE_ASPECT_DEPTH_BIT;
  const bool msaa = samples != VK_SAMPLE_COUNT_1_BIT;
  const VkImage colorTarget = msaa ? msaaColor.image : resolved.image;
  const VkPipelineStageFlags2 attachStage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
  const VkPipelineStageFlags2 depthStages =
      VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
  const VkAccessFlags2 colorRw =
      VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
  const VkAccessFlags2 depthRw = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                                 VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  // Earlier frames' attachment writes, readback copies and blits of the same images.
  const VkPipelineStageFlags2 anyStage = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
  const VkAccessFlags2 anyWrite = VK_ACCESS_2_MEMORY_WRITE_BIT;

  const uint32_t frozen = hasMesh ? frozenParts & visibleParts & partMask() : 0u;
  const bool reuseLayer = frozen != 0 && layerValid && layerViewProj == camera.viewProj &&
                          layerPosition == camera.position;
  auto toAttachments = [&](VkImageLayout from, VkPipelineStageFlags2 srcStage,
                           VkAccessFlags2 srcAccess) {
    pending.image(colorTarget, color, from, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, srcStage,
                  srcAccess, attachStage, colorRw);
    pending.image(depth.image, depthAspect, from, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                  srcStage, srcAccess, depthStages, depthRw);
  };
  auto copyImages = [&](VkImage from, VkImage to, VkImageAspectFlags aspect) {
    VkImageCopy region{.srcSubresource = {aspect, 0, 0, 1},
                       .dstSubresource = {aspect, 0, 0, 1},
                       .extent = {static_cast<uint32_t>(width), static_cast<uint32_t>(height), 1}};
    vkCmdCopyImage(cmd, from, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, to,
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
  };
  auto pass = [&](bool clear, bool finalPass, uint32_t parts) {
    VkClearValue clearColor{};
    clearColor.color = {
        {options.background[0], options.background[1], options.background[2], 1.0f}};
    const VkAttachmentLoadOp load =
        clear ? VK_ATTACHMENT_LOAD_OP_CLEAR : VK_ATTACHMENT_LOAD_OP_LOAD;
    VkRenderingAttachmentInfo colorAtt{
        .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO,
        .imageView = msaa ? msaaColor.view : resolved.view,
        .imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
        .resolveMode = finalPass && msaa ? VK_RESOLVE_MODE_AVERAGE_BIT : VK_RESOLVE_MODE_NONE,
        .resolveImageView = finalPass && msaa ? resolved.view : VK_NULL_HANDLE,
        .resolveImageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
        .loadOp = load,
        // The capture pass keeps its samples for the layer; the final pass only its resolve.
        .storeOp =
            msaa && finalPass ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE,
        .clearValue = clearColor};
    VkClearValue clearDepth{};
    clearDepth.depthStencil = {1.0f, 0};
    VkRenderingAttachmentInfo depthAtt{
        .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO,
        .imageView = depth.view,
        .imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
        .loadOp = load,
        .storeOp = finalPass ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE,
        .clearValue = clearDepth};
    const VkExtent2D extent{static_cast<uint32_t>(width), static_cast<uint32_t>(height)};
    VkRenderingInfo ri{.sType = VK_STRUCTURE_TYPE_RENDERING_INFO,
                       .renderArea = {{0, 0}, extent},
                       .layerCount = 1,
                       .colorAttachmentCount = 1,
                       .pColorAttachments = &colorAtt,
                       .pDepthAttachment = &depthAtt};
    vkCmdBeginRendering(cmd, &ri);
    if (hasMesh) drawParts(cmd, camera, parts, finalPass);
    vkCmdEndRendering(cmd);
  };

  if (frozen != 0 && !reuseLayer) {
    if (!layerColor.image) {
      const auto uw = static_cast<uint32_t>(width), uh = static_cast<uint32_t>(height);
      const VkImageUsageFlags copies =
          VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
      // Attachment usage too: vk::Image always makes a view, which needs a view-capable usage.
      layerColor = Image(*ctx, uw, uh, kColorFormat, copies | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT,
                         samples, VK_IMAGE_ASPECT_COLOR_BIT);
      layerDepth =
          Image(*ctx, uw, uh, depthFormat, copies | VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                samples, VK_IMAGE_ASPECT_DEPTH_BIT);
    }
    // Capture: the frozen parts alone, copied into the layer; the attachments keep them and
    // the dynamic parts are drawn on top below.
    toAttachments(VK_IMAGE_LAYOUT_UNDEFINED, anyStage, anyWrite);
    pending.record(cmd);
    pass(true, false, frozen);
    pending.image(colorTarget, color, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                  VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, attachStage,
                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                  VK_ACCESS_2_TRANSFER_READ_BIT);
    pending.image(depth.image, depthAspect, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                  VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, depthStages,
                  VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                  VK_ACCESS_2_TRANSFER_READ_BIT);
    for (const vk::Image* layer : {&layerColor, &layerDepth})
      pending.image(layer->image, layer == &layerColor ? color : depthAspect,
                    VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, anyStage,
                    VK_ACCESS_2_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                    VK_ACCESS_2_TRANSFER_WRITE_BIT);
    pending.record(cmd);
    copyImages(colorTarget, layerColor.image, color);
    copyImages(depth.image, layerDepth.image, depthAspect);
    toAttachments(VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0);
    for (const vk::Image* layer : {&layerColor, &layerDepth})
      pending.image(layer->image, layer == &layerColor ? color : depthAspect,
                    VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                    VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                    VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
    layerValid = true;
    layerViewProj = camera.viewProj;
    layerPosition = camera.position;
  } else if (reuseLayer) {
    // Reuse: start from a copy of the layer instead of a clear.
    pending.image(colorTarget, color, VK_IMAGE_LAYOUT_UNDEFINED,
                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, anyStage, anyWrite,
                  VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
    pending.image(depth.image, depthAspect, VK_IMAGE_LAYOUT_UNDEFINED,
                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, anyStage, anyWrite,
                  VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
    pending.record(cmd);
    copyImages(layerColor.image, colorTarget, color);
    copyImages(layerDepth.image, depth.image, depthAspect);
    toAttachments(VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                  VK_ACCESS_2_TRANSFER_WRITE_BIT);
  } else {
    toAttachments(VK_IMAGE_LAYOUT_UNDEFINED, anyStage, anyWrite);
  }
  if (msaa)  // the resolve target; the previous frame's readback/blit of it must be done
    pending.image(resolved.image, color, VK_IMAGE_LAYOUT_UNDEFINED,
                  VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, anyStage, anyWrite, attachStage,
                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
  pending.record(cmd);
  pass(frozen == 0, true, hasMesh ? visibleParts & partMask() & ~frozen : 0u);
  pending.image(resolved.image, color, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, attachStage,
                VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                VK_ACCESS_2_TRANSFER_READ_BIT);
}

void Renderer::Impl::drawParts(VkCommandBuffer cmd, const Camera& camera, uint32_t parts,
                               bool withPoints) {
  VkViewport vp{0, 0, static_cast<float>(width), static_cast<float>(height), 0.0f, 1.0f};
  VkRect2D sc{{0, 0}, {static_cast<uint32_t>(width), static_cast<uint32_t>(height)}};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);
  gpu::ShadePush push{};
  std::memcpy(push.viewProj, camera.viewProj.data(), sizeof push.viewProj);
  for (int i = 0; i < 3; ++i) {
    push.cameraPos[i] = camera.position[static_cast<size_t>(i)];
    push.cameraRight[i] = camera.right[static_cast<size_t>(i)];
    push.cameraUp[i] = camera.up[static_cast<size_t>(i)];
  }
  push.cameraUp[3] = hasTexture ? 1.0f : 0.0f;
  const VkShaderStageFlags gfx = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  if (parts != 0) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, facePipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, faceLayout, 0, 1, &faceSet, 0,
                            nullptr);
    vkCmdPushConstants(cmd, faceLayout, gfx, 0, sizeof push, &push);
    vkCmdBindIndexBuffer(cmd, renderIndices.buffer, 0, VK_INDEX_TYPE_UINT32);
    // Neighbouring visible parts go in one draw.
    for (size_t p = 0; p < partRanges.size();) {
      if (!(parts >> p & 1u)) {
        ++p;
        continue;
      }
      const uint32_t first = partRanges[p].firstIndex;
      uint32_t count = 0;
      for (; p < partRanges.size() && (parts >> p & 1u); ++p) count += partRanges[p].indexCount;
      if (count > 0) vkCmdDrawIndexed(cmd, count, 1, first, 0, 0);
    }
    bool linesBound = false;
    for (size_t p = 0; p < partRanges.size(); ++p) {
      if (!(parts >> p & 1u) || partRanges[p].lineIndexCount == 0) continue;
      if (!linesBound) {
        gpu::ShadePush linePush = push;
        std::memcpy(&linePush.cameraRight[3], &lineColor, 4);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, linesPipeline);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pointsLayout, 0, 1,
                                &pointsSet, 0, nullptr);
        vkCmdPushConstants(cmd, pointsLayout, gfx, 0, sizeof linePush, &linePush);
        vkCmdBindIndexBuffer(cmd, lineIndices.buffer, 0, VK_INDEX_TYPE_UINT32);
        linesBound = true;
      }
      vkCmdDrawIndexed(cmd, partRanges[p].lineIndexCount, 1, partRanges[p].firstLineIndex, 0, 0);
    }
  }
  if (withPoints && markedCount > 0) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pointsPipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pointsLayout, 0, 1, &pointsSet, 0,
                            nullptr);
    vkCmdPushConstants(cmd, pointsLayout, gfx, 0, sizeof push, &push);
    vkCmdDraw(cmd, markedCount, 1, 0, 0);
  }
}

VkCommandBuffer Renderer::Impl::beginFrame() {
  VK_CHECK(vkResetCommandBuffer(frameCmd, 0));
  VkCommandBufferBeginInfo bi{.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                              .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
  VK_CHECK(vkBeginCommandBuffer(frameCmd, &bi));
  return frameCmd;
}

void Renderer::Impl::submitFrame(VkCommandBuffer cmd, const VkSemaphoreSubmitInfo* wait,
                                 const VkSemaphoreSubmitInfo* signal) {
  VK_CHECK(vkEndCommandBuffer(cmd));
  VK_CHECK(vkResetFences(ctx->device, 1, frameFence.ptr()));
  VkCommandBufferSubmitInfo cbi{.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO,
                                .commandBuffer = cmd};
  VkSubmitInfo2 si{.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO_2,
                   .waitSemaphoreInfoCount = wait ? 1u : 0u,
                   .pWaitSemaphoreInfos = wait,
                   .commandBufferInfoCount = 1,
                   .pCommandBufferInfos = &cbi,
                   .signalSemaphoreInfoCount = signal ? 1u : 0u,
                   .pSignalSemaphoreInfos = signal};
  VK_CHECK(vkQueueSubmit2(ctx->queue, 1, &si, frameFence));
  ctx->waitFence(frameFence, "a frame");
}

// ---- public API ----

Renderer::Renderer(const RendererOptions& options) : m_impl(std::make_unique<Impl>(options)) {}
Renderer::~Renderer() = default;
const DeviceInfo& Renderer::device() const {
  return m_impl->ctx->info;
}
int Renderer::validationMessageCount() const {
  return m_impl->ctx->validationMessages();
}
int Renderer::width() const {
  return m_impl->width;
}
int Renderer::height() const {
  return m_impl->height;
}

void Renderer::resize(int width, int height) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw std::logic_error("render size must be within 1..16384");
  if (width == m_impl->width && height == m_impl->height) return;
  m_impl->createTargets(width, height);
}

void Renderer::setMesh(const DeformableMesh& mesh) {
  mesh.validate();
  Impl& s = *m_impl;
  vk::Context& ctx = *s.ctx;
  vkDeviceWaitIdle(ctx.device);
  s.discardInFlight();
  const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  const auto V = static_cast<uint32_t>(mesh.vertexCount());
  const auto K = static_cast<uint32_t>(mesh.coefficientCount);

  std::vector<float> rest4(4 * size_t{V});
  for (uint32_t i = 0; i < V; ++i) {
    for (int c = 0; c < 3; ++c)
      rest4[4 * i + static_cast<uint32_t>(c)] = mesh.rest[3 * i + static_cast<uint32_t>(c)];
    rest4[4 * i + 3] = 1.0f;
  }
  s.rest = uploadArray(ctx, rest4, storage);

  // Basis: per vertex, the coefficients that move it (exact; zero columns dropped).
  const pack::BasisRows basis = pack::basisRows(mesh.basis, V, K);
  s.basisOffsets = uploadArray(ctx, basis.offsets, storage);
  s.basisEntries = uploadArray(ctx, basis.entries, storage);

  // Control map.
  s.controlPointCount =
      mesh.controlMap.offsets.empty() ? 0u : static_cast<uint32_t>(mesh.controlPointCount);
  if (s.controlPointCount > 0) {
    std::vector<uint32_t> cal(2 * mesh.controlMap.columns.size());
    for (size_t e = 0; e < mesh.controlMap.columns.size(); ++e) {
      cal[2 * e] = mesh.controlMap.columns[e];
      std::memcpy(&cal[2 * e + 1], &mesh.controlMap.values[e], 4);
    }
    s.mapOffsets = uploadArray(ctx, mesh.controlMap.offsets, storage);
    s.mapEntries = uploadArray(ctx, cal, storage);
    s.controlPoints = Buffer(ctx, size_t{s.controlPointCount} * 16, storage);
    std::memset(s.controlPoints.mapped, 0, size_t{s.controlPointCount} * 16);
  } else {
    s.mapOffsets = Buffer(ctx, 16, storage);
    s.mapEntries = Buffer(ctx, 16, storage);
    s.controlPoints = Buffer(ctx, 16, storage);
  }

  // Rigid slots.
  std::vector<gpu::SkinSlots> slots(V);
  for (uint32_t i = 0; i < V; ++i)
    for (int k = 0; k < 4; ++k) {
      const size_t at = size_t{i} * 4 + static_cast<size_t>(k);
      slots[i].bone[k] = mesh.skinBone.empty() ? -1 : mesh.skinBone[at];
      slots[i].weight[k] = mesh.skinWeight.empty() ? 0.0f : mesh.skinWeight[at];
    }
  s.skin = uploadArray(ctx, slots, storage);
  s.positions = Buffer(ctx, size_t{V} * 16, storage);
  s.normals = Buffer(ctx, size_t{V} * 16, storage);

  const pack::NormalAdjacency adjacency = pack::normalAdjacency(mesh.triangles, V);
  s.adjOffsets = uploadArray(ctx, adjacency.offsets, storage);
  s.adjEdges = uploadArray(ctx, adjacency.edges, storage);

  const pack::RenderCorners render =
      pack::renderCorners(mesh.triangles, mesh.cornerUv, mesh.material, V);
  s.corners = uploadArray(ctx, render.corners, storage);
  s.renderIndices = uploadArray(ctx, render.indices, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  s.renderIndexCount = static_cast<uint32_t>(render.indices.size());
  s.partRanges.clear();
  if (mesh.parts.empty())
    s.partRanges.push_back({0u, s.renderIndexCount, 0u, static_cast<uint32_t>(mesh.lines.size())});
  for (const MeshPart& part : mesh.parts)
    s.partRanges.push_back(
        {3 * part.firstTriangle, 3 * part.triangleCount, 2 * part.firstLine, 2 * part.lineCount});
  s.lineIndices = mesh.lines.empty()
                      ? Buffer()
                      : uploadArray(ctx, mesh.lines, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  s.lineColor = 0;
  for (int c = 0; c < 4; ++c)
    s.lineColor |= static_cast<uint32_t>(std::lround(
                       std::clamp(mesh.lineColor[static_cast<size_t>(c)], 0.0f, 1.0f) * 255.0f))
                   << (8 * c);
  s.layerValid = false;
  if (!s.marked.buffer) s.marked = Buffer(ctx, 16, storage);

  if (!mesh.texture.empty()) {
    s.uploadTexture(mesh.textureWidth, mesh.textureHeight, mesh.texture.data());
  } else {
    const uint8_t white[4] = {255, 255, 255, 255};
    s.uploadTexture(1, 1, white);
    s.hasTexture = false;
  }
  s.vertexCount = V;
  s.coefficientCount = K;
  s.boneCount = static_cast<uint32_t>(mesh.boneCount);
  s.hasMesh = true;
  s.updateDescriptors();
}

void Renderer::setControlPoints(const std::vector<float>& points) {
  Impl& s = *m_impl;
  if (points.size() != 3 * size_t{s.controlPointCount})
    throw std::logic_error(
        "setControlPoints: expected #C×3 = " + std::to_string(3 * s.controlPointCount) +
        " floats, got " + std::to_string(points.size()));
  vkDeviceWaitIdle(s.ctx->device);  // the previous frame may still read them
  auto* dst = static_cast<float*>(s.controlPoints.mapped);
  for (uint32_t j = 0; j < s.controlPointCount; ++j) {
    for (int c = 0; c < 3; ++c)
      dst[4 * j + static_cast<uint32_t>(c)] = points[3 * j + static_cast<uint32_t>(c)];
    dst[4 * j + 3] = 1.0f;
  }
}

void Renderer::setVisibleParts(uint32_t mask) {
  if (mask != m_impl->visibleParts) m_impl->layerValid = false;
  m_impl->visibleParts = mask;
}

void Renderer::setFrozenParts(uint32_t mask) {
  if (mask != m_impl->frozenParts) m_impl->layerValid = false;
  m_impl->frozenParts = mask;
}

void Renderer::invalidateFrozenParts() {
  m_impl->layerValid = false;
}

void Renderer::setMarkedVertices(const std::vector<uint32_t>& vertices) {
  Impl& s = *m_impl;
  for (uint32_t v : vertices)
    if (v >= s.vertexCount) throw std::logic_error("setMarkedVertices: vertex index out of range");
  // Called every frame by the edit view; rebuilding the buffer means waiting for the device.
  if (s.hasMesh && vertices == s.markedVertices && s.marked.buffer) return;
  vkDeviceWaitIdle(s.ctx->device);
  s.marked =
      Buffer(*s.ctx, std::max<size_t>(vertices.size(), 1) * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  s.marked.write(vertices.data(), vertices.size() * 4);
  s.markedCount =
      s.ctx->largePoints || vertices.empty() ? static_cast<uint32_t>(vertices.size()) : 0u;
  s.markedVertices = vertices;
  if (s.hasMesh) s.updateDescriptors();
}

void Renderer::submit(const FrameInput& frame, const Camera& camera) {
  Impl& s = *m_impl;
  if (s.inFlightCount >= 2) throw std::logic_error("Renderer::submit: two frames in flight");
  const int k = s.nextSlot;
  s.nextSlot ^= 1;
  Impl::Slot& slot = s.slots[static_cast<size_t>(k)];
  VK_CHECK(vkResetCommandBuffer(slot.cmd, 0));
  VkCommandBufferBeginInfo bi{.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                              .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
  VK_CHECK(vkBeginCommandBuffer(slot.cmd, &bi));
  VkCommandBuffer cmd = slot.cmd;
  // The frame before may still be running: all it reads and writes (parameters, positions,
  // targets) is done before this frame's first command.
  vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_MEMORY_WRITE_BIT,
                    VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
                    VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT);
  if (s.hasMesh) {
    // In the command buffer, not the mapped buffer, which the frame before may still read.
    gpu::FrameParams p{};
    s.fillFrameParams(frame, p);
    vkCmdUpdateBuffer(cmd, s.frameParams.buffer, 0, sizeof p, &p);
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
    s.recordDeform(cmd);
  }
  s.recordDraw(cmd, camera);
  s.pending.record(cmd);
  VkBufferImageCopy region{
      .imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
      .imageExtent = {static_cast<uint32_t>(s.width), static_cast<uint32_t>(s.height), 1}};
  vkCmdCopyImageToBuffer(cmd, s.resolved.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                         slot.readback.buffer, 1, &region);
  vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                    VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
  VK_CHECK(vkEndCommandBuffer(cmd));
  VK_CHECK(vkResetFences(s.ctx->device, 1, slot.fence.ptr()));
  VkCommandBufferSubmitInfo cbi{.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO,
                                .commandBuffer = cmd};
  VkSubmitInfo2 si{.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO_2,
                   .commandBufferInfoCount = 1,
                   .pCommandBufferInfos = &cbi};
  VK_CHECK(vkQueueSubmit2(s.ctx->queue, 1, &si, slot.fence));
  s.inFlight[static_cast<size_t>(s.inFlightCount++)] = k;
}

const RgbaImage& Renderer::collect() {
  Impl& s = *m_impl;
  if (s.inFlightCount == 0) throw std::logic_error("Renderer::collect: no frame in flight");
  const int k = s.inFlight[0];
  s.inFlight[0] = s.inFlight[1];
  --s.inFlightCount;
  Impl::Slot& slot = s.slots[static_cast<size_t>(k)];
  s.ctx->waitFence(slot.fence, "a frame");
  std::memcpy(s.image.pixels.data(), slot.readback.mapped, s.image.pixels.size());
  return s.image;
}

int Renderer::framesInFlight() const {
  return m_impl->inFlightCount;
}

const RgbaImage& Renderer::render(const FrameInput& frame, const Camera& camera) {
  if (m_impl->inFlightCount > 0)
    throw std::logic_error("Renderer::render: collect() the frames in flight first");
  submit(frame, camera);
  return collect();
}

std::vector<float> Renderer::deform(const FrameInput& frame) {
  Impl& s = *m_impl;
  if (!s.hasMesh) throw std::logic_error("Renderer::deform: no mesh");
  if (s.inFlightCount > 0) throw std::logic_error("Renderer::deform: frames in flight");
  VkCommandBuffer cmd = s.beginFrame();
  s.writeFrame(frame);
  s.recordDeform(cmd);
  s.pending.record(cmd);
  s.submitFrame(cmd);
  std::vector<float> out(3 * size_t{s.vertexCount});
  const auto* p = static_cast<const float*>(s.positions.mapped);
  for (uint32_t i = 0; i < s.vertexCount; ++i)
    for (int c = 0; c < 3; ++c)
      out[3 * i + static_cast<uint32_t>(c)] = p[4 * i + static_cast<uint32_t>(c)];
  return out;
}

}  // namespace engine
