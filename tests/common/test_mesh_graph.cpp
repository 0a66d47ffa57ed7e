// The edge graph of a mesh (common/mesh_graph.h) on a square split into two triangles.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "common/mesh_graph.h"

namespace {

// 0 (0,0), 1 (1,0), 2 (0,1), 3 (1,1); the diagonal 1–2 is shared; vertex 4 is in no face.
th::MatX3i square() {
  th::MatX3i F(2, 3);
  F << 0, 1, 2, 2, 1, 3;
  return F;
}

TEST(MeshGraph, NeighboursAreTheDistinctEdgeEndsAscending) {
  const auto nb = th::vertexNeighbours(square(), 5);
  ASSERT_EQ(nb.size(), 5u);
  EXPECT_EQ(nb[0], (std::vector<int>{1, 2}));
  EXPECT_EQ(nb[1], (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(nb[2], (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(nb[3], (std::vector<int>{1, 2}));
  EXPECT_TRUE(nb[4].empty());
}

TEST(MeshGraph, LaplacianHasTheDegreesOnTheDiagonalAndMinusOnePerEdge) {
  const Eigen::MatrixXd L = Eigen::MatrixXd(th::graphLaplacian(square(), 5));
  Eigen::MatrixXd expected(5, 5);
  expected << 2, -1, -1, 0, 0,  //
      -1, 3, -1, -1, 0,         //
      -1, -1, 3, -1, 0,         //
      0, -1, -1, 2, 0,          //
      0, 0, 0, 0, 0;
  EXPECT_EQ(L, expected) << "the shared edge counts once";
  EXPECT_EQ(L, L.transpose());
  EXPECT_EQ((L * Eigen::VectorXd::Ones(5)).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
