#include "calibrate/cage_edit.h"

#include <algorithm>

#include "calibrate/triangle_bvh.h"
#include "calibrate/winding_number.h"

namespace calibrate {

bool landmarksFoldCage(const Cage& built) {
  return built.foldsRemaining > 0 || signedVolume(built.V, built.F) <= 0;
}

int pointsOutsideCage(const th::MatX3d& cageV, const th::MatX3i& cageF, const th::MatX3d& points) {
  const TriangleBvh bvh(cageV, cageF);
  const std::vector<char> inside = insideClosed(bvh, points);
  return static_cast<int>(std::count(inside.begin(), inside.end(), char{0}));
}

std::string cageEditProblem(const Cage& original, const th::MatX3d& edited,
                            const th::MatX3d& deformed, int outsideBefore) {
  if (signedVolume(edited, original.F) <= 0) return "the drag turns the cage inside out";
  const int facingBefore = countFacingTriangles(original.V, original.F, original.centroid);
  const int facing = countFacingTriangles(edited, original.F, original.centroid);
  if (facing > facingBefore)
    return "the drag folds the cage (" + std::to_string(facing - facingBefore) +
           " triangles turn to face the centre)";
  const int outside = pointsOutsideCage(edited, original.F, deformed);
  if (outside > outsideBefore)
    return "the drag pushes " + std::to_string(outside - outsideBefore) +
           " vertices of the generic outside its cage";
  return {};
}

}  // namespace calibrate
