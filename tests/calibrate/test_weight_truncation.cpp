// truncateWeights (calibrate/weight_truncation.h) on a small dense H.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "calibrate/weight_truncation.h"

namespace {

using Dense = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Dense sample() {
  Dense H(2, 5);
  H << 0.5, 0.3, 0.1, 0.06, 0.04,  //
      -0.1, 0.7, 0.2, 0.15, 0.05;
  return H;
}

TEST(WeightTruncation, KeepsTheKLargestByMagnitudeRenormalised) {
  double lost = -1;
  const Dense S = Dense(calibrate::truncateWeights(sample(), 2, 0.0, &lost));
  Dense expected = Dense::Zero(2, 5);
  expected(0, 0) = 0.5 / 0.8;
  expected(0, 1) = 0.3 / 0.8;
  expected(1, 1) = 0.7 / 0.9;
  expected(1, 2) = 0.2 / 0.9;
  EXPECT_LT((S - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(lost, 0.3, 1e-15) << "row 1 lost |−0.1| + 0.15 + 0.05";
  for (int r = 0; r < 2; ++r) EXPECT_NEAR(S.row(r).sum(), 1.0, 1e-15);
}

TEST(WeightTruncation, TheFloorDropsSmallWeightsAndKIsClamped) {
  // k = 3 with floor 0.25: row 0 keeps 0.5 and 0.3 only (0.1 is below the floor).
  const Dense S = Dense(calibrate::truncateWeights(sample(), 3, 0.25));
  EXPECT_NEAR(S(0, 0), 0.5 / 0.8, 1e-15);
  EXPECT_EQ(S(0, 2), 0.0);
  EXPECT_NEAR(S(1, 1), 1.0, 1e-15) << "row 1 keeps 0.7 alone";
  // k beyond #C keeps everything (rows already sum to 1: unchanged); k < 1 keeps one.
  double lost = -1;
  const Dense all = Dense(calibrate::truncateWeights(sample(), 99, 0.0, &lost));
  EXPECT_LT((all - sample()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(lost, 0.0);
  const auto one = calibrate::truncateWeights(sample(), 0);
  EXPECT_EQ(one.nonZeros(), 2);
  EXPECT_EQ(one.coeff(1, 1), 1.0);
}

}  // namespace
