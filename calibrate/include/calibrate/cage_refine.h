#pragma once
// Cage refinement: because the fitted face is linear in the cage (p' = H·C', Joshi et al. 2007),
// the cage itself can be optimised so the deformed generic hugs the input surface while the
// feature points stay on their landmarks (talkinghead's improvement over Tóth & Kunkli §4.6,
// whose ray-cast distance reduction leaves the eyes, ears and neck visibly off).
//
// Each iteration (a non-rigid ICP in the cage's coordinates):
//   1. P = H·C'; closest points q_i on the input for the data vertices (a mask, e.g. the skin);
//      pairs farther than maxDistance or whose normals disagree (n_fit·n_in < minNormalDot) are
//      rejected, the rest are weighted by a Welsch-style robust kernel;
//   2. targets t_i = P_i + β(q_i − P_i) + (1 − β)·n_in n_inᵀ(q_i − P_i) (point-to-plane with a
//      little point-to-point for stability), which keeps x, y, z decoupled;
//   3. minimise Σ w_i |H_i C' − t_i|² + α|L(C' − C₀)|² + μ Σ_l |H_l C' − ℓ_l|²
//      (L: the cage's graph Laplacian, ℓ_l: the landmarks, μ ≫ 1: strongly held),
//      one #C×#C sparse SPD system for three right-hand sides; the symbolic factorisation is
//      computed once and reused.
// H is sparse (rows: fitted vertices, columns: cage vertices); shapes are checked with assert.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "calibrate/triangle_bvh.h"
#include "common/mesh.h"

namespace calibrate {

using SparseWeights = Eigen::SparseMatrix<double, Eigen::RowMajor>;

struct LandmarkConstraint {
  int vertex;              // row of H (a generic vertex)
  Eigen::Vector3d target;  // landmark position on the input
};

struct RefineOptions {
  int iterations = 10;
  double smoothness = 1.0;       // α, relative to the data term's total weight (scale-free)
  double landmarkWeight = 1e3;   // μ per landmark, relative to one data vertex
  double maxDistance = 0;        // absolute; 0 → 5 % of the input's bounding-box diagonal
  double minNormalDot = 0.3;     // reject pairs whose normals differ by more than ~73°
  double pointToPoint = 0.1;     // β
  double convergence = 1e-6;     // stop when the cage moves less than this × diagonal
};

struct RefineIteration {
  int pairs = 0;              // accepted correspondences
  double meanDistance = 0;    // over accepted pairs, before the solve
  double cageMotion = 0;      // max |ΔC| of the solve
};

struct RefineResult {
  th::MatX3d cage;  // #C×3
  std::vector<RefineIteration> iterations;
};

// genericF: the generic's triangles (for fitted normals); dataMask: #V flags, true where the
// vertex should hug the input (skin); inputNormals: per-vertex normals of the input mesh.
RefineResult refineCage(const SparseWeights& H, const th::MatX3d& cage0, const th::MatX3i& cageF,
                        const th::MatX3i& genericF, const std::vector<bool>& dataMask,
                        const TriangleBvh& input, const th::MatX3d& inputNormals,
                        const std::vector<LandmarkConstraint>& landmarks,
                        const RefineOptions& options = {});

// Keeps the k largest weights of each row of a dense H (#V×#C), drops weights below `floor`,
// and renormalises each row to sum 1 (partition of unity). maxRowError (optional) receives the
// largest L1 mass removed from a row before renormalisation.
SparseWeights truncateWeights(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                                                   Eigen::RowMajor>>& H,
                              int k, double floor = 0.0, double* maxRowError = nullptr);

}  // namespace calibrate
