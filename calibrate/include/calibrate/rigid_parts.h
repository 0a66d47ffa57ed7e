#pragma once
// Parts of the generic that are not skin (eyeballs, teeth, tongue: every vertex with label ≠ 0,
// one part per label, e.g. th::connectedComponents) move rigidly in the refined fit.
#include <vector>

#include "calibrate/landmark_constraint.h"
#include "common/mesh.h"

namespace calibrate {

// Each part's rows of V (#V×3) are replaced by the similarity transform (rotation, uniform
// scale, translation; Umeyama 1991) that best maps the part's `rest` positions onto its current
// rows of V (the cage-deformed part), so it follows the cage as a whole and keeps its modelled
// shape. Parts of fewer than three vertices are left as they are. label: #V. Returns the number
// of parts moved.
int followCageRigidly(th::MatX3d& V, const th::MatX3d& rest, const std::vector<int>& label);

// Parts that carry feature points (the pupils 3.5/3.6 on the eyeballs) are translated by the
// mean of their points' errors ℓ − V, so the points land on their landmarks while the part
// keeps its shape; a translation longer than a quarter of the part's bounding-box diagonal is
// not applied (a landmark that far off is not this part's). Returns the parts moved.
int placePartsOnLandmarks(th::MatX3d& V, const std::vector<int>& label,
                          const std::vector<LandmarkConstraint>& landmarks);

}  // namespace calibrate
