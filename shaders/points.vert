#version 460
// Overlay: marks selected deformed vertices (feature points) as screen-space points.
#extension GL_GOOGLE_include_directive : require
#include "layout.glsl"

layout(push_constant) uniform Push { ShadePush pc; };
layout(std430, set = 0, binding = 0) readonly buffer Positions { vec4 positions[]; };
layout(std430, set = 0, binding = 1) readonly buffer Marked { uint marked[]; };

void main() {
  gl_Position = pc.viewProj * vec4(positions[marked[gl_VertexIndex]].xyz, 1.0);
  gl_PointSize = 5.0;
}
