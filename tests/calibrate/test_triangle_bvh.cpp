// Closest-point queries of calibrate/triangle_bvh.h against a brute-force loop, with and without
// a hint face (which may be far off: it must only bound the search, never change the result).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "calibrate/triangle_bvh.h"
#include "common/point_triangle.h"
#include "grid_mesh.h"

namespace {
using namespace calibrate;

TEST(TriangleBvh, ClosestMatchesBruteForceWithAnyHint) {
  th::Mesh m = th::test::gridMesh(24, 2.0);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)  // a bumpy sheet, so faces compete
    m.V(v, 2) = 0.3 * std::sin(3 * m.V(v, 0)) * std::cos(2 * m.V(v, 1));
  const TriangleBvh bvh(m.V, m.F);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 2.5);
  std::uniform_int_distribution<int> face(0, static_cast<int>(m.F.rows()) - 1);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d q(u(rng), u(rng), 0.4 * u(rng) - 0.4);
    double brute = INFINITY;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      Eigen::Vector3d c;
      brute =
          std::min(brute, std::sqrt(th::pointTriangleDistanceSquared(
                              q, m.V.row(m.F(f, 0)), m.V.row(m.F(f, 1)), m.V.row(m.F(f, 2)), &c)));
    }
    const SurfacePoint plain = bvh.closest(q);
    EXPECT_NEAR(plain.distance, brute, 1e-12);
    const SurfacePoint hinted = bvh.closest(q, face(rng));  // usually a far face
    EXPECT_NEAR(hinted.distance, brute, 1e-12);
    EXPECT_NEAR((hinted.point - q).norm(), hinted.distance, 1e-12);
    EXPECT_NEAR(bvh.closest(q, plain.face).distance, brute, 1e-12);  // the right face
    EXPECT_NEAR(bvh.closest(q, -5).distance, brute, 1e-12);          // no hint
  }
}

}  // namespace
