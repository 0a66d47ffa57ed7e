// The mesh packing Renderer::setMesh uploads (engine/src/mesh_packing.h), without a device:
// each packed array decodes back to the DeformableMesh it came from.
#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <utility>

#include "mesh_packing.h"

namespace {

using engine::pack::basisRows;
using engine::pack::normalAdjacency;
using engine::pack::renderCorners;

// Two triangles sharing the edge 1–2 of a unit square: 0 (0,0), 1 (1,0), 2 (0,1), 3 (1,1).
const std::vector<uint32_t> kSquare = {0, 1, 2, 2, 1, 3};

TEST(MeshPacking, BasisRowsKeepEveryNonZeroDisplacementAndDropTheRest) {
  const uint32_t V = 3, K = 3;
  std::vector<float> basis(3 * V * K, 0.0f);
  auto at = [&](uint32_t k, uint32_t i, int c) -> float& {
    return basis[(size_t{k} * V + i) * 3 + static_cast<size_t>(c)];
  };
  at(0, 0, 0) = 1.0f;   // coefficient 0 moves vertex 0 along x
  at(2, 0, 2) = -2.0f;  // coefficient 2 moves vertex 0 along z
  at(1, 2, 1) = 0.5f;   // coefficient 1 moves vertex 2 along y; vertex 1 never moves
  const auto rows = basisRows(basis, V, K);
  ASSERT_EQ(rows.offsets, (std::vector<uint32_t>{0, 2, 2, 3}));
  ASSERT_EQ(rows.entries.size(), 4u * 3);
  // Decoding gives back the dense basis exactly.
  std::vector<float> dense(basis.size(), 0.0f);
  for (uint32_t i = 0; i < V; ++i) {
    uint32_t previous = 0;
    for (uint32_t e = rows.offsets[i]; e < rows.offsets[i + 1]; ++e) {
      uint32_t k;
      std::memcpy(&k, &rows.entries[4 * e + 3], 4);
      ASSERT_LT(k, K);
      if (e > rows.offsets[i]) {
        EXPECT_GT(k, previous) << "coefficients ascend within a row";
      }
      previous = k;
      for (int c = 0; c < 3; ++c)
        dense[(size_t{k} * V + i) * 3 + static_cast<size_t>(c)] =
            rows.entries[4 * e + static_cast<size_t>(c)];
    }
  }
  EXPECT_EQ(dense, basis);
}

TEST(MeshPacking, BasisRowsOfAStillBasisAreEmpty) {
  const auto rows = basisRows(std::vector<float>(3 * 4 * 2, 0.0f), 4, 2);
  EXPECT_EQ(rows.offsets, (std::vector<uint32_t>(5, 0)));
  EXPECT_TRUE(rows.entries.empty());
}

TEST(MeshPacking, NormalAdjacencyListsTheOppositeEdgeOfEveryTriangleAroundAVertex) {
  const auto adj = normalAdjacency(kSquare, 4);
  // Vertices 1 and 2 are in both triangles, 0 and 3 in one.
  ASSERT_EQ(adj.offsets, (std::vector<uint32_t>{0, 1, 3, 5, 6}));
  ASSERT_EQ(adj.edges.size(), 12u);
  auto edgesOf = [&](uint32_t v) {
    std::vector<std::pair<uint32_t, uint32_t>> out;
    for (uint32_t e = adj.offsets[v]; e < adj.offsets[v + 1]; ++e)
      out.emplace_back(adj.edges[2 * e], adj.edges[2 * e + 1]);
    return out;
  };
  using Edges = std::vector<std::pair<uint32_t, uint32_t>>;
  // (v, b, c) keeps each triangle's winding, so cross(b − v, c − v) points outward.
  EXPECT_EQ(edgesOf(0), (Edges{{1, 2}}));
  EXPECT_EQ(edgesOf(1), (Edges{{2, 0}, {3, 2}}));
  EXPECT_EQ(edgesOf(2), (Edges{{0, 1}, {1, 3}}));
  EXPECT_EQ(edgesOf(3), (Edges{{2, 1}}));
}

TEST(MeshPacking, NormalAdjacencyLeavesAnUnusedVertexWithoutEdges) {
  const auto adj = normalAdjacency({0, 1, 2}, 5);
  EXPECT_EQ(adj.offsets, (std::vector<uint32_t>{0, 1, 2, 3, 3, 3}));
}

TEST(MeshPacking, RenderCornersWithoutUvsAreTheVertices) {
  const auto rc = renderCorners(kSquare, {}, {0, 1, 2, 0}, 4);
  ASSERT_EQ(rc.corners.size(), 4u);
  for (uint32_t i = 0; i < 4; ++i) {
    EXPECT_EQ(rc.corners[i].source, i);
    EXPECT_EQ(rc.corners[i].uv[0], 0.0f);
    EXPECT_EQ(rc.corners[i].uv[1], 0.0f);
  }
  EXPECT_EQ(rc.corners[1].material, 1u);
  EXPECT_EQ(rc.corners[2].material, 2u);
  EXPECT_EQ(rc.indices, kSquare);
}

TEST(MeshPacking, RenderCornersSplitAVertexOnlyWhereItsUvsDiffer) {
  // Vertex 1 and 2 agree across the shared edge except vertex 2, which sits on a UV seam.
  const std::vector<float> uv = {0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 1.0f,   // triangle 0
                                 0.5f, 1.0f, 1.0f, 0.0f, 1.0f, 1.0f};  // triangle 1
  const auto rc = renderCorners(kSquare, uv, {}, 4);
  ASSERT_EQ(rc.corners.size(), 5u);  // 4 vertices + the second copy of vertex 2
  ASSERT_EQ(rc.indices.size(), kSquare.size());
  std::set<std::pair<uint32_t, std::pair<float, float>>> distinct;
  for (size_t c = 0; c < kSquare.size(); ++c) {
    const auto& rv = rc.corners[rc.indices[c]];
    EXPECT_EQ(rv.source, kSquare[c]) << "corner " << c;
    EXPECT_EQ(rv.uv[0], uv[2 * c]) << "corner " << c;
    EXPECT_EQ(rv.uv[1], 1.0f - uv[2 * c + 1]) << "corner " << c << ": v flipped";
    EXPECT_EQ(rv.material, 0u);
    distinct.insert({rv.source, {rv.uv[0], rv.uv[1]}});
  }
  EXPECT_EQ(distinct.size(), rc.corners.size()) << "no two render vertices are the same pair";
  // First-seen order: triangle 0's corners are render vertices 0, 1, 2.
  EXPECT_EQ(rc.indices[0], 0u);
  EXPECT_EQ(rc.indices[1], 1u);
  EXPECT_EQ(rc.indices[2], 2u);
  EXPECT_EQ(rc.indices[4], 1u) << "vertex 1 has the same uv in both triangles";
  EXPECT_NE(rc.indices[3], 2u) << "vertex 2 is split at the seam";
}

}  // namespace
