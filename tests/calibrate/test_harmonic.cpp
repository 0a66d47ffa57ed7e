// Harmonic coordinates (calibrate/harmonic.h) and mean value coordinates (mean_value.h):
// partition of unity, non-negativity, interpolation on the cage, linear precision.
#include <gtest/gtest.h>

#include "common/error.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "calibrate/fit.h"
#include "calibrate/harmonic.h"
#include "calibrate/layer_potentials.h"
#include "calibrate/mean_value.h"
#include "calibrate/winding_number.h"
#include "common/obj_io.h"
#include "seed_binding.h"
#include "synthetic_cage.h"
#include "test_support.h"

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

// Closed-form layer potentials (layer_potentials.h) against brute-force quadrature: the
// triangle split into n² similar pieces, each with the 3-point edge-midpoint rule.
calibrate::TriangleLayers quadratureLayers(const calibrate::TriangleGeometry& T,
                                           const Eigen::Vector3d& eta, int n) {
  calibrate::TriangleLayers q;
  const Eigen::Vector3d e1 = (T.v[1] - T.v[0]) / n, e2 = (T.v[2] - T.v[0]) / n;
  const double pieceArea = T.area / (n * n);
  auto addPiece = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      const Eigen::Vector3d& c) {
    for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.5 * (a + b)), Eigen::Vector3d(0.5 * (b + c)),
                                     Eigen::Vector3d(0.5 * (c + a))}) {
      const Eigen::Vector3d d = x - eta;
      const double r = d.norm(), w = pieceArea / 3 / (4 * std::numbers::pi);
      q.single += w / r;
      const double k = w * T.n.dot(d) / (r * r * r);
      for (int j = 0; j < 3; ++j)
        q.dbl[j] += k * (j == 0 ? 1 - T.grad[1].dot(x - T.v[2]) - T.grad[2].dot(x - T.v[0])
                                : T.grad[j].dot(x - T.v[(j + 1) % 3]));
    }
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; i + j < n; ++j) {
      const Eigen::Vector3d p = T.v[0] + i * e1 + j * e2;
      addPiece(p, p + e1, p + e2);
      if (i + j + 1 < n) addPiece(p + e1, p + e1 + e2, p + e2);
    }
  return q;
}

TEST(LayerPotentials, MatchQuadratureAroundTheTriangle) {
  const auto T =
      calibrate::triangleGeometry(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(1.2, 0.1, 0.2),
                                  Eigen::Vector3d(0.3, 0.9, 0.6));
  const Eigen::Vector3d c = (T.v[0] + T.v[1] + T.v[2]) / 3;
  // Above, below, beside (in the plane, outside), beyond a corner and far away.
  const Eigen::Vector3d probes[] = {
      c + 0.4 * T.n, c - 0.3 * T.n + Eigen::Vector3d(0.2, 0.1, 0), T.v[1] + 0.5 * (T.v[1] - c),
      T.v[2] + Eigen::Vector3d(0.3, 0.4, -0.5), Eigen::Vector3d(5, -3, 2)};
  for (const Eigen::Vector3d& p : probes) {
    const auto exact = calibrate::triangleLayers(T, p);
    const auto q = quadratureLayers(T, p, 200);
    EXPECT_NEAR(exact.single, q.single, 1e-5 * std::abs(q.single)) << p.transpose();
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(exact.dbl[k], q.dbl[k], 1e-5 * q.dbl.cwiseAbs().maxCoeff() + 1e-12)
          << p.transpose();
  }
}

