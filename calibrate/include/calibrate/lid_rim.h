#pragma once
// The eyelids seen from the front (issue 19, a rule of landmark_rules.h): for heads whose eyes
// have no opening in the skin, so that the eye-opening loop rule finds nothing.
//
// Seen from the front (along +Z of the generic's frame, and along +Z tilted 8° up, down, left
// and right: hidden means hidden along all five, so that the frame's few degrees of error and
// folds that hide a vertex from one exact direction do not count), the skin behind the lids is
// hidden: the pocket a closed lid folds into (Lee Perry-Smith), or the socket an eyeball sits in
// behind an aperture of a skin that has no hole (MakeHuman). The lid rim is the visible skin
// next to that hidden skin near the carried eye: its connected run (along the rim, or across one
// hidden vertex) that spans most in x. A rim vertex belongs to the upper or the lower lid by where
// its other visible neighbours lie (above: the upper lid), or, where an eyeball is seen, by the
// side of the corner-to-corner line it is clearly on.
//
// Two conventions (../shared/data/heads/README.md, "How the landmarks were made"):
//   aperture (an eyeball is seen through the rim): the ring is the "eyelid rim around the visible
//     eyeball (front view)": corners at the rim's x-extremes, lid points on the upper/lower rim
//     at their share of the corner-to-corner x span, each the frontmost vertex at that place of
//     the front view (a lid's margin rolls inward: several vertices share it);
//   closure line (no eyeball is seen: the lids are closed, the rim is the line where they meet):
//     corners at the line's ends, the upper points one vertex row above the line, the lower
//     points just below it (the nearest vertex more than a quarter of the local edge length
//     above / below the line in the front view), and the pupil on the line (its frontmost
//     vertex) at mid-eye.
//
// It refuses (found = false, why says what was missing) unless the rim is one eye's size
// (x span 0.5–1.8 of the carried ring's), near the carried ring (centroid within a tenth of the
// head height), lower than it is wide, both lids have a rim vertex within 15 % of the span of
// every x asked for, and, where an eyeball is seen, the lids rest on it (skin right at the rim
// is hidden behind the eyeball over at least half the ring's width: on the generic, whose
// eyeball is seen deep in a socket behind thick lids, the rule refuses). It also refuses when two
// of the points it would place fall on one vertex.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "calibrate/triangle_bvh.h"
#include "common/mesh.h"

namespace calibrate {

struct LidRimInput {
  const th::MatX3d* V = nullptr;            // the head in the generic's frame
  const th::MatX3i* F = nullptr;            // all its faces (skin and separate parts)
  const std::vector<int>* label = nullptr;  // connected component per vertex; 0 = the skin
  const TriangleBvh* bvh = nullptr;         // over V and F (the parts can hide skin)
  const std::vector<std::vector<int>>* skinNeighbours = nullptr;  // per vertex, skin edges
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();               // the carried ring's centroid
  double xLo = 0, xHi = 0;                                        // the carried ring's x extent
  double height = 1;                                              // head height, generic units
  std::vector<double> upperShares, lowerShares;                   // lid points asked for, in (0, 1)
};

struct LidRim {
  bool found = false;
  bool closed = false;               // no eyeball seen through the rim: the closure-line convention
  std::string why;                   // when not found
  int cornerLo = -1, cornerHi = -1;  // the rim's x-extremes (−x and +x)
  std::vector<int> upper, lower;     // one vertex per share asked for (−1: none)
  int pupil = -1;                    // closed only: the line's frontmost vertex at mid-eye
};

LidRim findLidRim(const LidRimInput& in);

}  // namespace calibrate
