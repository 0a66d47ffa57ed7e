#include "synthetic_head.h"

#include <cmath>

namespace app {

th::MatX3d warpHead(const th::MatX3d& V, double strength) {
  const th::Aabb box = th::boundingBox(V);
  const Eigen::Vector3d c = box.center(), e = box.extent();
  const double s = strength;
  const Eigen::Vector3d scale(1 + 0.07 * s, 1 - 0.04 * s, 1 + 0.05 * s);
  struct Bump {
    Eigen::Vector3d center;  // in box-normalised coordinates, [-0.5, 0.5]^3
    double radius;           // same units
    Eigen::Vector3d push;    // displacement at the centre, same units
  };
  // Positions relative to a head looking along +z, +y up, +x the face's left.
  const Bump bumps[] = {
      {{0.35, -0.25, 0.1}, 0.22, {0.03, 0, 0}},    // jaw widens (left)
      {{-0.35, -0.25, 0.1}, 0.22, {-0.03, 0, 0}},  // jaw widens (right)
      {{0.0, 0.02, 0.5}, 0.12, {0, -0.01, 0.025}}, // longer nose
      {{0.25, -0.05, 0.35}, 0.15, {0.015, 0, 0.01}},  // fuller cheeks
      {{-0.25, -0.05, 0.35}, 0.15, {-0.015, 0, 0.01}},
      {{0.0, 0.5, -0.1}, 0.35, {0, 0.03, -0.01}},  // higher cranium
  };
  th::MatX3d out(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d p = V.row(i).transpose();
    const Eigen::Vector3d u = (p - c).cwiseQuotient(e);  // normalised
    Eigen::Vector3d q = scale.cwiseProduct(u);
    for (const Bump& b : bumps) {
      const double g = std::exp(-(u - b.center).squaredNorm() / (b.radius * b.radius));
      q += s * g * b.push;
    }
    out.row(i) = (c + q.cwiseProduct(e)).transpose();
  }
  return out;
}

}  // namespace app
