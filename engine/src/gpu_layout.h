#pragma once
// C++ mirrors of shaders/include/layout.glsl (std430). Keep both in step; the static_asserts
// catch size drift.
#include <cstdint>

#include "engine/deformable_mesh.h"

namespace engine::gpu {

struct FrameParams {
  uint32_t vertexCount;
  uint32_t coefficientCount;
  uint32_t controlPointCount;
  uint32_t boneCount;
  float bones[3 * kMaxBones][4];
  float coefficients[kMaxCoefficients];
};
static_assert(sizeof(FrameParams) == 16 + 3 * kMaxBones * 16 + kMaxCoefficients * 4);

struct SkinSlots {
  int32_t bone[4];
  float weight[4];
};
static_assert(sizeof(SkinSlots) == 32);

struct RenderVertex {
  uint32_t source;
  uint32_t material;
  float uv[2];
};
static_assert(sizeof(RenderVertex) == 16);

struct ShadePush {
  float viewProj[16];
  float cameraPos[4];
  float cameraRight[4];  // w: line colour, RGBA8 packed (lines pipeline)
  float cameraUp[4];
};
static_assert(sizeof(ShadePush) == 112);

}  // namespace engine::gpu
