#include "calibrate/mean_value.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace calibrate {

void meanValueCoordinates(const th::MatX3d& V, const th::MatX3i& F, const Eigen::Vector3d& x,
                          Eigen::VectorXd& w) {
  const Eigen::Index n = V.rows();
  w.setZero(n);
  Eigen::VectorXd d(n);
  th::MatX3d u(n, 3);
  double scale = 0;
  for (Eigen::Index j = 0; j < n; ++j) scale = std::max(scale, (V.row(j).transpose() - x).norm());
  const double eps = 1e-12 * std::max(scale, 1e-300);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Vector3d p = V.row(j).transpose() - x;
    d[j] = p.norm();
    if (d[j] < eps) {  // at a vertex
      w[j] = 1;
      return;
    }
    u.row(j) = (p / d[j]).transpose();
  }
  constexpr double kEps = 1e-10;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int idx[3] = {F(f, 0), F(f, 1), F(f, 2)};
    double theta[3], c[3], s[3];
    double h = 0;
    for (int i = 0; i < 3; ++i) {
      const double l = (u.row(idx[(i + 1) % 3]) - u.row(idx[(i + 2) % 3])).norm();
      theta[i] = 2 * std::asin(std::min(1.0, l / 2));
      h += theta[i] / 2;
    }
    if (std::numbers::pi - h < kEps) {
      // x lies on this triangle: 2D barycentric weights.
      double b[3];
      for (int i = 0; i < 3; ++i)
        b[i] = std::sin(theta[i]) * d[idx[(i + 2) % 3]] * d[idx[(i + 1) % 3]];
      const double sum = b[0] + b[1] + b[2];
      w.setZero();
      for (int i = 0; i < 3; ++i) w[idx[i]] = b[i] / sum;
      return;
    }
    const double det = u.row(idx[0]).dot(u.row(idx[1]).cross(u.row(idx[2])));
    const double sign = det < 0 ? -1.0 : 1.0;
    bool coplanar = false;
    for (int i = 0; i < 3; ++i) {
      const double sp = std::sin(theta[(i + 1) % 3]), sm = std::sin(theta[(i + 2) % 3]);
      c[i] = 2 * std::sin(h) * std::sin(h - theta[i]) / (sp * sm) - 1;
      s[i] = sign * std::sqrt(std::max(0.0, 1 - c[i] * c[i]));
      if (std::abs(s[i]) <= kEps) coplanar = true;
    }
    if (coplanar) continue;  // x on the triangle's plane but outside it: no contribution
    for (int i = 0; i < 3; ++i) {
      const int ip = (i + 1) % 3, im = (i + 2) % 3;
      w[idx[i]] += (theta[i] - c[ip] * theta[im] - c[im] * theta[ip]) /
                   (d[idx[i]] * std::sin(theta[ip]) * s[im]);
    }
  }
  w /= w.sum();
}

}  // namespace calibrate
