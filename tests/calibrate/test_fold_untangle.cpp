// untangleFolds and tightenToSurface (issue 7, the refined fit's last stages): folds are undone
// by moving the folding vertex alone, and the tightening pulls a surface onto the input without
// inverting a triangle.
#include <gtest/gtest.h>

#include <algorithm>

#include "calibrate/cage_refine.h"
#include "calibrate/fold_untangle.h"
#include "calibrate/triangle_bvh.h"
#include "grid_mesh.h"
#include "synthetic_cage.h"

namespace {

// A flat (n+1)×(n+1) grid in the xy plane, unit cells, triangles facing +z.
th::Mesh grid(int n) { return th::test::gridMesh(n, n); }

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

}  // namespace
