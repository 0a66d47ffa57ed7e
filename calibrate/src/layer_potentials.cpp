#include "calibrate/layer_potentials.h"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

namespace calibrate {

bool isDegenerateTriangle(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                          const Eigen::Vector3d& v2) {
  const double twiceArea = (v1 - v0).cross(v2 - v0).norm();
  const double scale =
      std::max({(v1 - v0).squaredNorm(), (v2 - v1).squaredNorm(), (v0 - v2).squaredNorm()});
  return !(twiceArea > 1e-14 * scale);
}

TriangleGeometry triangleGeometry(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                  const Eigen::Vector3d& v2) {
  if (isDegenerateTriangle(v0, v1, v2))
    throw std::logic_error("triangleGeometry: degenerate triangle (see isDegenerateTriangle)");
  TriangleGeometry T;
  T.v[0] = v0, T.v[1] = v1, T.v[2] = v2;
  const Eigen::Vector3d c = (v1 - v0).cross(v2 - v0);
  const double twiceArea = c.norm();
  T.area = 0.5 * twiceArea;
  T.n = c / twiceArea;
  for (int e = 0; e < 3; ++e) {
    const Eigen::Vector3d d = T.v[(e + 1) % 3] - T.v[e];
    T.length[e] = d.norm();
    T.t[e] = d / T.length[e];
    T.m[e] = T.t[e].cross(T.n);  // counter-clockwise: the interior is on the left of t
  }
  for (int k = 0; k < 3; ++k)  // φ_k rises from the opposite edge towards v_k
    T.grad[k] = T.n.cross(T.v[(k + 2) % 3] - T.v[(k + 1) % 3]) / twiceArea;
  return T;
}

}  // namespace calibrate
