#include "calibrate/refined_fit.h"

#include <algorithm>
#include <chrono>
#include <initializer_list>
#include <limits>
#include <utility>

#include "common/stopwatch.h"

namespace calibrate {
namespace {

std::vector<LandmarkConstraint> heldPoints(const Landmarks& genericLandmarks,
                                           const Landmarks& inputLandmarks) {
  std::vector<LandmarkConstraint> held;
  for (const Landmark& g : genericLandmarks.points) {
    const Landmark* target = inputLandmarks.find(g.name);
    if (g.vertex >= 0 && target) held.push_back({g.vertex, target->position});
  }
  return held;
}

}  // namespace

RefinedFitInputs::RefinedFitInputs(const th::Mesh& generic, const Landmarks& genericLandmarks,
                                   const th::Mesh& input, const Landmarks& inputLandmarks)
    : label(th::connectedComponents(generic.vertexCount(), generic.F)),
      held(heldPoints(genericLandmarks, inputLandmarks)),
      bvh(input.V, input.F),
      inputNormals(th::vertexNormals(input.V, input.F)) {
  skin.resize(label.size());
  for (size_t i = 0; i < label.size(); ++i) skin[i] = label[i] == 0;
  for (const LandmarkConstraint& l : held)
    if (skin[static_cast<size_t>(l.vertex)]) heldSkin.push_back(l);
}

th::MatX3d cageStage(const GenericBinding& binding, const th::Mesh& generic,
                     const RefinedFitInputs& in, const FitOptions& options, FitResult& out) {
  const SparseWeights Hs =
      truncateWeights(binding.H, options.refineWeightsPerVertex, 0.0, &out.truncatedMass);
  RefineResult refined = refineCage(out.deformed, Hs, out.inputCage.V, out.inputCage.F, generic.F,
                                    in.skin, in.bvh, in.inputNormals, in.held, options.refine);
  out.refineIterations = refined.iterations;
  out.inputCage.V = refined.cage;
  out.rigidParts = followCageRigidly(refined.V, generic.V, in.label);
  return std::move(refined.V);
}

RepairChoice repairStage(const th::MatX3d& projected, const th::MatX3d& paper,
                         const th::MatX3d& cageFace, const th::Mesh& generic,
                         const RefinedFitInputs& in, bool towardCage) {
  const std::vector<bool>& movable = in.skin;
  const auto landmarkMax = [&](const th::MatX3d& X) {
    double worst = 0;
    for (const LandmarkConstraint& l : in.held)
      worst = std::max(worst, (X.row(l.vertex).transpose() - l.target).norm());
    return worst;
  };
  const auto towardPaper = [&](const th::MatX3d& X, const std::vector<bool>& mask) {
    return repairFolds(X, paper, generic.V, generic.F, mask);
  };
  RepairChoice best;
  best.repair = towardPaper(projected, movable);
  if (!towardCage) return best;
  std::vector<bool> aroundLandmarks = movable;
  for (const LandmarkConstraint& l : in.heldSkin)
    aroundLandmarks[static_cast<size_t>(l.vertex)] = false;
  const std::initializer_list<const std::vector<bool>*> masks = {&aroundLandmarks, &movable};
  for (const std::vector<bool>* first : masks) {
    FoldRepairResult a = repairFolds(projected, cageFace, generic.V, generic.F, *first);
    for (const std::vector<bool>* mask : masks) {
      if (a.inverted == 0) break;
      FoldRepairResult next = towardPaper(a.V, *mask);
      if (next.inverted >= a.inverted && mask == &aroundLandmarks) continue;
      next.newInversions = a.newInversions;
      next.verticesPulled += a.verticesPulled;
      next.rounds += a.rounds;
      next.untangleRounds += a.untangleRounds;
      a = std::move(next);
    }
    if (a.inverted < best.repair.inverted ||
        (a.inverted == best.repair.inverted && landmarkMax(a.V) < landmarkMax(best.repair.V))) {
      best.repair = std::move(a);
      best.towardCage = true;
    }
  }
  return best;
}

void runRefinedFit(const GenericBinding& binding, const th::Mesh& generic,
                   const Landmarks& genericLandmarks, const th::Mesh& input,
                   const Landmarks& inputLandmarks, const FitOptions& options, FitResult& out,
                   const std::vector<bool>& cavity, const std::vector<bool>& cap) {
  using th::Clock;
  const Clock::time_point t0 = Clock::now();
  out.paperV = out.V;
  const RefinedFitInputs in(generic, genericLandmarks, input, inputLandmarks);
  Clock::time_point lap = t0;
  const auto stage = [&](const char* name) {
    const Clock::time_point now = Clock::now();
    out.refineStages.emplace_back(name, std::chrono::duration<double>(now - lap).count());
    lap = now;
  };
  out.V = cageStage(binding, generic, in, options, out);
  const th::MatX3d cageV = out.V;
  stage("cage");
  // Landmarks on parts (the pupils on eyeballs) moved their part through the cage; the
  // projection moves skin only.
  if (options.projectToSurface)
    out.V = projectToSurface(out.V, generic.F, in.skin, in.bvh, in.inputNormals, in.heldSkin,
                             options.project, &generic.V);
  stage("project");
  if (options.untangleFolds)
    out.untangle = untangleFolds(out.V, generic.V, out.deformed, generic.F, in.skin);
  if (options.repairFolds) {
    RepairChoice choice =
        repairStage(out.V, out.deformed, cageV, generic, in, options.repairTowardCage);
    out.foldRepair = std::move(choice.repair);
    out.repairedTowardCage = choice.towardCage;
    out.V = out.foldRepair.V;
    out.foldRepair.V.resize(0, 3);
  }
  stage("repair");
  // Tightening rounds on the skin (surface_tightening.h); rounds = 0: none.
  const auto tighten = [&](const TightenOptions& o, TightenResult* result, const char* name) {
    if (o.rounds > 0)
      out.V = tightenToSurface(out.V, generic.F, generic.V, in.skin, in.bvh, in.inputNormals,
                               in.heldSkin, o, result);
    stage(name);
  };
  tighten(options.tighten, &out.tighten, "tighten");
  if (options.slideToLandmarks) {
    out.slide =
        slideToLandmarks(out.V, generic.F, generic.V, in.skin, in.heldSkin, in.bvh, options.slide);
    out.V = out.slide.V;
    out.slide.V.resize(0, 3);
    stage("slide");
    // The slide leaves the skin where its faded re-projection could put it: tighten it
    // again, the feature points now held firmly on their landmarks.
    tighten(options.slideTighten, &out.slideTighten, "slide_tighten");
  }
  tighten(options.sampleTighten, &out.sampleTighten, "sample_tighten");
  if (options.closeNeck && !cap.empty()) {
    // The input's cut: its lowest open loop below the chin (neck_cut.h).
    const Landmark* chin = inputLandmarks.find("2.1");
    const NeckCut cut = findNeckCut(
        input.V, input.F, chin ? chin->position.y() : std::numeric_limits<double>::infinity());
    std::vector<bool> fixed(static_cast<size_t>(out.V.rows()), false);
    for (const LandmarkConstraint& l : in.held) fixed[static_cast<size_t>(l.vertex)] = true;
    out.neck = closeNeckCut(out.V, generic.F, generic.V, cap, fixed, in.bvh, cut, options.neck);
    stage("neck");
  }
  if (options.slideToLandmarks) out.partsPlaced = placePartsOnLandmarks(out.V, in.label, in.held);
  if (options.seatParts) {
    out.seats =
        seatInnerParts(out.V, generic.F, generic.V, in.label, faceForward(inputLandmarks), cavity,
                       eyeAnchors(genericLandmarks, inputLandmarks, in.label), options.seat);
    stage("seat");
  }
  out.deformed = out.V;
  out.rescaleFactor = Eigen::Vector3d::Ones();
  out.refineSeconds = th::secondsSince(t0);
}

}  // namespace calibrate
