#version 460
// Area-weighted vertex normals of the deformed positions: n_i = normalize(Σ (p_j − p_i)×(p_k − p_i))
// over the faces (i, j, k) around vertex i, each stored as its opposite edge (j, k) in the
// face's winding (precomputed on the CPU). Two index loads and two position loads per face
// instead of a face index, three corner indices and three positions: lavapipe runs this on
// the CPU, where the gathers are the cost.
layout(local_size_x = 64) in;

layout(push_constant) uniform Push { uint vertexCount; } pc;
layout(std430, set = 0, binding = 0) readonly buffer Positions { vec4 positions[]; };
layout(std430, set = 0, binding = 1) readonly buffer AdjOffsets { uint adjOffsets[]; };
layout(std430, set = 0, binding = 2) readonly buffer AdjEdges { uvec2 adjEdges[]; };
layout(std430, set = 0, binding = 3) writeonly buffer Normals { vec4 normals[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.vertexCount) return;
  vec3 p = positions[i].xyz;
  vec3 n = vec3(0.0);
  for (uint e = adjOffsets[i]; e < adjOffsets[i + 1u]; ++e) {
    uvec2 edge = adjEdges[e];
    n += cross(positions[edge.x].xyz - p, positions[edge.y].xyz - p);
  }
  float len = length(n);
  normals[i] = vec4(len > 0.0 ? n / len : vec3(0.0), 0.0);
}
