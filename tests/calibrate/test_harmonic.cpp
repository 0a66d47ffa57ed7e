// Harmonic coordinates (calibrate/harmonic.h) and mean value coordinates (mean_value.h):
// partition of unity, non-negativity, interpolation on the cage, linear precision.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "calibrate/harmonic.h"
#include "calibrate/mean_value.h"
#include "calibrate/winding_number.h"
#include "synthetic_cage.h"

namespace {
using calibrate::harmonicCoordinates;
using calibrate::HarmonicOptions;

th::MatX3d randomPointsInBall(int n, double radius, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  th::MatX3d P(n, 3);
  for (int i = 0; i < n;) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    if (p.norm() <= 1) P.row(i++) = radius * p.transpose();
  }
  return P;
}

Eigen::Matrix3d someLinearMap() {
  Eigen::Matrix3d A;
  A << 1.3, 0.2, -0.4, 0.1, 0.7, 0.5, -0.3, 0.25, 1.1;
  return A;
}

TEST(MeanValueCoordinates, LinearPrecisionInsideAndOutside) {
  const auto cage = th::test::wobblyCage();
  const Eigen::Matrix3d A = someLinearMap();
  const Eigen::Vector3d t(0.5, -2, 3);
  th::MatX3d pts = randomPointsInBall(40, 0.6, 1);
  th::MatX3d outside = randomPointsInBall(20, 0.3, 2);
  outside.col(0).array() += 2.0;  // beyond the cage
  for (const th::MatX3d* set : {&pts, &outside})
    for (Eigen::Index i = 0; i < set->rows(); ++i) {
      Eigen::VectorXd w;
      calibrate::meanValueCoordinates(cage.V, cage.F, set->row(i).transpose(), w);
      EXPECT_NEAR(w.sum(), 1.0, 1e-12);
      const Eigen::Vector3d mapped =
          ((cage.V * A.transpose()).rowwise() + t.transpose()).transpose() * w;
      EXPECT_LT((mapped - (A * set->row(i).transpose() + t)).norm(), 1e-9);
    }
}

TEST(MeanValueCoordinates, ReduceToBarycentricOnTheCage) {
  const auto cage = th::test::wobblyCage();
  const int f = 7;
  const Eigen::Vector3d b(0.2, 0.3, 0.5);
  const Eigen::Vector3d p = b[0] * cage.V.row(cage.F(f, 0)).transpose() +
                            b[1] * cage.V.row(cage.F(f, 1)).transpose() +
                            b[2] * cage.V.row(cage.F(f, 2)).transpose();
  Eigen::VectorXd w;
  calibrate::meanValueCoordinates(cage.V, cage.F, p, w);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(w[cage.F(f, k)], b[k], 1e-6);
  EXPECT_NEAR(w.cwiseAbs().sum(), 1.0, 1e-6);
  calibrate::meanValueCoordinates(cage.V, cage.F, cage.V.row(5).transpose(), w);
  EXPECT_DOUBLE_EQ(w[5], 1.0);
}

TEST(HarmonicCoordinates, PartitionOfUnityNonNegativityAndLinearPrecision) {
  const auto cage = th::test::wobblyCage();
  const th::MatX3d pts = randomPointsInBall(300, 0.6, 3);  // the cage's radius is ≥ 0.75
  HarmonicOptions o;
  o.resolution = 24;
  calibrate::HarmonicStats stats;
  const auto H = harmonicCoordinates(cage.V, cage.F, pts, o, &stats);
  ASSERT_EQ(H.rows(), pts.rows());
  ASSERT_EQ(H.cols(), cage.V.rows());
  EXPECT_GT(stats.unknowns, 1000);
  EXPECT_LT((H.rowwise().sum().array() - 1).abs().maxCoeff(), 1e-10);
  EXPECT_GE(H.minCoeff(), -1e-12);
  // Every cage vertex influences the interior (harmonic functions are positive inside).
  EXPECT_GT(H.colwise().maxCoeff().minCoeff(), 0);
  const Eigen::Matrix3d A = someLinearMap();
  const Eigen::RowVector3d t(0.5, -2, 3);
  const th::MatX3d moved = H * ((cage.V * A.transpose()).rowwise() + t);
  const th::MatX3d expected = (pts * A.transpose()).rowwise() + t;
  EXPECT_LT((moved - expected).rowwise().norm().maxCoeff(), 1e-9);
  EXPECT_LT((H * cage.V - pts).rowwise().norm().maxCoeff(), 1e-9);
}

TEST(HarmonicCoordinates, InterpolateTheCageAsTheGridRefines) {
  const auto cage = th::test::wobblyCage();
  // Points just inside the cage near face barycentres: their coordinates tend to the face's
  // barycentric coordinates (1/3 each on its three corners).
  const int faces[] = {3, 40, 77, 101};
  th::MatX3d pts(4, 3);
  for (int i = 0; i < 4; ++i) {
    const int f = faces[i];
    const Eigen::Vector3d c =
        (cage.V.row(cage.F(f, 0)) + cage.V.row(cage.F(f, 1)) + cage.V.row(cage.F(f, 2))) / 3.0;
    pts.row(i) = (0.995 * c).transpose();  // star-shaped about the origin: 0.995·c is inside
  }
  ASSERT_GT(calibrate::windingNumbers(cage.V, cage.F, pts).minCoeff(), 0.5);
  auto error = [&](int resolution) {
    HarmonicOptions o;
    o.resolution = resolution;
    const auto H = harmonicCoordinates(cage.V, cage.F, pts, o);
    double e = 0;
    for (int i = 0; i < 4; ++i) {
      Eigen::VectorXd target = Eigen::VectorXd::Zero(cage.V.rows());
      for (int k = 0; k < 3; ++k) target[cage.F(faces[i], k)] = 1.0 / 3.0;
      e = std::max(e, (H.row(i).transpose() - target).cwiseAbs().sum());
    }
    return e;
  };
  const double coarse = error(12), fine = error(40);
  EXPECT_LT(fine, coarse);
  EXPECT_LT(fine, 0.25);
}

TEST(HarmonicCoordinates, PointOutsideTheGridIsRejected) {
  const auto cage = th::test::wobblyCage(1);
  th::MatX3d far(1, 3);
  far << 10, 0, 0;
  EXPECT_THROW(harmonicCoordinates(cage.V, cage.F, far, HarmonicOptions{12}),
               std::invalid_argument);
}

}  // namespace
