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
//
// fit's refined pipeline (calibrate/fit.cpp): refineCage → followCageRigidly (parts that are not
// skin) → projectToSurface (skin, fold-guarded) → untangleFolds (fold_untangle.h: the projection's
// few slivers, locally) → repairFolds (what is left), toward the refined cage's face
// (its own few folds then toward the paper's H·C₀) or toward the paper's, whichever keeps no
// more inversions and the landmarks nearer (FitOptions::repairTowardCage) → tightenToSurface
// (one round) → slideToLandmarks (landmark_slide.h) → tightenToSurface (three rounds, feature
// points held firmly) → tightenToSurface with face samples (four rounds, feature points left
// where they are: ProjectOptions::faceSampleWeight, TightenOptions::holdLandmarks) →
// placePartsOnLandmarks.
// Until the slide, landmarks are held moderately (RefineOptions/ProjectOptions::landmarkWeight):
// on the seed's generic an exact hold there costs hundreds of folds (eyelids, ear lobes, mouth
// corners); the slide then moves them onto their landmarks where that folds nothing.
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
// On thin or hidden geometry (mouth interior, eye sockets) the pull can fold small triangles:
// with `rest`, a fold guard freezes the vertices of newly inverted triangles and re-solves, and
// fit runs repairFolds afterwards. Vertex order and triangles are unchanged; non-data parts
// (eyeballs…) are not moved (followCageRigidly placed them). The FDP's
// zones keep their vertices; their raised-cosine weights are recomputed on the new rest mesh when
// the face is loaded (faps::buildFaceRig), so FAP amplitudes follow the new shape.
struct ProjectOptions {
  int passes = 4;
  double stiffness = 2.0;  // λ
  double maxDistance = 0;  // 0 → 3 % of the input's bounding-box diagonal
  // Lenient (~78°): the generic's ear rims and backs meet the input at steep angles, and a
  // stricter test leaves them off the input (the fit→input max); the fold guard catches what
  // folds.
  double minNormalDot = 0.2;
  // Per landmark, relative to one data vertex. Moderate on purpose: where a head's marked point
  // and the generic's surface correspondence disagree (mouth corners, ears: 3–5 % of the head
  // height on the shared heads) an exact hold folds the skin around it; repairFolds would then
  // pull the whole neighbourhood back toward its reference (fit.h: repairTowardCage).
  double landmarkWeight = 3;
  // Fold guard (with `rest`): after a solve, the corners of triangles it newly inverts and
  // their 1-ring drop their data pull and are held in place (holdWeight, D → 0); up to
  // foldRetries re-solves per pass.
  int foldRetries = 8;
  double holdWeight = 10.0;
  // Weight of one face-centroid sample (faces whose corners are all data vertices), relative
  // to one data vertex; 0: vertices only. The centroid's closest point pulls the triangle's
  // inside toward the input as well, where a vertex-only fit leaves chords across curved and
  // creased skin (issue 7's fit→input max lies inside such triangles).
  double faceSampleWeight = 0;
};
// rest (optional, #V×3): the generic as modelled, for the fold guard (invertedTriangles).
th::MatX3d projectToSurface(const th::MatX3d& V, const th::MatX3i& F,
                            const std::vector<bool>& dataMask, const TriangleBvh& input,
                            const th::MatX3d& inputNormals,
                            const std::vector<LandmarkConstraint>& landmarks,
                            const ProjectOptions& options = {}, const th::MatX3d* rest = nullptr);

// Fold guard. A triangle is *inverted* when its normal in V points against its own normal in
// `rest` (the generic as modelled): the count `fit` reports. Flags per triangle of F.
// (Comparing with the sum of the corners' vertex normals instead flags a few triangles of the
// generics' own creases, teeth and tongue even at rest.)
std::vector<bool> invertedTriangles(const th::MatX3d& rest, const th::MatX3i& F,
                                    const th::MatX3d& V);

