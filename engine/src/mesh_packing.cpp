#include "mesh_packing.h"

#include <cstring>

namespace engine::pack {

BasisRows basisRows(const std::vector<float>& basis, uint32_t V, uint32_t K) {
  BasisRows out;
  out.offsets.assign(size_t{V} + 1, 0);
  for (uint32_t i = 0; i < V; ++i) {
    out.offsets[i] = static_cast<uint32_t>(out.entries.size() / 4);
    for (uint32_t k = 0; k < K; ++k) {
      const float* d = &basis[(size_t{k} * V + i) * 3];
      if (d[0] == 0.0f && d[1] == 0.0f && d[2] == 0.0f) continue;
      float kBits;
      std::memcpy(&kBits, &k, 4);
      out.entries.insert(out.entries.end(), {d[0], d[1], d[2], kBits});
    }
  }
  out.offsets[V] = static_cast<uint32_t>(out.entries.size() / 4);
  return out;
}

NormalAdjacency normalAdjacency(const std::vector<uint32_t>& triangles, uint32_t V) {
  const size_t F = triangles.size() / 3;
  NormalAdjacency out;
  out.offsets.assign(size_t{V} + 1, 0);
  out.edges.resize(6 * F);
  for (uint32_t t : triangles) ++out.offsets[t + 1];
  for (uint32_t i = 0; i < V; ++i) out.offsets[i + 1] += out.offsets[i];
  std::vector<uint32_t> fill(out.offsets.begin(), out.offsets.end() - 1);
  for (size_t f = 0; f < F; ++f)
    for (size_t c = 0; c < 3; ++c) {
      const uint32_t at = fill[triangles[3 * f + c]]++;
      out.edges[2 * size_t{at}] = triangles[3 * f + (c + 1) % 3];
      out.edges[2 * size_t{at} + 1] = triangles[3 * f + (c + 2) % 3];
    }
  return out;
}

RenderCorners renderCorners(const std::vector<uint32_t>& triangles,
                            const std::vector<float>& cornerUv,
                            const std::vector<uint32_t>& material, uint32_t V) {
  RenderCorners out;
  auto materialOf = [&](uint32_t v) { return material.empty() ? 0u : material[v]; };
  if (cornerUv.empty()) {
    out.corners.resize(V);
    for (uint32_t i = 0; i < V; ++i) out.corners[i] = {i, materialOf(i), {0.0f, 0.0f}};
    out.indices = triangles;
    return out;
  }
  out.indices.resize(triangles.size());
  // Each vertex chains its render corners (most have one or two): no map, first-seen order.
  constexpr uint32_t kNone = ~0u;
  std::vector<uint32_t> firstOf(V, kNone), nextOf;
  for (size_t c = 0; c < triangles.size(); ++c) {
    const uint32_t v = triangles[c];
    // OBJ's v runs up; Vulkan samples with rows top to bottom.
    const float u = cornerUv[2 * c], t = 1.0f - cornerUv[2 * c + 1];
    uint32_t at = firstOf[v];
    while (at != kNone && !(out.corners[at].uv[0] == u && out.corners[at].uv[1] == t))
      at = nextOf[at];
    if (at == kNone) {
      at = static_cast<uint32_t>(out.corners.size());
      out.corners.push_back({v, materialOf(v), {u, t}});
      nextOf.push_back(firstOf[v]);
      firstOf[v] = at;
    }
    out.indices[c] = at;
  }
  return out;
}

}  // namespace engine::pack
