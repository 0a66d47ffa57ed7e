#pragma once
// Private: the data terms' correspondence (cage_icp.cpp, surface_projection.cpp).
#include <Eigen/Core>
#include <optional>

#include "calibrate/triangle_bvh.h"

namespace calibrate {

struct SurfacePair {
  SurfacePoint point;      // the closest input point
  Eigen::Vector3d normal;  // the input's vertex normals interpolated there, unit length
};

// The closest input point to p when it lies within maxDistance and the input's interpolated
// normal there does not vanish and agrees with `facing` (p's own unit normal):
// facing·n ≥ minNormalDot. inputNormals: the input's per-vertex normals. hint: the face found
// last time for this query (a bound for the search), updated whatever the outcome.
inline std::optional<SurfacePair> closestPair(const TriangleBvh& input,
                                              const th::MatX3d& inputNormals,
                                              const Eigen::Vector3d& p, int& hint,
                                              double maxDistance, const Eigen::Vector3d& facing,
                                              double minNormalDot) {
  const SurfacePoint sp = input.closest(p, hint);
  hint = sp.face;
  if (sp.face < 0 || sp.distance > maxDistance) return std::nullopt;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k)
    n += sp.barycentric[k] * inputNormals.row(input.faces()(sp.face, k)).transpose();
  if (n.norm() == 0) return std::nullopt;
  n.normalize();
  if (facing.dot(n) < minNormalDot) return std::nullopt;
  return SurfacePair{sp, n};
}

}  // namespace calibrate
