#pragma once
// Fitting the generic face to an input head (Tóth & Kunkli §4.6–4.7):
//   bind   — once per generic: its cage (CageTarget::EncloseModel) and the harmonic
//            coordinates H of its vertices w.r.t. that cage, cached on disk (binding_cache.h);
//   deform — per input: the input's cage with the same topology and vertex order
//            (CageTarget::OnSurface), p' = H·C' (one dense product), then the paper's
//            bounding-box rescale of the result onto the input's bounding box.
// Vertex order, faces and UVs of the generic are kept; only positions change.
#include <filesystem>
#include <string>
#include <vector>

#include "calibrate/binding_cache.h"
#include "calibrate/cage.h"
#include "calibrate/cage_icp.h"
#include "calibrate/fold_repair.h"
#include "calibrate/fold_untangle.h"
#include "calibrate/harmonic.h"
#include "calibrate/landmark_slide.h"
#include "calibrate/landmarks.h"
#include "calibrate/neck_cut.h"
#include "calibrate/part_seating.h"
#include "calibrate/rigid_parts.h"
#include "calibrate/surface_projection.h"
#include "calibrate/surface_tightening.h"
#include "common/mesh.h"

namespace calibrate {

enum class Rescale {
  PerAxis,  // map the deformed bounding box onto the input's, axis by axis (the paper)
  Uniform,  // one scale (the mean of the three), centres aligned
  None,
};

enum class FitMethod {
  Paper,  // the paper: input cage by ray-cast distance reduction, p' = H·C', bounding-box rescale
  Refined,  // the paper's cage, then optimised so the face hugs the input (refined_fit.h)
};

struct FitOptions {
  // The library default stays the paper (callers that need the paper's exact result, e.g. the
  // editor's cage preview, rely on it); `talkinghead fit` defaults to Refined, which on every
  // shared head is closer to the input both ways, nearer the landmarks and folds no more
  // triangles than Paper (tests/bench/bench_fit_heads).
  FitMethod method = FitMethod::Paper;
  RefineOptions refine;
  // Refined: H truncated to this many weights per vertex (renormalised) for the optimisation
  // and for the refined face itself; the truncation's row mass is reported.
  int refineWeightsPerVertex = 32;
  bool projectToSurface =
      true;  // refined: the last, small surface projection (surface_projection.h)
  ProjectOptions project;
  // refined: pull the face back toward a reference (the refined cage's face, else the
  // paper's H·C') wherever it folds a triangle the paper's fit does not (repairFolds), so
  // refined never inverts more triangles than paper.
  bool repairFolds = true;
  // refined: also try repairFolds toward the refined cage's face (followCageRigidly applied;
  // its own few folds then toward the paper's) and keep it when it has no more inversions and
  // is nearer the landmarks than the repair toward the paper's fit.
  bool repairTowardCage = true;
  // refined: untangle the projection's inverted slivers locally (fold_untangle.h) before
  // repairFolds, which would otherwise pull their whole neighbourhood back.
  bool untangleFolds = true;
  // refined: project → untangle → repair rounds, each toward the previous fold-free result
  // (surface_tightening.h); rounds = 0 turns it off. One round before the landmark
  // slide, then three held (slideTighten) and four sampled rounds (sampleTighten) after it
  // (docs/refined-fit.md).
  TightenOptions tighten = [] {
    TightenOptions o;
    o.rounds = 1;
    return o;
  }();
  // refined, last: slide the skin along the input so the feature points land exactly on their
  // landmarks, shares reduced only where that would fold (landmark_slide.h); eyeballs and other
  // parts carrying a feature point are translated onto it.
  bool slideToLandmarks = true;
  SlideOptions slide;
  // refined, very last: inner parts that cross the fitted skin (eyeballs through lids, teeth
  // through lips) moved back, or shrunk, until they clear it (part_seating.h).
  bool seatParts = true;
  SeatOptions seat;
  // face::fitFace / edit, after seatParts: the parts also kept clear in the rig's seating poses
  // (face::seatPartsForAnimation). Off by default: the generic's own lids and jaw push its
  // parts through the skin, so the search retreats them far (the default face fitted to a warp
  // of itself: eyeballs 0.54, lower teeth 2 units back; docs/fitted-face.md).
  bool seatForAnimation = false;
  // refined, after the slide: three tightening rounds with the feature points held firmly
  // (landmark weight 1000 against 1 per data vertex), which bring the skin the slide's faded
  // re-projection left off back onto the input (rounds = 0: off). Their untangling may still
  // move a feature point a little where it folds; the sampled rounds below may not. From here
  // on a fold's repair pulls back its own corners only (RepairReach::Corners): the wider
  // repair undid every round's step over a whole ear lobe for a fold at a held feature point.
  TightenOptions slideTighten = [] {
    TightenOptions o;
    o.rounds = 3;
    o.project.landmarkWeight = 1000;
    o.repairReach = RepairReach::Corners;
    return o;
  }();
  // refined, last: tightening rounds whose data term also samples every skin face's centroid
  // (ProjectOptions::faceSampleWeight), which pulls triangle interiors onto curved and creased
  // skin where vertex-only rounds leave chords (the fit→input max), with the feature points
  // held: not moved by the untangling, so the rounds keep every landmark where the slide and
  // the rounds before put it (rounds = 0: off). Four rounds at weight 12 (docs/refined-fit.md,
  // "Face samples", "Corner-only repair").
  TightenOptions sampleTighten = [] {
    TightenOptions o;
    o.rounds = 4;
    o.project.landmarkWeight = 1000;
    o.project.faceSampleWeight = 12;
    o.holdLandmarks = true;
    o.repairReach = RepairReach::Corners;
    return o;
  }();
  // refined, after the tightening rounds, with a cap mask (face_parts.h: the neck cap): the
  // cap's rim moved onto the input (along its neck) or onto its cut (past it), the cap
  // following harmonically (neck_cut.h; docs/fitted-face.md "The neck").
  bool closeNeck = true;
  NeckOptions neck;
  CageOptions cage;
  HarmonicOptions harmonic;
  Rescale rescale = Rescale::PerAxis;
  // Offset the input cage from its surface by the generic's cage offset scaled by the ratio of
  // head heights (top of head to 2.1), so both cages sit alike around their heads. Off = the
  // paper (the input cage on the input surface).
  bool matchOffset = true;
};

struct BindReport {
  bool fromCache = false;
  std::string cacheNote;     // why the cache was (not) used
  std::string cacheWarning;  // non-empty: the cache could not be written (the fit goes on)
  HarmonicStats harmonic;
  double cageSeconds = 0, harmonicSeconds = 0;
};

// cacheFile empty: no cache. Progress goes to `progress` during the harmonic solve. A failure to
// write the cache is reported in cacheWarning, not thrown. (The cache stores H in float32: a
// loaded H is the fresh one rounded; face::bindGenericFace rounds a fresh one the same way.)
// A generic whose cage cannot be built or discretised throws th::InputError naming genericName.
GenericBinding bindGeneric(const th::Mesh& generic, const Landmarks& landmarks,
                           const CageTopology& topology, const FitOptions& options,
                           const std::filesystem::path& cacheFile, BindReport* report = nullptr,
                           const ProgressFn& progress = {},
                           const std::string& genericName = "generic");

struct FitResult {
  th::MatX3d V;         // #generic V × 3: the fitted positions
  th::MatX3d deformed;  // before the rescale
  Cage inputCage;
  Eigen::Vector3d rescaleFactor = Eigen::Vector3d::Ones();
  double cageSeconds = 0, deformSeconds = 0;
  // Refined only: the paper's result for comparison, the optimiser's record and the largest
  // weight mass a truncated row of H lost (before renormalisation).
  th::MatX3d paperV;
  std::vector<RefineIteration> refineIterations;
  double truncatedMass = 0;
  FoldRepairResult foldRepair;      // its V left empty
  bool repairedTowardCage = false;  // the fold repair kept toward the refined cage's face
  int rigidParts = 0;               // parts that are not skin, moved by one similarity each
  UntangleResult untangle;          // after the projection, before repairFolds
  TightenResult tighten;
  TightenResult slideTighten;
  TightenResult sampleTighten;
  SlideResult slide;            // its V left empty
  int partsPlaced = 0;          // parts translated onto their feature point
  NeckResult neck;              // refined with closeNeck and a cap
  std::vector<PartSeat> seats;  // refined with seatParts: one per inner part
  // face::fitFace, refined with seatParts on a face with parts: the parts kept clear in the
  // poses of face::seatingPoses (calibrate::seatForPoses), one per inner part.
  std::vector<PartSeat> poseSeats;
  double refineSeconds = 0;
  // Refined only: wall seconds of each stage, in the order they ran (report.json's
  // refine.stage_seconds), so a slow head shows where its time went.
  std::vector<std::pair<std::string, double>> refineStages;
};

// cavity (#V of the generic, or empty): skin vertices no viewer sees (socket, mouth-bag and
// nostril walls; face_parts.h), which seating inner parts may move (part_seating.h).
// cap (#V or empty): the skin closing the generic's neck (face_parts.h region kind "cap"),
// which the refine's neck stage makes close the input's cut (neck_cut.h).
FitResult fitGeneric(const GenericBinding& binding, const th::Mesh& generic,
                     const Landmarks& genericLandmarks, const th::Mesh& input,
                     const Landmarks& inputLandmarks, const CageTopology& topology,
                     const FitOptions& options, const std::string& inputName = "input",
                     const std::vector<bool>& cavity = {}, const std::vector<bool>& cap = {});

// Top of the head (bounding-box y max) to the chin point 2.1, in model units.
double headHeight(const th::MatX3d& V, const Landmarks& landmarks);

}  // namespace calibrate
