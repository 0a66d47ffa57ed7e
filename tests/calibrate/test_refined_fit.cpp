// The refined fit's stages (calibrate/refined_fit.h) on small synthetic generics: a 9×9 grid
// "skin" bilinear in a 3×3 "cage", plus a separate 2×2 "part" above it.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <vector>

#include "calibrate/refined_fit.h"
#include "grid_mesh.h"

namespace {

struct Generic {
  th::Mesh mesh;  // skin rows 0..80, part rows 81..84
  th::Mesh cage = th::test::gridMesh(2, 1.0);
  calibrate::RowMatrix H;  // bilinear on the skin; the part follows the cage's centre
};

Generic generic() {
  Generic g;
  const th::Mesh skin = th::test::gridMesh(8, 1.0), part = th::test::gridMesh(1, 0.1, 0.2);
  g.mesh.V.resize(skin.V.rows() + part.V.rows(), 3);
  g.mesh.V << skin.V, part.V.rowwise() + Eigen::RowVector3d(0.45, 0.45, 0);
  g.mesh.F.resize(skin.F.rows() + part.F.rows(), 3);
  g.mesh.F << skin.F, part.F.array() + static_cast<int>(skin.V.rows());
  g.H = calibrate::RowMatrix::Zero(g.mesh.V.rows(), g.cage.V.rows());
  for (Eigen::Index i = 0; i < skin.V.rows(); ++i) {
    const double x = 2 * skin.V(i, 0), y = 2 * skin.V(i, 1);
    const int I = std::min(1, static_cast<int>(x)), J = std::min(1, static_cast<int>(y));
    const double u = x - I, v = y - J;
    const int c = J * 3 + I;
    g.H(i, c) = (1 - u) * (1 - v);
    g.H(i, c + 1) = u * (1 - v);
    g.H(i, c + 3) = (1 - u) * v;
    g.H(i, c + 4) = u * v;
  }
  return g;
}

calibrate::Landmarks marks(const std::vector<calibrate::Landmark>& points) {
  calibrate::Landmarks l;
  l.points = points;
  return l;
}

TEST(RefinedFit, InputsSplitTheSkinFromThePartsAndHoldOnlyMatchedPoints) {
  const Generic g = generic();
  const th::Mesh input = th::test::gridMesh(4, 1.0, 0.1);
  const calibrate::Landmarks onGeneric =
      marks({{"2.1", 40, {}}, {"3.5", 82, {}}, {"9.3", 10, {}}, {"8.1", -1, {}}});
  const calibrate::Landmarks onInput =
      marks({{"2.1", -1, {0.5, 0.5, 0.1}}, {"3.5", -1, {0.5, 0.5, 0.3}}, {"8.1", -1, {0, 0, 0.1}}});
  const calibrate::RefinedFitInputs in(g.mesh, onGeneric, input, onInput);
  ASSERT_EQ(in.skin.size(), 85u);
  for (size_t i = 0; i < 85; ++i) EXPECT_EQ(in.skin[i], i < 81) << "vertex " << i;
  // 9.3 is missing on the input, 8.1 has no generic vertex: two held, one on the skin.
  ASSERT_EQ(in.held.size(), 2u);
  EXPECT_EQ(in.held[0].vertex, 40);
  EXPECT_EQ(in.held[0].target, Eigen::Vector3d(0.5, 0.5, 0.1));
  EXPECT_EQ(in.held[1].vertex, 82);
  ASSERT_EQ(in.heldSkin.size(), 1u);
  EXPECT_EQ(in.heldSkin[0].vertex, 40);
  EXPECT_EQ(in.inputNormals.rows(), input.V.rows());
  EXPECT_EQ(in.bvh.faces().rows(), input.F.rows());
}

TEST(RefinedFit, TheCageStageMovesTheCageOntoTheInputAndThePartsRigidly) {
  Generic g = generic();
  // The part's rows follow the cage's centre vertex alone (a pure translation).
  for (Eigen::Index i = 81; i < 85; ++i) g.H(i, 4) = 1.0;
  calibrate::GenericBinding binding;
  binding.cage.V = g.cage.V;
  binding.cage.F = g.cage.F;
  binding.H = g.H;
  const th::Mesh input = th::test::gridMesh(8, 1.0, 0.1);
  const calibrate::RefinedFitInputs in(g.mesh, marks({}), input, marks({}));
  calibrate::FitResult out;
  out.inputCage = binding.cage;
  out.deformed = g.mesh.V;  // the skin is H·C₀; the part sits where it was modelled
  calibrate::FitOptions options;
  options.refine.maxDistance = 0.5;
  const th::MatX3d V = calibrate::cageStage(binding, g.mesh, in, options, out);
  EXPECT_EQ(out.truncatedMass, 0.0) << "four weights per row, all kept";
  EXPECT_EQ(out.rigidParts, 1);
  EXPECT_FALSE(out.refineIterations.empty());
  th::MatX3d lifted = g.cage.V;
  lifted.col(2).array() += 0.1;
  EXPECT_LT((out.inputCage.V - lifted).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((V.col(2).head(81).array() - 0.1).abs().maxCoeff(), 1e-6);
  // The part: its modelled shape, moved with the centre (lifted by 0.1 from the cage's rest).
  for (Eigen::Index i = 81; i < 85; ++i)
    EXPECT_LT(
        (V.row(i) - g.mesh.V.row(i) - Eigen::RowVector3d(0.5, 0.5, 0.1) + g.cage.V.row(4)).norm(),
        1e-6);
}

TEST(RefinedFit, TheRepairStageFoldsNoMoreThanThePaperAndPrefersTheNearerLandmarks) {
  const Generic g = generic();
  const th::Mesh input = th::test::gridMesh(8, 1.0);
  const int held = 40, folded = 41;  // neighbours on the grid's middle row
  const calibrate::RefinedFitInputs in(g.mesh, marks({{"2.1", held, {}}}), input,
                                       marks({{"2.1", -1, {0.5, 0.5, 0.05}}}));
  // The projection put the held vertex on its landmark and pushed its neighbour across its
  // ring, folding the triangles around it; the paper and the cage stage fold nothing.
  th::MatX3d projected = g.mesh.V;
  projected(held, 2) = 0.05;
  projected(folded, 0) -= 0.3;
  const th::MatX3d& paper = g.mesh.V;
  const th::MatX3d& cageFace = g.mesh.V;
  const std::vector<bool> before = calibrate::invertedTriangles(g.mesh.V, g.mesh.F, projected);
  ASSERT_GT(std::count(before.begin(), before.end(), true), 0);
  const auto landmarkError = [&](const th::MatX3d& X) {
    return (X.row(held).transpose() - Eigen::Vector3d(0.5, 0.5, 0.05)).norm();
  };
  const calibrate::RepairChoice paperOnly =
      calibrate::repairStage(projected, paper, cageFace, g.mesh, in, false);
  EXPECT_FALSE(paperOnly.towardCage);
  EXPECT_EQ(paperOnly.repair.inverted, 0);
  EXPECT_GT(landmarkError(paperOnly.repair.V), 1e-3) << "the repair pulled the held vertex too";
  // Candidate A first fixes the held vertex: as fold-free, and nearer its landmark, so it wins.
  const calibrate::RepairChoice both =
      calibrate::repairStage(projected, paper, cageFace, g.mesh, in, true);
  EXPECT_TRUE(both.towardCage);
  EXPECT_EQ(both.repair.inverted, 0);
  EXPECT_LT(landmarkError(both.repair.V), landmarkError(paperOnly.repair.V));
  EXPECT_GT(both.repair.newInversions, 0);
}

}  // namespace
