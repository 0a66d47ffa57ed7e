// untangleFolds, repairFolds and tightenToSurface (issue 7, the refined fit's last stages): folds
// are undone by moving the folding vertex alone, a repair reaching only the folds' corners keeps
// the rest of the step, and the tightening pulls a surface onto the input without inverting a
// triangle.
#include <gtest/gtest.h>

#include <algorithm>

#include "calibrate/fold_repair.h"
#include "calibrate/fold_untangle.h"
#include "calibrate/surface_tightening.h"
#include "calibrate/triangle_bvh.h"
#include "grid_mesh.h"
#include "synthetic_cage.h"

namespace {

// A flat (n+1)×(n+1) grid in the xy plane, unit cells, triangles facing +z.
th::Mesh grid(int n) {
  return th::test::gridMesh(n, n);
}

int inverted(const th::MatX3d& rest, const th::MatX3i& F, const th::MatX3d& V) {
  const std::vector<bool> inv = calibrate::invertedTriangles(rest, F, V);
  return static_cast<int>(std::count(inv.begin(), inv.end(), true));
}

TEST(UntangleFolds, PutsAFlippedVertexBackWithoutMovingItsNeighbours) {
  const th::Mesh rest = grid(6);
  const int centre = 3 * 7 + 3;
  th::MatX3d V = rest.V;
  V.row(centre) += Eigen::RowVector3d(1.6, 0.7, 0.1);  // across its ring: its star folds
  const int before = inverted(rest.V, rest.F, V);
  ASSERT_GT(before, 0);
  const std::vector<bool> movable(static_cast<size_t>(V.rows()), true);
  const th::MatX3d folded = V;
  const calibrate::UntangleResult r = calibrate::untangleFolds(V, rest.V, rest.V, rest.F, movable);
  EXPECT_EQ(r.before, before);
  EXPECT_EQ(r.remaining, 0);
  EXPECT_EQ(inverted(rest.V, rest.F, V), 0);
  // Only vertices of folded triangles may move, and the fold is undone by a short move (the
  // blend toward its ring's mean), not by reverting a neighbourhood.
  int moved = 0;
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    if ((V.row(v) - folded.row(v)).norm() > 0) ++moved;
  EXPECT_GE(moved, 1);
  EXPECT_LE(moved, 3);
  EXPECT_LT((V.row(centre) - folded.row(centre)).norm(), 1.8);
  // Vertices outside the folded star are bit-identical.
  std::vector<char> inStar(static_cast<size_t>(V.rows()), 0);
  for (Eigen::Index f = 0; f < rest.F.rows(); ++f)
    if (rest.F.row(f).cwiseEqual(centre).any())
      for (int k = 0; k < 3; ++k) inStar[static_cast<size_t>(rest.F(f, k))] = 1;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (inStar[static_cast<size_t>(v)]) continue;
    EXPECT_EQ(V.row(v), folded.row(v)) << "vertex " << v;
  }
}

TEST(RepairFolds, CornersReachPullsBackOnlyTheFoldsCorners) {
  const th::Mesh rest = grid(8);
  const int centre = 4 * 9 + 4;
  // A step that lifts the whole sheet and folds one star: the lift is good, the fold is not.
  th::MatX3d V = rest.V;
  V.col(2).array() += 0.5;
  V.row(centre) += Eigen::RowVector3d(1.6, 0.7, 0.0);
  const std::vector<bool> foldedBefore = calibrate::invertedTriangles(rest.V, rest.F, V);
  std::vector<char> corner(static_cast<size_t>(V.rows()), 0);
  for (Eigen::Index f = 0; f < rest.F.rows(); ++f)
    if (foldedBefore[static_cast<size_t>(f)])
      for (int k = 0; k < 3; ++k) corner[static_cast<size_t>(rest.F(f, k))] = 1;
  ASSERT_GT(std::count(foldedBefore.begin(), foldedBefore.end(), true), 0);
  const std::vector<bool> movable(static_cast<size_t>(V.rows()), true);
  const calibrate::FoldRepairResult corners = calibrate::repairFolds(
      V, rest.V, rest.V, rest.F, movable, 40, calibrate::RepairReach::Corners);
  const calibrate::FoldRepairResult wide = calibrate::repairFolds(
      V, rest.V, rest.V, rest.F, movable, 40, calibrate::RepairReach::Neighbourhood);
  EXPECT_EQ(corners.inverted, 0);
  EXPECT_EQ(wide.inverted, 0);
  // Every vertex that is not a corner of a fold keeps its step exactly (its lift included).
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (corner[static_cast<size_t>(v)]) continue;
    EXPECT_EQ(corners.V.row(v), V.row(v)) << "vertex " << v;
  }
  EXPECT_LE(corners.verticesPulled, std::count(corner.begin(), corner.end(), 1));
  // The neighbourhood reach pulls the fold's rings back too.
  EXPECT_GT(wide.verticesPulled, corners.verticesPulled + 6);
}

