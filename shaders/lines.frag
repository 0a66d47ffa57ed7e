#version 460
#extension GL_GOOGLE_include_directive : require
#include "layout.glsl"

layout(push_constant) uniform Push { ShadePush pc; };
layout(location = 0) out vec4 outColor;

void main() { outColor = unpackUnorm4x8(floatBitsToUint(pc.cameraRight.w)); }
