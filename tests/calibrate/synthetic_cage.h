#pragma once
// A small star-shaped, non-convex closed cage for the harmonic-coordinate tests: an octahedron
// subdivided twice, its vertices pushed onto r(θ, φ) = 1 + 0.25·sin(3θ)·cos(2φ).
#include <cmath>

#include "calibrate/cage.h"

namespace th::test {

struct SyntheticCage {
  th::MatX3d V;
  th::MatX3i F;
};

inline SyntheticCage wobblyCage(int levels = 2) {
  th::MatX3d V(6, 3);
  V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  th::MatX3i F(8, 3);
  F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  const calibrate::Subdivision s = calibrate::subdivideMidpoint(F, 6, levels);
  SyntheticCage c;
  c.F = s.F;
  c.V = s.S * V;
  for (Eigen::Index i = 0; i < c.V.rows(); ++i) {
    const Eigen::Vector3d u = c.V.row(i).normalized();
    const double theta = std::acos(u.z()), phi = std::atan2(u.y(), u.x());
    c.V.row(i) = (u * (1 + 0.25 * std::sin(3 * theta) * std::cos(2 * phi))).transpose();
  }
  return c;
}

}  // namespace th::test