TEST(LayerPotentials, LimitsOnTheTriangle) {
  const auto T = calibrate::triangleGeometry(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
                                             Eigen::Vector3d(0.2, 0.8, 0));
  const Eigen::Vector3d bary(0.5, 0.3, 0.2);
  const Eigen::Vector3d x = bary[0] * T.v[0] + bary[1] * T.v[1] + bary[2] * T.v[2];
  const auto self = calibrate::triangleLayers(T, x, true);
  const auto below = calibrate::triangleLayers(T, x - 1e-9 * T.n);
  const auto above = calibrate::triangleLayers(T, x + 1e-9 * T.n);
  // The single layer is continuous across the triangle...
  EXPECT_NEAR(self.single, below.single, 1e-8);
  EXPECT_NEAR(self.single, above.single, 1e-8);
  EXPECT_GT(self.single, 0);
  // ...the double layer jumps by the density: ±½ φ_k on either side, 0 (principal value) on it.
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(below.dbl[k], 0.5 * bary[k], 1e-8);
    EXPECT_NEAR(above.dbl[k], -0.5 * bary[k], 1e-8);
    EXPECT_EQ(self.dbl[k], 0);
  }
  // On an edge's line and at a corner: finite, no NaN.
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.5 * (T.v[0] + T.v[1])), T.v[2], Eigen::Vector3d(2, 0, 0)}) {
    const auto l = calibrate::triangleLayers(T, p);
    EXPECT_TRUE(std::isfinite(l.single) && l.dbl.allFinite()) << p.transpose();
  }
}

// Both discretisations pass the same behavioural tests.
class HarmonicMethods : public ::testing::TestWithParam<calibrate::HarmonicMethod> {
 protected:
  HarmonicOptions options(int resolution) const {
    HarmonicOptions o;
    o.method = GetParam();
    o.resolution = resolution;
    return o;
  }
};

TEST_P(HarmonicMethods, PartitionOfUnityNonNegativityAndLinearPrecision) {
  const auto cage = th::test::wobblyCage();
  const th::MatX3d pts = randomPointsInBall(300, 0.6, 3);  // the cage's radius is ≥ 0.75
  calibrate::HarmonicStats stats;
  const auto H = harmonicCoordinates(cage.V, cage.F, pts, options(24), &stats);
  ASSERT_EQ(H.rows(), pts.rows());
  ASSERT_EQ(H.cols(), cage.V.rows());
  EXPECT_EQ(stats.method, GetParam());
  if (GetParam() == calibrate::HarmonicMethod::Grid) {
    EXPECT_GT(stats.unknowns, 1000);
  } else {
    EXPECT_EQ(stats.fluxUnknowns, cage.F.rows());
    EXPECT_NEAR(stats.minWinding, 1.0, 1e-9);
  }
  // Grid: an M-matrix, exactly non-negative. Boundary: non-negative up to the flux
  // discretisation error, which is well below the smallest weight here (about 3e-4).
  EXPECT_GE(H.minCoeff(), -1e-12);
  EXPECT_LT((H.rowwise().sum().array() - 1).abs().maxCoeff(), 1e-10);
  // Every cage vertex influences the interior (harmonic functions are positive inside).
  EXPECT_GT(H.colwise().maxCoeff().minCoeff(), 0);
  const Eigen::Matrix3d A = someLinearMap();
  const Eigen::RowVector3d t(0.5, -2, 3);
  const th::MatX3d moved = H * ((cage.V * A.transpose()).rowwise() + t);
  const th::MatX3d expected = (pts * A.transpose()).rowwise() + t;
  EXPECT_LT((moved - expected).rowwise().norm().maxCoeff(), 1e-9);
  EXPECT_LT((H * cage.V - pts).rowwise().norm().maxCoeff(), 1e-9);
}

