#pragma once
// Geometry checks used by the content tests: closedness per component, triangle–triangle
// intersections (uniform grid), geodesic distances, ray casts.
#include <Eigen/Core>
#include <vector>

#include "common/mesh.h"

namespace th::test {

// Pairs of triangles that intersect and share no vertex (the pairs, sorted, in `pairs`).
int intersectingTrianglePairs(const MatX3d& V, const MatX3i& F,
                              std::vector<std::pair<int, int>>* pairs = nullptr);
// Edge-graph (Dijkstra) distances from `source`.
std::vector<double> edgeGeodesic(const MatX3d& V, const MatX3i& F, int source);
// Distance along the ray to the first triangle hit among faces whose first vertex satisfies
// `component[v] == label`, or +inf.
double rayHit(const MatX3d& V, const MatX3i& F, const std::vector<int>& component, int label,
              const Eigen::Vector3d& origin, const Eigen::Vector3d& dir);
// Signed volume of a closed mesh (positive for outward orientation).
double signedVolume(const MatX3d& V, const MatX3i& F, const std::vector<int>& component, int label);

}  // namespace th::test
