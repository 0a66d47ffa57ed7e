#pragma once
// Non-rigid ICP of the generic face onto a head (issue 19, stage 2), after head_frame.h has
// found the similarity between them: a deformation graph of `nodes` translations spread over the
// generic's skin (farthest-point samples), each generic vertex moved by its nearest nodes'
// translations (Sumner et al.'s weights), solved as a small linear least-squares problem per
// iteration: point-to-plane (plus a little point-to-point) pairs both ways — skin vertices to
// their closest head points, head samples to their closest points on the deformed skin — with
// pairs on open edges, with opposing normals or far beyond the median dropped, against a
// smoothness term on neighbouring nodes' differences whose weight falls stage by stage
// (stiff first, so the fit is global before it is local).
//
// Works in the generic's frame and units (the head is seen through toHead⁻¹); V is #V×3 (every
// generic vertex, eyes and teeth included, follows its nearest skin nodes), skinF #F×3 the
// skin's faces (indices into V).
#include <Eigen/Core>
#include <vector>

#include "calibrate/head_frame.h"

namespace calibrate {

struct NonrigidOptions {
  int nodes = 220;
  int vertexNodes = 4;                                // nodes moving each vertex
  int graphNeighbours = 8;                            // smoothness edges per node
  std::vector<double> stiffness = {20, 5, 1.5, 0.5};  // per stage, relative to the data weight
  int iterationsPerStage = 4;
  double pointToPoint = 0.1;  // weight of the point-to-point part of each pair
  // head→generic pairs, relative to generic→head (by count). Off: on the shared heads they
  // dragged the whole face toward the head's extra neck and scalp (median error 1.9 → 10.9 %
  // from the true points' alignment on makehuman_base, docs/landmarks.md).
  double backwardWeight = 0;
  int forwardSamples = 6000;  // skin vertices used as data points (evenly strided)
  int backwardSamples = 4000;
  double normalAgreement = 0.5;  // cosine below which a pair is dropped
  double outlierFactor = 4;      // pairs beyond this × the median distance are dropped
  // Anchors (found on the head's geometry, landmark_rules.h) as soft point-to-point
  // constraints: all of them together weigh this share of the data pairs.
  double anchorWeight = 0.5;
};

// A generic vertex that should reach `target` (generic frame).
struct NonrigidAnchor {
  int vertex = -1;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

struct NonrigidResult {
  th::MatX3d V;          // #V×3 deformed, generic frame
  th::MatX3d Vprevious;  // the same at the end of the stage before the last (stability)
  double residual = 0;   // median generic→head pair distance at the end, generic units
  int iterations = 0;
};

NonrigidResult fitNonrigid(const th::MatX3d& V, const th::MatX3i& skinF, const AlignTarget& head,
                           const Similarity& toHead, const NonrigidOptions& options = {},
                           const std::vector<NonrigidAnchor>& anchors = {});

}  // namespace calibrate
