#pragma once
// Exact squared distance from a point to a triangle (Ericson, Real-Time Collision Detection,
// §5.1.5: Voronoi-region tests on barycentric coordinates). Degenerate triangles fall back to
// the nearest edge.
#include <Eigen/Core>

namespace calibrate {

double pointTriangleDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                    Eigen::Vector3d* closest = nullptr);

}  // namespace calibrate
