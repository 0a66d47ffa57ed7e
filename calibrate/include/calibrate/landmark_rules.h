#pragma once
// Feature points found on the head's own geometry (issue 19, stage 3), near where the fitted
// generic carried them: the rules the shared heads' marks were made by (their `method`
// fields), applied to the surface instead of to a hand's pick. Each rule answers only where
// its feature is there to be seen; a point it cannot find is left to the fit.
//
//   eye ring (3.1–3.4, 3.7–3.12, 3.92–3.99): the eye-opening boundary loop nearest the carried
//     ring, of a ring's size: corners at its x-extremes, lid points on its upper/lower chain at
//     25/50/75 % of the corner-to-corner x span (by their rank in x in the generic's ring);
//     where the skin has no eye opening, the lids seen from the front (lid_rim.h): the rim of
//     the skin hidden behind them, as an aperture around a visible eyeball (MakeHuman) or as
//     the closure line of closed lids (Lee Perry-Smith), the pupil then on the line at mid-eye;
//   pupils (3.5, 3.6): the frontmost vertex of a small separate component (an eyeball) near
//     the carried pupil;
//   ears (10.1, 10.2 / 10.5, 10.6): the pinna's vertices (those whose ray toward the midline
//     meets the surface again within a fifth of the head height: the ear is a flap in front of
//     the skull), the largest connected flap, its highest up-facing / lowest down-facing vertex
//     within 15 % of the height of the carried point;
//   midline (9.3, 9.12): on the front profile cut at the carried midline, the pronasale (most
//     forward) and 53 % of the way from the nasion (deepest behind the pronasale–glabella
//     chord) to it. The lip and chin rules were worse than the fit and are not used.
//
// Frame: everything is done in the generic's frame (+Y up, face toward +Z, +X the subject's
// left) through `toHead`; positions come back in the head's frame, on its surface.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "calibrate/head_frame.h"
#include "common/mesh.h"

namespace calibrate {

struct RuleAnchor {
  int index = -1;                                      // into the canonical 56
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // head frame, a head vertex
  int vertex = -1;                                     // that vertex
  std::string rule;                                    // which rule placed it
  bool eyeRing = false;  // one of an eye ring's points (the anchored frame counts a ring once)
};

// head: the input mesh (its frame and units). carried: the 56 fitted points in the head's
// frame (canonical order, `names` alongside); genericRing: the generic's 56 points in its own
// frame (for the ring's order along x). height: the head height in head units (> 0).
// lidRule: where the skin has no eye opening, try the lids seen from the front (lid_rim.h).
std::vector<RuleAnchor> findRuleAnchors(const th::Mesh& head, const Similarity& toHead,
                                        const std::vector<Eigen::Vector3d>& carried,
                                        const std::vector<std::string>& names,
                                        const th::MatX3d& genericPoints, double height,
                                        bool lidRule = true);

}  // namespace calibrate
