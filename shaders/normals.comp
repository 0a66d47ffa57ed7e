#version 460
// Area-weighted vertex normals of the deformed positions: n_i = normalize(Σ_f (b−a)×(c−a)) over
// the faces around vertex i (vertex→face adjacency precomputed on the CPU).
layout(local_size_x = 64) in;

layout(push_constant) uniform Push { uint vertexCount; } pc;
layout(std430, set = 0, binding = 0) readonly buffer Positions { vec4 positions[]; };
layout(std430, set = 0, binding = 1) readonly buffer Triangles { uint triangles[]; };
layout(std430, set = 0, binding = 2) readonly buffer AdjOffsets { uint adjOffsets[]; };
layout(std430, set = 0, binding = 3) readonly buffer AdjFaces { uint adjFaces[]; };
layout(std430, set = 0, binding = 4) writeonly buffer Normals { vec4 normals[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.vertexCount) return;
  vec3 n = vec3(0.0);
  for (uint e = adjOffsets[i]; e < adjOffsets[i + 1u]; ++e) {
    uint f = adjFaces[e];
    vec3 a = positions[triangles[3u * f]].xyz;
    vec3 b = positions[triangles[3u * f + 1u]].xyz;
    vec3 c = positions[triangles[3u * f + 2u]].xyz;
    n += cross(b - a, c - a);
  }
  float len = length(n);
  normals[i] = vec4(len > 0.0 ? n / len : vec3(0.0), 0.0);
}
