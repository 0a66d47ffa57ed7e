// Shared buffer layouts of the deformation and shading passes. The C++ mirror is
// engine/src/gpu_layout.h (static_asserts keep the two in step).
#ifndef TH_LAYOUT_GLSL
#define TH_LAYOUT_GLSL

const uint kMaxBones = 16u;
const uint kMaxCoefficients = 256u;

// Per-frame parameters of the deformation (std430).
struct FrameParams {
  uint vertexCount;
  uint coefficientCount;
  uint controlPointCount;  // 0: the base is the rest positions, else H·C'
  uint boneCount;
  vec4 bones[3 * kMaxBones];  // 3×4 row-major: rows r0,r1,r2; p' = (r·(p,1))
  float coefficients[kMaxCoefficients];
};

// Up to four rigid slots per vertex, applied in slot order: p += w·(R·p + t − p).
struct SkinSlots {
  ivec4 bone;   // -1: unused slot
  vec4 weight;
};

// A vertex of the render mesh: a (position index, uv, material) corner combination.
struct RenderVertex {
  uint source;    // index into the deformed positions
  uint material;  // 0 skin, 1 eye, 2 teeth/mouth
  vec2 uv;
};

// Graphics push constants (112 bytes of the 128 allowed).
struct ShadePush {
  mat4 viewProj;
  vec4 cameraPos;    // xyz world position
  vec4 cameraRight;  // xyz, w: line colour, RGBA8 packed (lines pipeline)
  vec4 cameraUp;     // xyz, w: 1 when the mesh has a texture
};

#endif