// Points just inside the cage near face barycentres: their coordinates tend to the face's
// barycentric coordinates (1/3 each on its three corners) as they approach the face.
struct NearFace {
  th::MatX3d pts;
  std::vector<int> faces;
};
NearFace pointsNearFaces(const th::test::SyntheticCage& cage, double depth) {
  NearFace n;
  n.faces = {3, 40, 77, 101};
  n.pts.resize(4, 3);
  for (int i = 0; i < 4; ++i) {
    const int f = n.faces[static_cast<size_t>(i)];
    const Eigen::Vector3d c =
        (cage.V.row(cage.F(f, 0)) + cage.V.row(cage.F(f, 1)) + cage.V.row(cage.F(f, 2))) / 3.0;
    n.pts.row(i) = ((1 - depth) * c).transpose();  // star-shaped about the origin: inside
  }
  return n;
}
double interpolationError(const th::test::SyntheticCage& cage, const NearFace& n,
                          const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>& H) {
  double e = 0;
  for (int i = 0; i < 4; ++i) {
    Eigen::VectorXd target = Eigen::VectorXd::Zero(cage.V.rows());
    for (int k = 0; k < 3; ++k) target[cage.F(n.faces[static_cast<size_t>(i)], k)] = 1.0 / 3.0;
    e = std::max(e, (H.row(i).transpose() - target).cwiseAbs().sum());
  }
  return e;
}

TEST_P(HarmonicMethods, InterpolateTheCage) {
  const auto cage = th::test::wobblyCage();
  const NearFace n = pointsNearFaces(cage, 0.005);
  ASSERT_GT(calibrate::windingNumbers(cage.V, cage.F, n.pts).minCoeff(), 0.5);
  if (GetParam() == calibrate::HarmonicMethod::Grid) {
    // Plain trilinear interpolation: first order at the boundary, better as the grid refines.
    HarmonicOptions plain = options(12);
    plain.boundaryBand = 0;
    const double coarse =
        interpolationError(cage, n, harmonicCoordinates(cage.V, cage.F, n.pts, plain));
    plain.resolution = 40;
    const double fine =
        interpolationError(cage, n, harmonicCoordinates(cage.V, cage.F, n.pts, plain));
    EXPECT_LT(fine, coarse);
    EXPECT_LT(fine, 0.25);
    // With the near-cage correction (the default): exact on the cage, and much closer next to
    // it than the plain grid at the same resolution.
    calibrate::HarmonicStats stats;
    const double corrected = interpolationError(
        cage, n, harmonicCoordinates(cage.V, cage.F, n.pts, options(12), &stats));
    EXPECT_EQ(stats.nearCagePoints, 4);
    std::printf("interpolation error at depth 0.005: plain %.3g (12), %.3g (40); corrected %.3g\n",
                coarse, fine, corrected);
    EXPECT_LT(corrected, 0.25 * coarse);
    const NearFace on = pointsNearFaces(cage, 0);
    EXPECT_LT(
        interpolationError(cage, on, harmonicCoordinates(cage.V, cage.F, on.pts, options(12))),
        1e-12);
  } else {
    // Exact layer potentials: better the closer the point, and close already.
    const double far =
        interpolationError(cage, n, harmonicCoordinates(cage.V, cage.F, n.pts, options(0)));
    const NearFace closer = pointsNearFaces(cage, 1e-5);
    const double near = interpolationError(
        cage, closer, harmonicCoordinates(cage.V, cage.F, closer.pts, options(0)));
    EXPECT_LT(near, far);
    EXPECT_LT(far, 0.1);    // measured 0.04 (L1 over the row)
    EXPECT_LT(near, 1e-3);  // measured 8e-5
  }
}

TEST_P(HarmonicMethods, PointOutsideIsRejected) {
  const auto cage = th::test::wobblyCage(1);
  th::MatX3d far(1, 3);
  far << 10, 0, 0;
  // A broken precondition (callers check enclosure first): a logic error, not bad input.
  EXPECT_THROW(harmonicCoordinates(cage.V, cage.F, far, options(12)), std::logic_error);
  if (GetParam() == calibrate::HarmonicMethod::Boundary) {
    th::MatX3d justOutside(1, 3);
    justOutside << 1.5, 0, 0;  // inside the grid's box, outside the cage (radius ≤ 1.25)
    EXPECT_THROW(harmonicCoordinates(cage.V, cage.F, justOutside, options(12)), std::logic_error);
  }
}