TEST(RepairFolds, CornersReachBringsTheOthersToALaggingCorner) {
  // A step that carries the whole sheet 3 cells along x and folds one star on the way: pulling
  // a fold's corner back makes it lag 1.5 cells behind its neighbours, which folds their
  // triangles in turn. Halving such a triangle's three corners together keeps the lag's ratio,
  // and the fold, until all three are ~0: the pull-back cascaded over the sheet. Lowering only
  // the corners above the laggard keeps the step away from the fold.
  const int n = 16;
  const th::Mesh rest = grid(n);
  const int centre = (n / 2) * (n + 1) + n / 2;
  th::MatX3d V = rest.V;
  V.col(0).array() += 3.0;
  V.row(centre) += Eigen::RowVector3d(1.6, 0.7, 0.0);
  ASSERT_GT(inverted(rest.V, rest.F, V), 0);
  const std::vector<bool> movable(static_cast<size_t>(V.rows()), true);
  const calibrate::FoldRepairResult r = calibrate::repairFolds(V, rest.V, rest.V, rest.F, movable,
                                                               40, calibrate::RepairReach::Corners);
  EXPECT_EQ(r.inverted, 0);
  // The step kept, as a share of the 3-cell carry, on the sheet's border (8 cells from the fold).
  double leastKept = 1;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const double x = rest.V(v, 0), y = rest.V(v, 1);
    if (x > 0 && x < n && y > 0 && y < n) continue;
    leastKept = std::min(leastKept, (r.V(v, 0) - rest.V(v, 0)) / 3.0);
  }
  EXPECT_GT(leastKept, 0.4);  // 0.50; halving all three corners: 0.25
}

TEST(UntangleFolds, LeavesVerticesThatMayNotMoveAlone) {
  const th::Mesh rest = grid(4);
  th::MatX3d V = rest.V;
  V.row(2 * 5 + 2) += Eigen::RowVector3d(1.6, 0.7, 0.0);
  const th::MatX3d folded = V;
  const std::vector<bool> movable(static_cast<size_t>(V.rows()), false);
  const calibrate::UntangleResult r = calibrate::untangleFolds(V, rest.V, rest.V, rest.F, movable);
  EXPECT_EQ(V, folded);
  EXPECT_EQ(r.moves, 0);
  EXPECT_EQ(r.remaining, r.before);
  EXPECT_GT(r.remaining, 0);
}

TEST(UntangleFolds, UndoesAFoldOnACurvedRest) {
  // A tent: the centre stands 2 cells above its flat ring at rest; pushed 4 cells down it
  // inverts its star (against the tent's tilted rest normals).
  th::Mesh rest = grid(4);
  const int centre = 2 * 5 + 2;
  rest.V(centre, 2) = 2.0;
  th::MatX3d V = rest.V;
  V(centre, 2) = -2.0;
  ASSERT_GT(inverted(rest.V, rest.F, V), 0);
  const std::vector<bool> movable(static_cast<size_t>(V.rows()), true);
  const calibrate::UntangleResult r = calibrate::untangleFolds(V, rest.V, rest.V, rest.F, movable);
  EXPECT_EQ(r.remaining, 0);
  EXPECT_EQ(inverted(rest.V, rest.F, V), 0);
  EXPECT_GT(V(centre, 2), -2.0);
}

