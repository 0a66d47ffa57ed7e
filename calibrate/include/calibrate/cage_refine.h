#pragma once
// Cage refinement: because the fitted face is linear in the cage (p' = H·C', Joshi et al. 2007),
// the cage itself can be optimised so the deformed generic hugs the input surface while the
// feature points stay on their landmarks (talkinghead's improvement over Tóth & Kunkli §4.6,
// whose ray-cast distance reduction leaves the eyes, ears and neck visibly off).
//
// The face is modelled as P = P₀ + H̃·(C' − C₀): P₀ = H·C₀ is the paper's fit with the full
// harmonic coordinates, H̃ a sparse (truncated, truncateWeights) copy that carries the
// correction, so the start is exactly the paper's face and the model is exactly linear in C'.
// Each iteration (a non-rigid ICP in the cage's coordinates):
//   1. closest points q_i on the input for the data vertices (a mask, e.g. the skin);
//      pairs farther than maxDistance or whose normals disagree (n_fit·n_in < minNormalDot) are
//      rejected, the rest are weighted by a Welsch-style robust kernel;
//   2. targets t_i = P_i + β(q_i − P_i) + (1 − β)·n_in n_inᵀ(q_i − P_i) (point-to-plane with a
//      little point-to-point for stability), which keeps x, y, z decoupled;
//   3. minimise Σ w_i |P_i(C') − t_i|² + α|L(C' − C₀)|² + μ Σ_l |H_l C' − ℓ_l|²
//      + μ Σ_l |P_l(C') − ℓ_l|²  (L: the cage's graph Laplacian, ℓ_l: the landmarks, μ ≫ 1),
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
  double smoothness = 1e-3;     // α, relative to the data term's total weight (scale-free)
  double landmarkWeight = 1e3;  // μ per landmark, relative to one data vertex
  double maxDistance = 0;       // absolute; 0 → 5 % of the input's bounding-box diagonal
  double minNormalDot = 0.3;    // reject pairs whose normals differ by more than ~73°
  double pointToPoint = 0.1;    // β
  double convergence = 1e-6;    // stop when the cage moves less than this × diagonal
};

struct RefineIteration {
  int pairs = 0;            // accepted correspondences
  double meanDistance = 0;  // over accepted pairs, before the solve
  double cageMotion = 0;    // max |ΔC| of the solve
};

struct RefineResult {
  th::MatX3d cage;  // #C×3: C'
  th::MatX3d V;     // #V×3: P₀ + H̃·(C' − C₀), the refined face
  std::vector<RefineIteration> iterations;
};

// P0: #V×3 the face at cage0 (H·C₀); genericF: the generic's triangles (for fitted normals);
// dataMask: #V flags, true where the vertex should hug the input (skin); inputNormals: per-vertex
// normals of the input mesh.
RefineResult refineCage(const th::MatX3d& P0, const SparseWeights& H, const th::MatX3d& cage0,
                        const th::MatX3i& cageF, const th::MatX3i& genericF,
                        const std::vector<bool>& dataMask, const TriangleBvh& input,
                        const th::MatX3d& inputNormals,
                        const std::vector<LandmarkConstraint>& landmarks,
                        const RefineOptions& options = {});

// The last, small surface projection (after refineCage): every data vertex is pulled onto its
// closest input point, through a displacement field D regularised by the generic's own uniform
// Laplacian, (W + λ·LᵀL + εI)·D = W·(Q − P), with the landmark vertices held on their landmarks.
// Known weakness: on thin or hidden geometry (mouth interior, eye sockets) the pull folds a few
// hundred small triangles; fit reports them (report.json quality.inverted_triangles). Vertex order
// and triangles are unchanged; non-data parts (eyeballs…) stay where the cage put them. The FDP's
// zones keep their vertices; their raised-cosine weights are recomputed on the new rest mesh when
// the face is loaded (faps::buildFaceRig), so FAP amplitudes follow the new shape.
struct ProjectOptions {
  int passes = 2;
  double stiffness = 2.0;  // λ
  double maxDistance = 0;  // 0 → 3 % of the input's bounding-box diagonal
  double minNormalDot = 0.5;
  double landmarkWeight = 1e3;
};
th::MatX3d projectToSurface(const th::MatX3d& V, const th::MatX3i& F,
                            const std::vector<bool>& dataMask, const TriangleBvh& input,
                            const th::MatX3d& inputNormals,
                            const std::vector<LandmarkConstraint>& landmarks,
                            const ProjectOptions& options = {});

// Keeps the k largest weights of each row of a dense H (#V×#C), drops weights below `floor`,
// and renormalises each row to sum 1 (partition of unity). maxRowError (optional) receives the
// largest L1 mass removed from a row before renormalisation.
SparseWeights truncateWeights(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>&
        H,
    int k, double floor = 0.0, double* maxRowError = nullptr);

}  // namespace calibrate
