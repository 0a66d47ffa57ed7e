#version 460
// Pulls the deformed position and normal of each render corner from the compute outputs.
#extension GL_GOOGLE_include_directive : require
#include "layout.glsl"

layout(push_constant) uniform Push { ShadePush pc; };
layout(std430, set = 0, binding = 0) readonly buffer Positions { vec4 positions[]; };
layout(std430, set = 0, binding = 1) readonly buffer Normals { vec4 normals[]; };
layout(std430, set = 0, binding = 2) readonly buffer Corners { RenderVertex corners[]; };

layout(location = 0) out vec3 vWorld;
layout(location = 1) out vec3 vNormal;
layout(location = 2) out vec2 vUv;
layout(location = 3) flat out uint vMaterial;

void main() {
  RenderVertex rv = corners[gl_VertexIndex];
  vec3 p = positions[rv.source].xyz;
  vWorld = p;
  vNormal = normals[rv.source].xyz;
  vUv = rv.uv;
  vMaterial = rv.material;
  gl_Position = pc.viewProj * vec4(p, 1.0);
}