TEST_P(HarmonicMethods, ACageItCannotDiscretiseIsAnInputErrorNamingTheSource) {
  auto cage = th::test::wobblyCage(1);
  th::MatX3d centre(1, 3);
  centre << 0, 0, 0;
  // Grid: flattened to a sliver, the cage holds no grid node; boundary: a triangle collapsed to
  // a point has no area.
  if (GetParam() == calibrate::HarmonicMethod::Grid) {
    cage.V.col(2) *= 1e-3;
  } else {
    const Eigen::RowVector3d corner = cage.V.row(cage.F(0, 0));
    cage.V.row(cage.F(0, 1)) = corner;
    cage.V.row(cage.F(0, 2)) = corner;
  }
  try {
    harmonicCoordinates(cage.V, cage.F, centre, options(8), nullptr, {}, "generic_head.obj");
    FAIL() << "a degenerate cage was discretised";
  } catch (const th::InputError& e) {
    EXPECT_EQ(e.file(), "generic_head.obj");
  }
}

INSTANTIATE_TEST_SUITE_P(BothMethods, HarmonicMethods,
                         ::testing::Values(calibrate::HarmonicMethod::Grid,
                                           calibrate::HarmonicMethod::Boundary),
                         [](const auto& param) {
                           return std::string(calibrate::harmonicMethodName(param.param));
                         });

