#pragma once
// Exact squared distance from a point to a triangle (Ericson, Real-Time Collision Detection,
// §5.1.5: Voronoi-region tests on barycentric coordinates). Degenerate triangles fall back to
// the nearest edge.
#include <Eigen/Core>

#include "common/mesh.h"

namespace th {

double pointTriangleDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                    Eigen::Vector3d* closest = nullptr);

// Closest distance from q to the triangle mesh (#V×3, #F×3): every triangle, exactly (for a few
// queries; calibrate/triangle_bvh.h for many).
double distanceToMesh(const MatX3d& V, const MatX3i& F, const Eigen::Vector3d& q);

}  // namespace th
