#include "calibrate/winding_number.h"

#include "calibrate/parallel.h"
#include "calibrate/triangle_bvh.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace calibrate {

double windingNumber(const th::MatX3d& V, const th::MatX3i& F, const Eigen::Vector3d& q) {
  double sum = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose() - q;
    const Eigen::Vector3d b = V.row(F(f, 1)).transpose() - q;
    const Eigen::Vector3d c = V.row(F(f, 2)).transpose() - q;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    // Van Oosterom & Strackee: tan(Ω/2) = det / (|a||b||c| + (a·b)|c| + (b·c)|a| + (c·a)|b|).
    const double det = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    sum += 2.0 * std::atan2(det, den);
  }
  return sum / (4.0 * std::numbers::pi);
}

Eigen::VectorXd windingNumbers(const th::MatX3d& V, const th::MatX3i& F, const th::MatX3d& Q) {
  Eigen::VectorXd w(Q.rows());
  parallelFor(Q.rows(), [&](long long i) { w[i] = windingNumber(V, F, Q.row(i).transpose()); });
  return w;
}

std::vector<char> insideClosed(const TriangleBvh& mesh, const th::MatX3d& Q) {
  std::vector<char> inside(static_cast<size_t>(Q.rows()), 0);
  // An irrational-looking direction keeps the rays off edges and vertices of axis-aligned cages.
  const Eigen::Vector3d d = Eigen::Vector3d(0.5773, 0.5951, 0.5593).normalized();
  parallelFor(Q.rows(), [&](long long i) {
    int crossings = 0;
    for (const RayHit& h : mesh.intersect(Q.row(i).transpose(), d, 0, 1e300))
      crossings += h.facing > 0 ? 1 : -1;
    inside[static_cast<size_t>(i)] = crossings > 0;
  });
  return inside;
}

}  // namespace calibrate
