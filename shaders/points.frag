#version 460
layout(location = 0) out vec4 outColor;
void main() { outColor = vec4(0.1, 0.95, 0.3, 1.0); }
