#pragma once
// The triangle mesh shared by every module: struct of arrays, row-major, so V.data() can be
// copied straight into a GPU buffer (style P2).
//
// Shapes: V is #V×3 model units; F is #F×3 0-based vertex indices, counter-clockwise seen from
// outside. UV is #UV×2 (may be empty); FUV is #F×3 indices into UV (empty when UV is empty or
// when the file had no texture coordinates on faces). Vertex order is the file's `v` order and
// is never changed by any stage: the FDP refers to vertices by that index.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace th {

using MatX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatX3f = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatX2d = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

struct Mesh {
  MatX3d V;
  MatX3i F;
  MatX2d UV;
  MatX3i FUV;
  std::string materialLibrary;  // `mtllib` name from the OBJ, if any (kept for round trips)
  std::string materialName;     // first `usemtl`, if any

  int vertexCount() const { return static_cast<int>(V.rows()); }
  int faceCount() const { return static_cast<int>(F.rows()); }
  bool hasUV() const { return UV.rows() > 0 && FUV.rows() == F.rows(); }
};

struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d extent() const { return max - min; }
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
};

Aabb boundingBox(const MatX3d& V);

// Mean length of the faces' edges, each edge counted once per face that has it (shared
// interior edges twice); 0 for no faces. A scale of the mesh's triangles, e.g. of a cage.
double meanEdgeLength(const MatX3d& V, const MatX3i& F);

// Per-vertex area-weighted normals (#V×3, unit length; zero for isolated vertices).
MatX3d vertexNormals(const MatX3d& V, const MatX3i& F);

// Directed edges that are not matched by exactly one opposite edge: 0 for a closed, consistently
// oriented, edge-manifold triangle mesh (boundary, non-manifold and flipped edges all count).
int countUnmatchedEdges(const MatX3i& F);

// Connected components over shared vertices: label per vertex (0..count-1), ordered so
// component 0 is the largest.
std::vector<int> connectedComponents(int vertexCount, const MatX3i& F, int* count = nullptr);

}  // namespace th