// Points between the cage and half an edge inside it, the band the grid's near-cage correction
// acts on.
th::MatX3d pointsNearTheCage(const th::test::SyntheticCage& cage, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> face(0, static_cast<int>(cage.F.rows()) - 1);
  std::uniform_real_distribution<double> u(0, 1);
  th::MatX3d P(count, 3);
  for (int i = 0; i < count; ++i) {
    const int f = face(rng);
    double a = u(rng), b = u(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const Eigen::Vector3d x = (1 - a - b) * cage.V.row(cage.F(f, 0)).transpose() +
                              a * cage.V.row(cage.F(f, 1)).transpose() +
                              b * cage.V.row(cage.F(f, 2)).transpose();
    P.row(i) = ((1 - 0.15 * u(rng) * u(rng)) * x).transpose();  // star-shaped: inside
  }
  return P;
}

TEST(GridHarmonicCoordinates, NearCageCorrectionKeepsPartitionOfUnityAndLinearPrecision) {
  const auto cage = th::test::wobblyCage();
  const th::MatX3d pts = pointsNearTheCage(cage, 200, 6);
  ASSERT_GT(calibrate::windingNumbers(cage.V, cage.F, pts).minCoeff(), 0.5);
  HarmonicOptions o;
  o.resolution = 20;
  calibrate::HarmonicStats stats;
  const auto H = harmonicCoordinates(cage.V, cage.F, pts, o, &stats);
  EXPECT_GT(stats.nearCagePoints, 100);
  EXPECT_LT((H.rowwise().sum().array() - 1).abs().maxCoeff(), 1e-10);
  const Eigen::Matrix3d A = someLinearMap();
  const Eigen::RowVector3d t(0.5, -2, 3);
  const th::MatX3d moved = H * ((cage.V * A.transpose()).rowwise() + t);
  const th::MatX3d expected = (pts * A.transpose()).rowwise() + t;
  EXPECT_LT((moved - expected).rowwise().norm().maxCoeff(), 1e-9);
  // Not an M-matrix property any more next to the cage, but close to it.
  EXPECT_GT(H.minCoeff(), -0.01);
}

TEST(GridHarmonicCoordinates, NearCageCorrectionReducesTheRefinementChangeThere) {
  // The weights next to the cage change less from one grid to one twice as fine with the
  // correction than without it (on the seed's generic the max halves: calibrate/README.md).
  const auto cage = th::test::wobblyCage();
  const th::MatX3d pts = pointsNearTheCage(cage, 200, 7);
  auto change = [&](double band) {
    HarmonicOptions o;
    o.boundaryBand = band;
    o.resolution = 16;
    const auto coarse = harmonicCoordinates(cage.V, cage.F, pts, o);
    o.resolution = 32;
    return (coarse - harmonicCoordinates(cage.V, cage.F, pts, o)).cwiseAbs().maxCoeff();
  };
  const double plain = change(0), corrected = change(HarmonicOptions{}.boundaryBand);
  std::printf("max refinement change near the cage: plain %.3g, corrected %.3g\n", plain,
              corrected);
  EXPECT_LT(corrected, 0.75 * plain);
}

TEST(BoundaryHarmonicCoordinates, AgreeWithTheFineGrid) {
  // Two independent discretisations of one Laplace problem: the boundary method against the
  // grid at a fine resolution, away from the boundary where the grid is accurate.
  const auto cage = th::test::wobblyCage();
  const th::MatX3d pts = randomPointsInBall(50, 0.5, 4);
  HarmonicOptions grid;
  grid.method = calibrate::HarmonicMethod::Grid;
  grid.resolution = 48;
  const auto Hg = harmonicCoordinates(cage.V, cage.F, pts, grid);
  HarmonicOptions boundary;
  boundary.method = calibrate::HarmonicMethod::Boundary;
  const auto Hb = harmonicCoordinates(cage.V, cage.F, pts, boundary);
  const double maxDiff = (Hg - Hb).cwiseAbs().maxCoeff();
  const double maxWeight = Hb.cwiseAbs().maxCoeff();
  EXPECT_GT(maxWeight, 0.05);
  EXPECT_LT(maxDiff, 0.03);  // measured 0.016, the grid's own refinement change is larger
}

TEST(BoundaryHarmonicCoordinates, ConvergeAtSecondOrderAsTheFluxIsRefined) {
  // Splitting every face into 4 for the flux (the data stay linear on the cage's faces): the
  // change from each refinement to the next falls by about 4 (second order), not 2.
  const auto cage = th::test::wobblyCage(1);
  const th::MatX3d pts = randomPointsInBall(100, 0.7, 5);
  Eigen::Matrix<double, -1, -1, Eigen::RowMajor> H[3];
  for (int level = 0; level < 3; ++level) {
    HarmonicOptions o;
    o.method = calibrate::HarmonicMethod::Boundary;
    o.fluxSubdivisions = level;
    calibrate::HarmonicStats stats;
    H[level] = harmonicCoordinates(cage.V, cage.F, pts, o, &stats);
    EXPECT_EQ(stats.fluxUnknowns, cage.F.rows() << (2 * level));
    EXPECT_LT((H[level].rowwise().sum().array() - 1).abs().maxCoeff(), 1e-10);
    EXPECT_LT((H[level] * cage.V - pts).rowwise().norm().maxCoeff(), 1e-9);
  }
  const double first = (H[1] - H[0]).cwiseAbs().maxCoeff();
  const double second = (H[2] - H[1]).cwiseAbs().maxCoeff();
  EXPECT_GT(first, 0);
  EXPECT_LT(second, 0.35 * first);  // measured 0.22
}

TEST(BoundaryHarmonicCoordinates, SeedGenericIsLinearlyPrecise) {
  TH_REQUIRE_SHARED(sm, "standardizeme");
  calibrate::FitOptions o;
  o.harmonic.method = calibrate::HarmonicMethod::Boundary;
  const th::test::SeedBinding s = th::test::bindSeedGeneric(sm, o);
  EXPECT_NEAR(s.report.harmonic.minWinding, 1.0, 1e-6);  // every vertex inside its cage
  EXPECT_LT((s.binding.H.rowwise().sum().array() - 1).abs().maxCoeff(), 1e-10);
  // Vertices within a cage edge length of the cage dip below 0 (measured -0.02; the grid's
  // MVC corners give -1e-3): the P0 flux's discretisation error, see the bench's refinement.
  EXPECT_GT(s.binding.H.minCoeff(), -0.05);
  EXPECT_LT(th::test::affinePrecisionError(s), 1e-10);  // solver precision
}

}  // namespace
