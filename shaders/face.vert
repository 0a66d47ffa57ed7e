#version 460
// Pulls the deformed position and normal of each render corner from the compute outputs and
// hands them to the fragment shader in view space (x right, y up, z towards the camera): the
// lights are fixed to the camera, so in view space their directions are constants the shader
// compiler folds, instead of per-fragment work (lavapipe runs fragments on the CPU).
#extension GL_GOOGLE_include_directive : require
#include "layout.glsl"

layout(push_constant) uniform Push { ShadePush pc; };
layout(std430, set = 0, binding = 0) readonly buffer Positions { vec4 positions[]; };
layout(std430, set = 0, binding = 1) readonly buffer Normals { vec4 normals[]; };
layout(std430, set = 0, binding = 2) readonly buffer Corners { RenderVertex corners[]; };

layout(location = 0) out vec3 vView;    // position relative to the camera, view axes
layout(location = 1) out vec3 vNormal;  // view axes
layout(location = 2) out vec2 vUv;
layout(location = 3) flat out uint vMaterial;

void main() {
  RenderVertex rv = corners[gl_VertexIndex];
  vec3 p = positions[rv.source].xyz;
  vec3 n = normals[rv.source].xyz;
  vec3 right = pc.cameraRight.xyz;
  vec3 up = pc.cameraUp.xyz;
  vec3 back = cross(right, up);  // from the scene towards the camera
  vec3 rel = p - pc.cameraPos.xyz;
  vView = vec3(dot(rel, right), dot(rel, up), dot(rel, back));
  vNormal = vec3(dot(n, right), dot(n, up), dot(n, back));
  vUv = rv.uv;
  vMaterial = rv.material;
  gl_Position = pc.viewProj * vec4(p, 1.0);
}
