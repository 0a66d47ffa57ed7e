#pragma once
// Private: how a DeformableMesh is laid out for the shaders (shaders/deform.comp,
// normals.comp, face.vert). Pure functions, no device: Renderer::setMesh uploads what they
// return, and tests/engine/test_mesh_packing.cpp checks them on small meshes.
#include <cstdint>
#include <vector>

#include "engine/deformable_mesh.h"
#include "gpu_layout.h"

namespace engine::pack {

// The basis as CSR by vertex: vertex i's entries are entries[offsets[i] .. offsets[i+1]),
// each 4 floats {dx, dy, dz, k as uint32 bits}, k ascending; coefficients that leave the
// vertex exactly still are dropped. basis is 3·V·K, column-major by coefficient
// (DeformableMesh::basis). offsets: V + 1.
struct BasisRows {
  std::vector<uint32_t> offsets;
  std::vector<float> entries;
};
BasisRows basisRows(const std::vector<float>& basis, uint32_t vertexCount,
                    uint32_t coefficientCount);

// For each vertex, the edge opposite it in every triangle around it, in winding order (the
// normal pass sums cross(b − p, c − p) over them): vertex i's edges are
// edges[2·offsets[i] .. 2·offsets[i+1]), pairs {b, c}, triangles in index order.
// triangles: #F×3, every index < vertexCount. offsets: V + 1, edges: 6·#F.
struct NormalAdjacency {
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> edges;
};
NormalAdjacency normalAdjacency(const std::vector<uint32_t>& triangles, uint32_t vertexCount);

// What the rasteriser draws: one render vertex per distinct (vertex, uv) pair, first-seen
// order, v flipped to Vulkan's rows top to bottom; indices (#F×3) into them. Without corner
// UVs, render vertex i is vertex i (uv 0) and the indices are the triangles. material: #V
// or empty (all skin). cornerUv: #F×3×2 or empty.
struct RenderCorners {
  std::vector<gpu::RenderVertex> corners;
  std::vector<uint32_t> indices;
};
RenderCorners renderCorners(const std::vector<uint32_t>& triangles,
                            const std::vector<float>& cornerUv,
                            const std::vector<uint32_t>& material, uint32_t vertexCount);

}  // namespace engine::pack