TEST(TightenToSurface, PullsAnOffsetSurfaceOntoTheInputWithoutFolds) {
  const th::test::SyntheticCage coarse = th::test::wobblyCage(3);
  const th::test::SyntheticCage fine = th::test::wobblyCage(5);  // another triangulation
  const calibrate::TriangleBvh input(fine.V, fine.F);
  const th::MatX3d inputNormals = th::vertexNormals(fine.V, fine.F);
  th::MatX3d V = 1.04 * coarse.V;  // 4 % outside, radially
  const auto maxDistance = [&](const th::MatX3d& X) {
    double worst = 0;
    for (Eigen::Index i = 0; i < X.rows(); ++i)
      worst = std::max(worst, input.closest(X.row(i).transpose()).distance);
    return worst;
  };
  const double before = maxDistance(V);
  ASSERT_GT(before, 0.02);
  const std::vector<bool> movable(static_cast<size_t>(V.rows()), true);
  calibrate::TightenResult r;
  const th::MatX3d X =
      calibrate::tightenToSurface(V, coarse.F, coarse.V, movable, input, inputNormals, {}, {}, &r);
  EXPECT_GE(r.rounds, 1);
  EXPECT_LT(maxDistance(X), 0.2 * before);  // 0.05 → 0.007 here
  EXPECT_EQ(inverted(coarse.V, coarse.F, X), 0);
}

// Face samples (ProjectOptions::faceSampleWeight): on a curved input, a coarse surface whose
// vertices lie on it keeps its triangles' insides a sagitta off; sampling the centroids lets the
// triangles straddle the input, so their insides come nearer on average, without folding
// anything, and a held landmark stays put. (On this evenly curved sphere the largest distance
// does not drop, the corners going out as far as the centres come in; on the heads, where the
// worst triangles bridge a crease, it does: calibrate/README.md.)
TEST(TightenToSurface, FaceSamplesPullTriangleInsidesOntoACurvedInput) {
  const th::test::SyntheticCage coarse = th::test::wobblyCage(2);
  const th::test::SyntheticCage fine = th::test::wobblyCage(5);
  const calibrate::TriangleBvh input(fine.V, fine.F);
  const th::MatX3d inputNormals = th::vertexNormals(fine.V, fine.F);
  // Mean distance over each triangle's inside (a 6×6 barycentric lattice).
  const auto insideMean = [&](const th::MatX3d& X) {
    double sum = 0;
    int count = 0;
    for (Eigen::Index f = 0; f < coarse.F.rows(); ++f)
      for (int i = 0; i <= 6; ++i)
        for (int j = 0; i + j <= 6; ++j) {
          const double a = i / 6.0, b = j / 6.0;
          const Eigen::Vector3d p = a * X.row(coarse.F(f, 0)) + b * X.row(coarse.F(f, 1)) +
                                    (1 - a - b) * X.row(coarse.F(f, 2));
          sum += input.closest(p.transpose()).distance;
          ++count;
        }
    return sum / count;
  };
  const std::vector<bool> movable(static_cast<size_t>(coarse.V.rows()), true);
  const int held = 7;
  const std::vector<calibrate::LandmarkConstraint> landmarks = {
      {held, input.closest(coarse.V.row(held).transpose()).point}};
  calibrate::TightenOptions vertexOnly;
  vertexOnly.project.landmarkWeight = 1000;
  vertexOnly.holdLandmarks = true;
  calibrate::TightenOptions sampled = vertexOnly;
  sampled.project.faceSampleWeight = 12;
  const th::MatX3d A = calibrate::tightenToSurface(coarse.V, coarse.F, coarse.V, movable, input,
                                                   inputNormals, landmarks, vertexOnly);
  const th::MatX3d B = calibrate::tightenToSurface(coarse.V, coarse.F, coarse.V, movable, input,
                                                   inputNormals, landmarks, sampled);
  ASSERT_GT(insideMean(A), 0.005);
  EXPECT_LT(insideMean(B), 0.85 * insideMean(A));  // 0.031 → 0.025 here
  EXPECT_EQ(inverted(coarse.V, coarse.F, B), 0);
  EXPECT_LT((B.row(held).transpose() - landmarks[0].target).norm(), 1e-3);
}

}  // namespace
