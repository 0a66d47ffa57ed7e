#pragma once
// Automatic landmarks (issue 19): the 56 feature points proposed on a head from its geometry
// alone, by laying the generic face onto it — frame (head_frame.h: similarity found by a
// rotation search and ICP), non-rigid ICP (nonrigid_icp.h), then the generic's own landmark
// vertices, carried along, projected onto the head. No texture, no learned weights, no
// parameter per head.
//
// Inputs: the head (V #V×3 in its own units and pose, F #F×3), the generic (its mesh and its 56
// landmarks, each with a vertex). The skin is the generic's largest connected component (the
// eyes, teeth and tongue follow it). Output positions lie on the head, in its frame; each point
// has a confidence in [0, 1] (1: the carried point lay on the head and stayed put while the fit
// loosened; it falls with the gap and with the drift).
//
// Refusal: when the best alignment covers too little of the generic's face, leaves too large a
// residual, or needs a rotation beyond `maxTiltDegrees`, or the non-rigid fit has to bend the
// face more than a face bends, `refusal` says why and no point is given ("no face found: …").
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "calibrate/head_frame.h"
#include "calibrate/landmarks.h"
#include "calibrate/nonrigid_icp.h"
#include "common/mesh.h"

namespace calibrate {

struct ProposalOptions {
  FrameOptions frame;
  NonrigidOptions nonrigid;
  // Refusal thresholds, all scale-free (fractions of the generic's head height).
  double minFaceOverlap = 0.36;    // after the rigid alignment (heads 0.44–0.61, others ≤ 0.29)
  double maxFrameResidual = 0.05;  // the alignment's truncated RMS
  double maxTiltDegrees = 45;      // the rotation found, from the expected frame
  double maxBend = 0.05;           // RMS of the face points' non-rigid moves (common part removed)
  double minFitOverlap =
      0.2;  // after the non-rigid fit, face vertices on the head (heads 0.30–0.58)
  // Stage 3 (landmark_rules.h): points found on the geometry replace the carried ones, and
  // the non-rigid fit is run again with them as anchors so that their neighbours follow.
  bool rules = true;
  // The lid rule (lid_rim.h) for eyes without an opening in the skin; off: those rings are
  // left to the fit (benches: the before/after of docs/landmarks.md).
  bool lidRule = true;
  bool anchoredFit = true;
  // Before that fit, the frame's rotation and translation are refitted to the anchors (each
  // eye ring counting as one point); the scale stays the ICP's unless !anchorFrameKeepsScale
  // (the anchors' scale was worse: docs/landmarks.md).
  bool anchorFrame = true;
  bool anchorFrameKeepsScale = true;
  // When that refitted frame turns more than this from the searched one, the fit, the rules and
  // the anchored fit run once more from it (LandmarkProposal::reframed).
  double maxFrameShiftDegrees = 8;
  // Where on the generic a point is carried from (generic units and frame, on or near its skin;
  // taken at its closest skin point, it follows that triangle through the fit): empty, or one
  // entry per landmark, nullopt keeping the landmark vertex. A face folder's `proposal` file
  // gives them (face.h): for points the Standardize Me marks define only by the seed generic's
  // proportions (cheeks, hairline, chin corners), where they sit on *this* generic.
  std::vector<std::optional<Eigen::Vector3d>> carriedFrom;
  // Called before each stage (its name, stages done, stages in all; the total grows from 4 to
  // 7 when the second pass runs) and once at the end with done == total; may be empty.
  std::function<void(const char* stage, int done, int total)> progress;
  // Benches only: skip the frame search and start the non-rigid fit from this similarity.
  std::optional<Similarity> knownFrame;
};

struct ProposedLandmark {
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // on the head, head units
  int vertex = -1;                                     // nearest corner of the face it lies on
  double confidence = 0;
  double gap = 0;    // carried point → head, fraction of the head height
  double drift = 0;  // its move over the last stiffness stage, same unit
  std::string rule;  // the geometric rule that placed it (landmark_rules.h); empty: the fit
};

struct LandmarkProposal {
  std::string refusal;                   // empty: found
  std::vector<ProposedLandmark> points;  // 56, canonical order (empty when refused)
  FrameResult frame;
  double headHeight = 0;  // estimated, head units (the generic's scaled by the alignment)
  double fitResidual = 0, fitOverlap = 0, bend = 0;  // the non-rigid fit, scale-free
  double frameSeconds = 0, fitSeconds = 0;
  bool reframed = false;  // the second pass ran (ProposalOptions::maxFrameShiftDegrees)
  // The generic's vertices after the last non-rigid fit (its frame, #V×3) and its skin
  // triangles: what the points were carried on (benches learn `carriedFrom` from them).
  th::MatX3d fitted;
  th::MatX3i skinFaces;
};

LandmarkProposal proposeLandmarks(const th::Mesh& head, const th::Mesh& generic,
                                  const Landmarks& genericLandmarks,
                                  const ProposalOptions& options = {});

}  // namespace calibrate
