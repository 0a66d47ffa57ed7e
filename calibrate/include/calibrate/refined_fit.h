#pragma once
// The refined fit (FitMethod::Refined) as named stages, in the order fitGeneric runs them on
// the paper's fit (Tóth & Kunkli §4.6–4.7, fit.h); why each stage is there and what it
// measured: docs/refined-fit.md.
//   cage      truncateWeights → refineCage → followCageRigidly  (weight_truncation.h,
//             cage_icp.h, rigid_parts.h)
//   project   projectToSurface on the skin, fold-guarded        (surface_projection.h)
//   repair    untangleFolds, then repairFolds toward the better of two references (below)
//   tighten   one tightening round                              (surface_tightening.h)
//   slide     slideToLandmarks, then rounds with the feature points held firmly
//             (landmark_slide.h)
//   sample    rounds with face samples, feature points held
//   neck      closeNeckCut: the cap's rim onto the input or its cut, the cap following
//             (neck_cut.h; with a cap mask only)
//   parts     placePartsOnLandmarks                              (rigid_parts.h)
// Every stage keeps the generic's vertex order and triangles; only the skin (the largest
// connected component) hugs the input, other parts move rigidly.
#include <vector>

#include "calibrate/fit.h"

namespace calibrate {

// What the stages share: which vertices are skin and the held feature points (generic
// vertex → input landmark, for every generic landmark with a vertex whose name the input
// has), the input's BVH and per-vertex normals.
struct RefinedFitInputs {
  RefinedFitInputs(const th::Mesh& generic, const Landmarks& genericLandmarks,
                   const th::Mesh& input, const Landmarks& inputLandmarks);
  std::vector<int> label;  // per generic vertex: its connected component, 0 the largest (skin)
  std::vector<bool> skin;  // label == 0
  std::vector<LandmarkConstraint> held;      // all held feature points
  std::vector<LandmarkConstraint> heldSkin;  // those on the skin (the rest move their part)
  TriangleBvh bvh;
  th::MatX3d inputNormals;
};

// Stage "cage": the cage ICP from the paper's input cage and face (out.inputCage, out.deformed:
// the paper's H·C' before its rescale) with H truncated to options.refineWeightsPerVertex, then
// the parts placed rigidly. Sets out.truncatedMass, refineIterations, inputCage.V (the refined
// cage) and rigidParts; returns the face.
th::MatX3d cageStage(const GenericBinding& binding, const th::Mesh& generic,
                     const RefinedFitInputs& in, const FitOptions& options, FitResult& out);

// Stage "repair": the projected face (#V×3) pulled back where it folds, toward one of two
// references, both folding nothing the paper's fit does not:
//   A. toward `cageFace` (the cage stage's face, nearer the input and the landmarks than the
//      paper's), first with the held skin feature points fixed, then without; what it still
//      folds goes toward `paper`, with those points fixed, else without;
//   B. toward `paper` (the paper's H·C').
// Fewer inverted triangles win, then the nearer largest landmark distance; B on a tie.
// towardCage false: B alone.
struct RepairChoice {
  FoldRepairResult repair;  // its V is the repaired face
  bool towardCage = false;  // A won
};
RepairChoice repairStage(const th::MatX3d& projected, const th::MatX3d& paper,
                         const th::MatX3d& cageFace, const th::Mesh& generic,
                         const RefinedFitInputs& in, bool towardCage);

// All stages, in order, on `out` (the paper's fit, its V rescaled): fills out's refined fields
// (FitResult, with each stage's wall seconds) and leaves the refined face in out.V and
// out.deformed. cavity, cap: #V masks or empty (fitGeneric).
void runRefinedFit(const GenericBinding& binding, const th::Mesh& generic,
                   const Landmarks& genericLandmarks, const th::Mesh& input,
                   const Landmarks& inputLandmarks, const FitOptions& options, FitResult& out,
                   const std::vector<bool>& cavity = {}, const std::vector<bool>& cap = {});

}  // namespace calibrate
