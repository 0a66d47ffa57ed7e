#pragma once
// Tightening rounds of the refined fit: each round is projectToSurface (surface_projection.h)
// → untangleFolds (fold_untangle.h) → repairFolds (fold_repair.h) toward the previous round's
// result, so every round starts from a face that inverts no more triangles than V and a fold
// only undoes that round's step locally instead of reverting to the paper's fit. A round that
// would invert more triangles than V is dropped and the loop stops. Vertex order and F
// unchanged; only `movable` vertices move (the skin; parts stay rigid).
#include <vector>

#include "calibrate/fold_repair.h"
#include "calibrate/landmark_constraint.h"
#include "calibrate/surface_projection.h"
#include "calibrate/triangle_bvh.h"
#include "common/mesh.h"

namespace calibrate {

struct TightenOptions {
  int rounds = 5;  // 0: off
  ProjectOptions project = [] {
    ProjectOptions o;
    o.passes = 2;
    return o;
  }();
  int untangleSweeps = 50;
  // projectToSurface's guard (with rest). Off by default: the guard freezes whole ear rims
  // that the closest-point pull would fold, while untangleFolds + repairFolds toward the
  // previous round undo only the folding vertices' step (docs/refined-fit.md).
  bool foldGuard = false;
  // untangleFolds leaves the landmark vertices where the projection put them (on their
  // landmarks, when they are held firmly): a fold next to one is then undone by moving its
  // other corners, or by repairFolds toward the previous round.
  bool holdLandmarks = false;
  // How far the repair toward the previous round reaches (repairFolds). Corners keeps the rest
  // of a round's step where a fold sits next to a held feature point, whose corners the
  // untangling may not move.
  RepairReach repairReach = RepairReach::Neighbourhood;
};

struct TightenResult {
  int rounds = 0;         // rounds kept
  int untangleMoves = 0;  // summed over the rounds
  int repairPulled = 0;   // vertices repairFolds pulled back, summed
};

// V, rest: #V×3 over triangles F; movable: #V flags; landmarks index rows of V.
th::MatX3d tightenToSurface(const th::MatX3d& V, const th::MatX3i& F, const th::MatX3d& rest,
                            const std::vector<bool>& movable, const TriangleBvh& input,
                            const th::MatX3d& inputNormals,
                            const std::vector<LandmarkConstraint>& landmarks,
                            const TightenOptions& options = {}, TightenResult* result = nullptr);

}  // namespace calibrate
