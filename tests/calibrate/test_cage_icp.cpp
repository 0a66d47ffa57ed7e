// refineCage (calibrate/cage_icp.h) on a flat 9×9 "face" bilinear in a 3×3 "cage": the input is
// the same square lifted by 0.1, which the cage reaches exactly by a translation (no smoothness
// cost), so the ICP must land there; landmarks pull against the data; flipped input normals
// reject every pair.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <vector>

#include "calibrate/cage_icp.h"
#include "grid_mesh.h"

namespace {

struct CageScene {
  th::Mesh face = th::test::gridMesh(8, 1.0);
  th::Mesh cage = th::test::gridMesh(2, 1.0);
  calibrate::SparseWeights H;
  th::MatX3d P0;
};

// Bilinear weights of every face vertex over the cage's cells (rows sum to 1).
CageScene cageScene() {
  CageScene s;
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index i = 0; i < s.face.V.rows(); ++i) {
    const double x = 2 * s.face.V(i, 0), y = 2 * s.face.V(i, 1);
    const int I = std::min(1, static_cast<int>(x)), J = std::min(1, static_cast<int>(y));
    const double u = x - I, v = y - J;
    const int c = J * 3 + I;
    t.emplace_back(static_cast<int>(i), c, (1 - u) * (1 - v));
    t.emplace_back(static_cast<int>(i), c + 1, u * (1 - v));
    t.emplace_back(static_cast<int>(i), c + 3, (1 - u) * v);
    t.emplace_back(static_cast<int>(i), c + 4, u * v);
  }
  s.H.resize(s.face.V.rows(), s.cage.V.rows());
  s.H.setFromTriplets(t.begin(), t.end());
  s.P0 = s.H * s.cage.V;
  return s;
}

calibrate::RefineResult refine(const CageScene& s, const th::Mesh& input,
                               const std::vector<calibrate::LandmarkConstraint>& landmarks,
                               std::vector<bool> mask = {}) {
  if (mask.empty()) mask.assign(static_cast<size_t>(s.face.V.rows()), true);
  const calibrate::TriangleBvh bvh(input.V, input.F);
  calibrate::RefineOptions o;
  o.maxDistance = 0.5;  // the default (5 % of the diagonal) is shorter than the lift
  return calibrate::refineCage(s.P0, s.H, s.cage.V, s.cage.F, s.face.F, mask, bvh,
                               th::vertexNormals(input.V, input.F), landmarks, o);
}

TEST(CageIcp, ReachesALiftedCopyOfTheFaceByMovingTheCage) {
  const CageScene s = cageScene();
  ASSERT_LT((s.P0 - s.face.V).cwiseAbs().maxCoeff(), 1e-15) << "bilinear weights reproduce it";
  const th::Mesh input = th::test::gridMesh(8, 1.0, 0.1);
  const calibrate::RefineResult r = refine(s, input, {});
  th::MatX3d lifted = s.cage.V;
  lifted.col(2).array() += 0.1;
  EXPECT_LT((r.cage - lifted).cwiseAbs().maxCoeff(), 1e-6);
  th::MatX3d expected = s.face.V;
  expected.col(2).array() += 0.1;
  EXPECT_LT((r.V - expected).cwiseAbs().maxCoeff(), 1e-6);
  // The face is the model's: P₀ + H·(C' − C₀), exactly.
  EXPECT_LT((r.V - (s.P0 + s.H * (r.cage - s.cage.V))).cwiseAbs().maxCoeff(), 1e-15);
  ASSERT_GE(r.iterations.size(), 2u);
  EXPECT_EQ(r.iterations[0].pairs, 81);
  EXPECT_NEAR(r.iterations[0].meanDistance, 0.1, 1e-12);
  EXPECT_LT(r.iterations.back().meanDistance, 1e-6) << "converged: the distance is gone";
  EXPECT_LT(r.iterations.size(), 15u) << "stops once the cage no longer moves";
}

TEST(CageIcp, ALandmarkPullsItsVertexAgainstTheData) {
  const CageScene s = cageScene();
  const th::Mesh input = th::test::gridMesh(8, 1.0, 0.1);
  const int centre = 40;  // (0.5, 0.5): the cage's centre vertex moves it alone
  const calibrate::RefineResult r = refine(s, input, {{centre, Eigen::Vector3d(0.5, 0.5, 0.4)}});
  EXPECT_GT(r.V(centre, 2), 0.12) << "pulled up toward its landmark";
  EXPECT_LT(r.V(centre, 2), 0.4) << "held by the data around it";
  EXPECT_NEAR(r.V(0, 2), 0.1, 0.05) << "a corner far from it still on the input";
}

TEST(CageIcp, PairsWhoseNormalsDisagreeOrOutsideTheMaskAreRejected) {
  const CageScene s = cageScene();
  th::Mesh flipped = th::test::gridMesh(8, 1.0, 0.1);
  flipped.F.col(1).swap(flipped.F.col(2));  // normals −z against the face's +z
  const calibrate::RefineResult r = refine(s, flipped, {});
  ASSERT_EQ(r.iterations.size(), 1u);
  EXPECT_EQ(r.iterations[0].pairs, 0);
  EXPECT_EQ(r.cage, s.cage.V) << "nothing to fit: the cage stays";
  // Only the left column of the face hugs the input: every pair comes from it.
  std::vector<bool> mask(81, false);
  for (int j = 0; j <= 8; ++j) mask[static_cast<size_t>(9 * j)] = true;
  const calibrate::RefineResult left = refine(s, th::test::gridMesh(8, 1.0, 0.1), {}, mask);
  EXPECT_EQ(left.iterations[0].pairs, 9);
  EXPECT_NEAR(left.V(0, 2), 0.1, 1e-3);
}

}  // namespace
