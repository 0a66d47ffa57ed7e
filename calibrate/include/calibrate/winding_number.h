#pragma once
// Generalized winding number (Jacobson, Kavan & Sorkine-Hornung 2013, §3): the sum of the signed
// solid angles of the triangles seen from q, divided by 4π. 1 inside and 0 outside a closed,
// outward-wound surface; degrades gracefully (≈ ½ across holes) for open or holed ones.
#include <Eigen/Core>
#include <vector>

#include "common/mesh.h"

namespace calibrate {

double windingNumber(const th::MatX3d& V, const th::MatX3i& F, const Eigen::Vector3d& q);

// Winding numbers of every row of Q (#Q×3) w.r.t. (V, F); parallel over Q.
Eigen::VectorXd windingNumbers(const th::MatX3d& V, const th::MatX3i& F, const th::MatX3d& Q);

class TriangleBvh;

// Fast exact inside test for a CLOSED, outward-wound mesh given as a BVH: the signed count of
// crossings of a ray from each row of Q to infinity (the integer winding number). For open
// meshes use windingNumbers. Returns one flag per row (true = inside).
std::vector<char> insideClosed(const TriangleBvh& closedMesh, const th::MatX3d& Q);

}  // namespace calibrate
