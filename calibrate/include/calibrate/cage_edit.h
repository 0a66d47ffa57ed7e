#pragma once
// Validity of a hand-edited cage (`talkinghead edit`'s landmark placements and cage drags): pure
// checks on the cage before and after the edit and on the generic deformed by it. The edited
// cage keeps the original's triangles (#F×3) and vertex count.
#include <string>

#include "calibrate/cage.h"
#include "common/mesh.h"

namespace calibrate {

// True when a cage built from hand-placed landmarks (buildCage) cannot stand in for the input's
// cage: folds remain that the build could not repair, or it is inside out (signed volume ≤ 0).
// A few base triangles facing the centroid are fine: the build's radius smoothing repairs them.
bool landmarksFoldCage(const Cage& built);

// How many of `points` (#P×3) lie outside the closed cage (winding number, winding_number.h).
int pointsOutsideCage(const th::MatX3d& cageV, const th::MatX3i& cageF, const th::MatX3d& points);

// Why `edited` (the original cage's vertices moved, #V×3) may not replace `original`, or "" when
// it may: it must not turn inside out (signed volume ≤ 0), must not have more triangles facing
// the original's centroid than the original has (a fold), and `deformed` (the generic under the
// edited cage) must not have more points outside it than `outsideBefore` (the count under the
// original).
std::string cageEditProblem(const Cage& original, const th::MatX3d& edited,
                            const th::MatX3d& deformed, int outsideBefore);

}  // namespace calibrate
