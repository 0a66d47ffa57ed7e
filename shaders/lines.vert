#version 460
// Line overlay (e.g. the edit view's cage wireframe): indexed line list, each index a deformed
// vertex. One vertex per line end instead of ribbon quads: lavapipe pays per vertex and triangle.
#extension GL_GOOGLE_include_directive : require
#include "layout.glsl"

layout(push_constant) uniform Push { ShadePush pc; };
layout(std430, set = 0, binding = 0) readonly buffer Positions { vec4 positions[]; };

void main() { gl_Position = pc.viewProj * vec4(positions[gl_VertexIndex].xyz, 1.0); }
