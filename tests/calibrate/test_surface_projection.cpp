// projectToSurface and its precompute object ProjectionSystem (calibrate/surface_projection.h)
// on a flat grid and a lifted copy of it.
#include <gtest/gtest.h>

#include "calibrate/surface_projection.h"
#include "grid_mesh.h"

namespace {

TEST(SurfaceProjection, PullsTheDataVerticesOntoTheInputAndLeavesTheRest) {
  const th::Mesh face = th::test::gridMesh(6, 1.0), input = th::test::gridMesh(6, 1.0, 0.05);
  const calibrate::TriangleBvh bvh(input.V, input.F);
  const th::MatX3d normals = th::vertexNormals(input.V, input.F);
  std::vector<bool> mask(static_cast<size_t>(face.V.rows()), true);
  calibrate::ProjectOptions o;
  o.maxDistance = 0.2;
  const th::MatX3d P = calibrate::projectToSurface(face.V, face.F, mask, bvh, normals, {}, o);
  // A constant offset costs the Laplacian nothing: every vertex lands on the input (up to εI).
  EXPECT_LT((P.col(2).array() - 0.05).abs().maxCoeff(), 1e-4);
  EXPECT_LT((P.leftCols(2) - face.V.leftCols(2)).cwiseAbs().maxCoeff(), 1e-6);
  // A vertex outside the mask follows its neighbours only through the Laplacian, so less.
  mask[24] = false;  // the centre (3, 3)
  const th::MatX3d Q = calibrate::projectToSurface(face.V, face.F, mask, bvh, normals, {}, o);
  EXPECT_GT(Q(24, 2), 0.01);
  EXPECT_LT(Q(24, 2), P(24, 2));
}

TEST(SurfaceProjection, ASystemReusedAcrossProjectionsGivesWhatFreshOnesGive) {
  const th::Mesh face = th::test::gridMesh(6, 1.0);
  th::Mesh input = th::test::gridMesh(6, 1.0, 0.05);
  for (Eigen::Index i = 0; i < input.V.rows(); ++i)
    input.V(i, 2) += 0.03 * input.V(i, 0) * input.V(i, 1);  // a gentle twist
  const calibrate::TriangleBvh bvh(input.V, input.F);
  const th::MatX3d normals = th::vertexNormals(input.V, input.F);
  const std::vector<bool> mask(static_cast<size_t>(face.V.rows()), true);
  const std::vector<calibrate::LandmarkConstraint> held = {{10, Eigen::Vector3d(0.3, 0.2, 0.1)}};
  calibrate::ProjectOptions o;
  o.maxDistance = 0.2;
  o.passes = 2;
  calibrate::ProjectionSystem system(face.F, static_cast<int>(face.V.rows()));
  const th::MatX3d A = system.project(face.V, mask, bvh, normals, held, o, &face.V);
  const th::MatX3d B = system.project(A, mask, bvh, normals, held, o, &face.V);
  const th::MatX3d freshA =
      calibrate::projectToSurface(face.V, face.F, mask, bvh, normals, held, o, &face.V);
  const th::MatX3d freshB =
      calibrate::projectToSurface(freshA, face.F, mask, bvh, normals, held, o, &face.V);
  EXPECT_EQ(A, freshA);
  EXPECT_LT((B - freshB).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((B - face.V).cwiseAbs().maxCoeff(), 0.04) << "it really moved";
  EXPECT_LT((B.row(10).transpose() - held[0].target).norm(),
            (face.V.row(10).transpose() - held[0].target).norm())
      << "the landmark vertex moved toward its landmark";
}

}  // namespace