// Pulls V back toward `reference` (a fit without the folds, e.g. the paper's H·C') wherever V
// inverts a triangle that `reference` does not: X = R + s⊙(V − R) with a per-vertex s ∈ [0, 1],
// halved on the corners of such triangles and their 1-ring each round, spread by a few
// lowering-only smoothing sweeps (no seams), until no new inversion is left; after
// `maxRounds`/2 rounds the offending vertices go straight to the reference. So X inverts at most
// the triangles `reference` already inverts. Those left are then untangled by umbrella
// relaxation of their corners, kept only while the count drops. Vertex order and F unchanged.
struct FoldRepairResult {
  th::MatX3d V;
  int rounds = 0;          // repair rounds that changed something
  int verticesPulled = 0;  // vertices with s < 1
  int newInversions = 0;   // before the repair: inverted in V, not in reference
  int remaining = 0;       // after: inverted in X, not in reference (0 unless maxRounds ran out)
  int untangleRounds = 0;  // relaxation rounds kept
  int inverted = 0;        // inverted triangles of the result
};
// What a repair round pulls back: the folds' corners and their 1-ring, faded over two more
// rings (Neighbourhood), or the folds' corners alone (Corners: a fold next to a held feature
// point then no longer pulls back the skin around it; a corner's pull that folds a neighbour
// makes that neighbour a corner of the next round).
enum class RepairReach { Neighbourhood, Corners };
// movable: #V flags, the vertices the repair may move (the skin; parts stay rigid).
FoldRepairResult repairFolds(const th::MatX3d& V, const th::MatX3d& reference,
                             const th::MatX3d& rest, const th::MatX3i& F,
                             const std::vector<bool>& movable, int maxRounds = 40,
                             RepairReach reach = RepairReach::Neighbourhood);

// The last stage of the refined fit, after repairFolds (issue 7: the fit→input max): five rounds
// of  projectToSurface (foldGuard below) → untangleFolds (fold_untangle.h) → repairFolds toward the
// previous round's result, so every round starts from a face that inverts no more triangles
// than V and a fold only undoes that round's step locally instead of reverting to the paper's
// fit. A round that would invert more than V is dropped and the loop stops. Vertex order and F
// unchanged; only `movable` vertices move (the skin; parts stay rigid).
struct TightenOptions {
  int rounds = 5;  // 0: off. 3 → 5: fit→input mean −0.01–0.02 %, feature points nearer
  ProjectOptions project = [] {
    ProjectOptions o;
    o.passes = 2;
    return o;
  }();
  int untangleSweeps = 50;
  // projectToSurface's guard (with rest). Off by default: the guard freezes whole ear rims that
  // the closest-point pull would fold (default_warp_1.6: max 2.76 % with it, 2.00 % without),
  // while untangleFolds + repairFolds toward the previous round undo only the folding vertices'
  // step (calibrate/README.md).
  bool foldGuard = false;
  // untangleFolds leaves the landmark vertices where the projection put them (on their
  // landmarks, when they are held firmly): a fold next to one is then undone by moving its
  // other corners, or by repairFolds toward the previous round.
  bool holdLandmarks = false;
  // How far the repair toward the previous round reaches (repairFolds). Corners keeps the rest
  // of a round's step where a fold sits next to a held feature point, whose corners the
  // untangling may not move (fit.h: the rounds after the slide).
  RepairReach repairReach = RepairReach::Neighbourhood;
};
struct TightenResult {
  int rounds = 0;         // rounds kept
  int untangleMoves = 0;  // summed over the rounds
  int repairPulled = 0;   // vertices repairFolds pulled back, summed
};
th::MatX3d tightenToSurface(const th::MatX3d& V, const th::MatX3i& F, const th::MatX3d& rest,
                            const std::vector<bool>& movable, const TriangleBvh& input,
                            const th::MatX3d& inputNormals,
                            const std::vector<LandmarkConstraint>& landmarks,
                            const TightenOptions& options = {}, TightenResult* result = nullptr);

// Parts that are not skin (eyeballs, teeth, tongue: every vertex with label ≠ 0, one part per
// label) keep their modelled shape: each part's rows of V are replaced by the similarity
// transform (rotation, uniform scale, translation; Umeyama 1991) that best maps the part's
// `rest` positions onto its current rows of V (the cage-deformed part), so it follows the cage
// as a whole and stays in its socket. Returns the number of parts moved.
int followCageRigidly(th::MatX3d& V, const th::MatX3d& rest, const std::vector<int>& label);

// Parts (label ≠ 0) that carry feature points (the pupils 3.5/3.6 on the eyeballs) are translated
// by the mean of their points' errors ℓ − V, so the points land on their landmarks while the part
// keeps its shape; a translation longer than a quarter of the part's bounding-box diagonal is
// not applied (a landmark that far off is not this part's). Returns the parts moved.
int placePartsOnLandmarks(th::MatX3d& V, const std::vector<int>& label,
                          const std::vector<LandmarkConstraint>& landmarks);

// Keeps the k largest weights of each row of a dense H (#V×#C), drops weights below `floor`,
// and renormalises each row to sum 1 (partition of unity). maxRowError (optional) receives the
// largest L1 mass removed from a row before renormalisation.
SparseWeights truncateWeights(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>&
        H,
    int k, double floor = 0.0, double* maxRowError = nullptr);

}  // namespace calibrate
