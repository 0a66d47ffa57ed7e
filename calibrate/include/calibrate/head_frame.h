#pragma once
// The head's frame, found from its geometry alone (issue 19, stage 1): one similarity
// (rotation, uniform scale, translation) that lays the generic face's skin onto the head,
// whatever the head's units, position and pose within `maxTiltDegrees` of the generic's own
// frame (+Y up, face toward +Z, +X = the subject's left).
//
// Method: centroids and RMS radii of area-weighted samples give a first translation and scale;
// a grid of rotations around the expected frame (3 × 3 × 3 Euler angles) seeds one trimmed,
// symmetric (generic→head and head→generic) similarity ICP each, on few samples; the best few
// are refined on more samples, and the one with the lowest truncated residual wins. The face
// region's overlap (share of the generic's face samples that lie on the head, normals agreeing)
// and the residual are reported so that a caller can refuse what is not a head.
//
// Units: the head's V in its own model units; the generic's in its own. Residuals are
// fractions of the generic's head height (top of head to 2.1), so they are scale-free.
#include <Eigen/Core>
#include <unordered_set>

#include "calibrate/surface_samples.h"
#include "calibrate/triangle_bvh.h"

namespace calibrate {

// y = scale·R·x + t, from the generic's frame into the head's.
struct Similarity {
  double scale = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return scale * (R * x) + t; }
  Eigen::Vector3d inverse(const Eigen::Vector3d& y) const {
    return R.transpose() * (y - t) / scale;
  }
};

// Least-squares similarity taking src rows onto dst rows (Umeyama 1991); at least three
// non-collinear pairs, else the identity with the centroids aligned.
Similarity fitSimilarity(const th::MatX3d& src, const th::MatX3d& dst);

// The surface aligned to: its tree, the sign that turns its face normals outward (a mesh wound
// inside out is still used) and its open edges (the neck cut, eye and mouth holes), where a
// closest point says nothing about correspondence. Keeps references to V and F (they must
// outlive it), as TriangleBvh does.
class AlignTarget {
 public:
  AlignTarget(const th::MatX3d& V, const th::MatX3i& F);
  const TriangleBvh& bvh() const { return m_bvh; }
  double normalSign() const { return m_sign; }
  Eigen::Vector3d normal(int face) const;  // outward unit normal
  // The closest point lies on an open edge or at a vertex of one.
  bool onBoundary(const SurfacePoint& p) const;

 private:
  TriangleBvh m_bvh;
  double m_sign = 1;
  std::unordered_set<unsigned long long> m_openEdges;
  std::vector<char> m_openVertex;
};

struct FrameOptions {
  double maxTiltDegrees = 35;  // the rotation grid spans ±2/3 of it; ICP covers the rest
  int coarseSamples = 300, fineSamples = 1500;
  int coarseIterations = 6, fineIterations = 20;
  int faceIterations = 0;    // last: the face region alone (its pairs, both ways); 0: off
  int faceWeight = 3;        // generic→head pairs in the face region count this many times
  int refined = 2;           // coarse candidates refined on the fine samples
  double truncation = 0.05;  // residuals capped at this fraction of the head height
  double onSurface = 0.02;   // a face sample "lies on the head" within this fraction
};

// What the generic contributes: its skin, its head height and where its face is.
struct GenericShape {
  const AlignTarget* skin = nullptr;  // the generic's skin faces
  double height = 1;                  // top of head to 2.1, generic units
  Eigen::Vector3d faceCentre = Eigen::Vector3d::Zero();
  double faceRadius = 1;  // generic samples within this of faceCentre form the face region
};

struct FrameResult {
  Similarity toHead;       // generic frame → head frame
  double residual = 1;     // truncated RMS (both directions), fraction of the head height
  double faceOverlap = 0;  // share of the generic's face samples on the head
  double tiltDegrees = 0;  // rotation angle of R (from the expected frame)
  int candidates = 0;      // rotations tried
};

FrameResult estimateHeadFrame(const AlignTarget& head, const GenericShape& generic,
                              const FrameOptions& options = {});

}  // namespace calibrate
