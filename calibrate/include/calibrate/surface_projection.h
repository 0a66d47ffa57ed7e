#pragma once
// Surface projection, the refined fit's step after the cage ICP (cage_icp.h): every data vertex
// is pulled onto its closest input point through a displacement field D regularised by the
// generic's own uniform Laplacian L (common/mesh_graph.h),
//   (W + λ·LᵀL + εI)·D = W·(Q − P),
// with the landmark vertices pulled toward their landmarks. On thin or hidden geometry (mouth
// interior, eye sockets) the pull can fold small triangles: with `rest`, a fold guard freezes
// the vertices of newly inverted triangles (fold_repair.h: invertedTriangles) and re-solves.
// Vertex order and triangles are unchanged; non-data parts (eyeballs…) are not moved. The FDP's
// zones keep their vertices; their raised-cosine weights are recomputed on the new rest mesh
// when the face is loaded (faps::buildFaceRig), so FAP amplitudes follow the new shape.
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <vector>

#include "calibrate/landmark_constraint.h"
#include "calibrate/triangle_bvh.h"
#include "common/mesh.h"

namespace calibrate {

struct ProjectOptions {
  int passes = 4;
  double stiffness = 2.0;  // λ
  double maxDistance = 0;  // absolute; 0 → 3 % of the input's bounding-box diagonal
  // Lenient (~78°): ear rims and backs meet the input at steep angles; the fold guard catches
  // what folds.
  double minNormalDot = 0.2;
  // Per landmark, relative to one data vertex. Moderate on purpose: where a head's marked point
  // and the generic's surface correspondence disagree an exact hold folds the skin around it
  // (docs/refined-fit.md).
  double landmarkWeight = 3;
  // Fold guard (with `rest`): after a solve, the corners of triangles it newly inverts and
  // their 1-ring drop their data pull and are held in place (holdWeight, D → 0); up to
  // foldRetries re-solves per pass.
  int foldRetries = 8;
  double holdWeight = 10.0;
  // Weight of one face-centroid sample (faces whose corners are all data vertices and none
  // within the 1-ring of a landmark), relative to one data vertex; 0: vertices only. The
  // centroid's closest point pulls the triangle's inside toward the input as well, where a
  // vertex-only fit leaves chords across curved and creased skin.
  double faceSampleWeight = 0;
};

// The projection's precomputation for one connectivity F (#F×3 over vertexCount vertices):
// LᵀL of the uniform graph Laplacian, the 1-rings, and the solver holding the symbolic
// factorisation of W + λLᵀL + εI (+ the face samples' blocks), whose pattern is LᵀL's
// whatever the weights. Build once, project many times (tightenToSurface's rounds).
class ProjectionSystem {
 public:
  ProjectionSystem(const th::MatX3i& F, int vertexCount);

  // projectToSurface with this system: V is #V×3 with vertexCount rows; dataMask #V flags;
  // inputNormals the input's per-vertex normals; landmarks index rows of V; rest (optional,
  // #V×3): the generic as modelled, for the fold guard.
  th::MatX3d project(const th::MatX3d& V, const std::vector<bool>& dataMask,
                     const TriangleBvh& input, const th::MatX3d& inputNormals,
                     const std::vector<LandmarkConstraint>& landmarks,
                     const ProjectOptions& options = {}, const th::MatX3d* rest = nullptr);

 private:
  th::MatX3i m_F;
  std::vector<std::vector<int>> m_neighbours;
  Eigen::SparseMatrix<double> m_LtL;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> m_solver;
  bool m_analysed = false;
};

// One projection with a system of its own.
th::MatX3d projectToSurface(const th::MatX3d& V, const th::MatX3i& F,
                            const std::vector<bool>& dataMask, const TriangleBvh& input,
                            const th::MatX3d& inputNormals,
                            const std::vector<LandmarkConstraint>& landmarks,
                            const ProjectOptions& options = {}, const th::MatX3d* rest = nullptr);

}  // namespace calibrate
