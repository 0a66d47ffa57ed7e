// followCageRigidly and placePartsOnLandmarks (calibrate/rigid_parts.h) on a grid "skin" and a
// small grid "part".
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "calibrate/rigid_parts.h"
#include "grid_mesh.h"

namespace {

struct Scene {
  th::MatX3d rest;
  std::vector<int> label;  // 0: skin (first 16 rows), 1: the part (next 9), 2: two stray rows
};

Scene scene() {
  const th::Mesh skin = th::test::gridMesh(3, 1.0), part = th::test::gridMesh(2, 0.2, 0.3);
  Scene s;
  s.rest.resize(skin.V.rows() + part.V.rows() + 2, 3);
  s.rest << skin.V, part.V, Eigen::RowVector3d(2, 2, 2), Eigen::RowVector3d(2, 3, 2);
  s.label.assign(static_cast<size_t>(s.rest.rows()), 0);
  for (Eigen::Index i = skin.V.rows(); i < s.rest.rows(); ++i)
    s.label[static_cast<size_t>(i)] = i < skin.V.rows() + part.V.rows() ? 1 : 2;
  return s;
}

TEST(RigidParts, APartFollowsTheBestSimilarityAndKeepsItsShape) {
  const Scene s = scene();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  const double scale = 1.5;
  const Eigen::Vector3d t(0.1, -0.2, 0.3);
  th::MatX3d V = s.rest;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    if (s.label[static_cast<size_t>(i)] == 1) {
      // The similarity plus a bend (what a cage does to a part), which the fit must remove.
      Eigen::Vector3d p = scale * R * s.rest.row(i).transpose() + t;
      p.z() += 0.05 * std::pow(s.rest(i, 0) - 0.1, 2) - 0.05 * 0.01 / 3;
      V.row(i) = p.transpose();
    } else {
      V.row(i) += Eigen::RowVector3d(0.01, 0, 0) * static_cast<double>(i);  // skin: anything
    }
  }
  const th::MatX3d before = V;
  EXPECT_EQ(calibrate::followCageRigidly(V, s.rest, s.label), 1) << "the 2-row part is too small";
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    if (s.label[static_cast<size_t>(i)] != 1) {
      EXPECT_EQ(V.row(i), before.row(i)) << "row " << i;
    }
  }
  // Rigid: every distance within the part scales by one common factor, near the true one.
  const Eigen::Index first = 16;
  const double factor =
      (V.row(first) - V.row(first + 8)).norm() / (s.rest.row(first) - s.rest.row(first + 8)).norm();
  EXPECT_NEAR(factor, scale, 0.02);
  for (Eigen::Index a = first; a < first + 9; ++a)
    for (Eigen::Index b = first; b < first + 9; ++b)
      EXPECT_NEAR((V.row(a) - V.row(b)).norm(), factor * (s.rest.row(a) - s.rest.row(b)).norm(),
                  1e-12);
  // Without the bend the similarity is found exactly.
  th::MatX3d exact = s.rest;
  for (Eigen::Index i = first; i < first + 9; ++i)
    exact.row(i) = (scale * R * s.rest.row(i).transpose() + t).transpose();
  th::MatX3d W = exact;
  calibrate::followCageRigidly(W, s.rest, s.label);
  EXPECT_LT((W - exact).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RigidParts, APartCarryingFeaturePointsMovesOntoThemUnlessTooFar) {
  const Scene s = scene();
  th::MatX3d V = s.rest;
  const Eigen::Index a = 16, b = 20;  // two vertices of part 1
  const Eigen::Vector3d shift(0.02, 0.01, -0.03);
  const std::vector<calibrate::LandmarkConstraint> near = {
      {static_cast<int>(a), s.rest.row(a).transpose() + shift + Eigen::Vector3d(0.01, 0, 0)},
      {static_cast<int>(b), s.rest.row(b).transpose() + shift - Eigen::Vector3d(0.01, 0, 0)},
      {0, Eigen::Vector3d(5, 5, 5)}};  // on the skin: ignored
  EXPECT_EQ(calibrate::placePartsOnLandmarks(V, s.label, near), 1);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::RowVector3d expected = s.rest.row(i) + (s.label[static_cast<size_t>(i)] == 1
                                                             ? Eigen::RowVector3d(shift.transpose())
                                                             : Eigen::RowVector3d::Zero());
    EXPECT_LT((V.row(i) - expected).norm(), 1e-15) << "row " << i;
  }
  // The part's diagonal is 0.2·√2: a landmark 0.1 away (more than a quarter of it) is not its.
  th::MatX3d U = s.rest;
  const std::vector<calibrate::LandmarkConstraint> far = {
      {static_cast<int>(a), s.rest.row(a).transpose() + Eigen::Vector3d(0.1, 0, 0)}};
  EXPECT_EQ(calibrate::placePartsOnLandmarks(U, s.label, far), 0);
  EXPECT_EQ(U, s.rest);
}

}  // namespace
