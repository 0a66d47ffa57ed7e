#version 460
// Per-vertex deformation, one invocation per vertex:
//   base_i = Σ_j H_ij·C'_j   (control map, sparse rows)  or the rest position
//   p_i    = base_i + Σ_k c_k·D_k,i                      (linear basis, sparse per vertex)
//   p_i   += w_s·(R_s·p_i + t_s − p_i)  for each rigid slot s, in slot order
// This is the same math, in the same order, as the CPU reference (faps::FaceRig::deform).
#extension GL_GOOGLE_include_directive : require
#include "layout.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = 0) readonly buffer Frame { FrameParams frame; };
layout(std430, set = 0, binding = 1) readonly buffer Rest { vec4 rest[]; };
layout(std430, set = 0, binding = 2) readonly buffer BasisOffsets { uint basisOffsets[]; };
// xyz: displacement per unit coefficient; w: the coefficient index (uint bits).
layout(std430, set = 0, binding = 3) readonly buffer BasisEntries { vec4 basisEntries[]; };
layout(std430, set = 0, binding = 4) readonly buffer MapOffsets { uint mapOffsets[]; };
// x: control point index, y: weight (float bits).
layout(std430, set = 0, binding = 5) readonly buffer MapEntries { uvec2 mapEntries[]; };
layout(std430, set = 0, binding = 6) readonly buffer ControlPoints { vec4 controlPoints[]; };
layout(std430, set = 0, binding = 7) readonly buffer Skin { SkinSlots skin[]; };
layout(std430, set = 0, binding = 8) writeonly buffer Out { vec4 positions[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= frame.vertexCount) return;

  vec3 p;
  if (frame.controlPointCount > 0u) {
    p = vec3(0.0);
    for (uint e = mapOffsets[i]; e < mapOffsets[i + 1u]; ++e) {
      uvec2 entry = mapEntries[e];
      p += uintBitsToFloat(entry.y) * controlPoints[entry.x].xyz;
    }
  } else {
    p = rest[i].xyz;
  }

  vec3 d = vec3(0.0);
  for (uint e = basisOffsets[i]; e < basisOffsets[i + 1u]; ++e) {
    vec4 entry = basisEntries[e];
    uint k = floatBitsToUint(entry.w);
    if (k < frame.coefficientCount) d += frame.coefficients[k] * entry.xyz;
  }
  p += d;

  SkinSlots s = skin[i];
  for (int slot = 0; slot < 4; ++slot) {
    int b = s.bone[slot];
    if (b < 0 || uint(b) >= frame.boneCount) continue;
    vec4 hp = vec4(p, 1.0);
    vec3 moved = vec3(dot(frame.bones[3 * b], hp), dot(frame.bones[3 * b + 1], hp),
                      dot(frame.bones[3 * b + 2], hp));
    p += s.weight[slot] * (moved - p);
  }
  positions[i] = vec4(p, 1.0);
}
