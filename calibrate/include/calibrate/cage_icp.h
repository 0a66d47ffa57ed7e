#pragma once
// Cage ICP: because the fitted face is linear in the cage (p' = H·C', Joshi et al. 2007), the
// cage itself is optimised so the deformed generic hugs the input surface while the feature
// points stay near their landmarks (the refined fit's first stage, after Tóth & Kunkli §4.6's
// input cage; docs/refined-fit.md).
//
// The face is modelled as P = P₀ + H̃·(C' − C₀): P₀ = H·C₀ is the paper's fit with the full
// harmonic coordinates, H̃ a sparse (truncated, weight_truncation.h) copy that carries the
// correction, so the start is exactly the paper's face and the model is exactly linear in C'.
// Each iteration (a non-rigid ICP in the cage's coordinates):
//   1. closest points q_i on the input for the data vertices (a mask, e.g. the skin);
//      pairs farther than maxDistance or whose normals disagree (n_fit·n_in < minNormalDot) are
//      rejected, the rest are weighted by a Welsch-style robust kernel;
//   2. targets t_i = P_i + β(q_i − P_i) + (1 − β)·n_in n_inᵀ(q_i − P_i) (point-to-plane with a
//      little point-to-point for stability), which keeps x, y, z decoupled;
//   3. minimise Σ w_i |P_i(C') − t_i|² + α|L(C' − C₀)|² + μ Σ_l |H_l C' − ℓ_l|²
//      (L: the cage's graph Laplacian, common/mesh_graph.h; ℓ_l: the landmarks), one #C×#C
//      sparse SPD system for three right-hand sides; the symbolic factorisation is computed
//      once and reused.
#include <vector>

#include "calibrate/landmark_constraint.h"
#include "calibrate/triangle_bvh.h"
#include "calibrate/weight_truncation.h"
#include "common/mesh.h"

namespace calibrate {

struct RefineOptions {
  int iterations = 15;
  double smoothness = 1e-3;    // α, relative to the data term's total weight (scale-free)
  double landmarkWeight = 10;  // μ per landmark, relative to one data vertex
  double maxDistance = 0;      // absolute; 0 → 5 % of the input's bounding-box diagonal
  double minNormalDot = 0.3;   // reject pairs whose normals differ by more than ~73°
  double pointToPoint = 0.1;   // β
  double convergence = 1e-6;   // stop when the cage moves less than this × diagonal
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

// P0: #V×3, the face at cage0 (H·C₀); H: #V×#C; cage0: #C×3 with triangles cageF; genericF:
// the generic's triangles (for fitted normals); dataMask: #V flags, true where the vertex
// should hug the input (skin); input: the input's BVH with inputNormals its per-vertex
// normals; landmarks index rows of H. Shapes are checked with assert.
RefineResult refineCage(const th::MatX3d& P0, const SparseWeights& H, const th::MatX3d& cage0,
                        const th::MatX3i& cageF, const th::MatX3i& genericF,
                        const std::vector<bool>& dataMask, const TriangleBvh& input,
                        const th::MatX3d& inputNormals,
                        const std::vector<LandmarkConstraint>& landmarks,
                        const RefineOptions& options = {});

}  // namespace calibrate
