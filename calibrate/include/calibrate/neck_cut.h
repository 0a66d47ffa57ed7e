#pragma once
// The neck cut (issue 16, deliverable 4): where the input's neck ends, and the refine's stage
// that makes the fitted neck meet it.
//
// A scan or a modelled head ends at an open boundary loop below the chin (the input's *cut*);
// the generic's skin is closed there by a cap (face_parts.h region kind "cap"). Its *rim* is
// the outer-skin vertices that share a triangle with a cap vertex. The refine projects the cap
// with the rest of the skin (its pull is what brings a generic neck that reaches past the
// input's cut up to it), and leaves the rim inside the input's neck in places (ict_identity_s7:
// 1.7–3.05 % of the head height at the back, the outer skin's largest fit→input sample; likely
// the cap's vertices landing on the input's neck wall and the fold handling holding the rim back,
// not traced stage by stage; docs/fitted-face.md "The neck").
//
// closeNeckCut, after the refine's tightening rounds, moves each rim vertex farther than a
// tolerance from the input onto it:
//   along the input's neck (above the cut's best-fit plane): onto the input at its own height,
//     along the ray from the cut's axis through the vertex (the closest point would slide it up
//     a sloping nape onto the ring above and fold the strip between);
//   past the input's cut (below that plane): clamped to the cut, its closest point on the loop;
// and the cap follows the rim harmonically (a uniform-Laplacian fill of the rim's displacement
// over the cap, the rim fixed, then the slivers that flips untangled by moving cap vertices).
// Only the rim and the cap move: the outer skin above the rim is left where the tightening put
// it. A rim move that inverts a triangle is reduced (halved, then undone): the stage never
// inverts a triangle that was not inverted before.
#include <Eigen/Core>
#include <vector>

#include "calibrate/triangle_bvh.h"
#include "common/mesh.h"

namespace calibrate {

// The input's neck cut: the open boundary loop whose centroid is lowest along +y (the axis
// headHeight measures), among the loops whose centroid lies below `belowY` (the chin 2.1's y;
// +∞: any loop), and the plane fitted to it (least squares, normal towards +y). Empty when the
// input has no such loop (a closed head).
struct NeckCut {
  std::vector<Eigen::Vector3d> loop;  // the loop's points in order (closed: last joins first)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // unit, pointing up into the head
  bool empty() const { return loop.size() < 3; }
  // Signed distance to the cut's plane: > 0 above (along the input's neck), < 0 past the cut.
  double height(const Eigen::Vector3d& p) const { return normal.dot(p - centre); }
  // The closest point on the loop (a closed polyline).
  Eigen::Vector3d closestOnLoop(const Eigen::Vector3d& p) const;
};
NeckCut findNeckCut(const th::MatX3d& V, const th::MatX3i& F, double belowY);

// The cap's rim: vertices not in `cap` that share a triangle of F with a cap vertex, ascending.
// cap: #V flags (empty: no cap, no rim).
std::vector<int> capRim(const th::MatX3i& F, const std::vector<bool>& cap);

struct NeckOptions {
  // Rim vertices at most this far from the input stay (absolute; 0 → 0.25 % of the input's
  // bounding-box diagonal): where the rim already meets the input (a generic neck the cap's
  // pull brought up to the cut) moving it onto a coarse cut loop only folds the strip above.
  double tolerance = 0;
  int undoRounds = 6;  // rounds halving the moves of rim vertices at new folds, then undone
};

struct NeckResult {
  int rimVertices = 0;
  int capVertices = 0;
  int projected = 0;   // rim vertices moved to their closest input point (along the neck)
  int clamped = 0;     // rim vertices past the cut moved onto its loop
  int pulledBack = 0;  // rim vertices whose move was reduced (or undone) for a fold
  double rimMaxBefore = 0, rimMaxAfter = 0;  // largest distance of a moved rim vertex to its target
  double seconds = 0;
};

// V (#V×3, moved in place): the fitted face; F, rest (#V×3): the generic's triangles and rest
// pose (fold_repair.h: invertedTriangles); cap: #V flags; fixed: #V flags or empty, rim vertices
// that must not move (held feature points); input: the input's BVH. Nothing moves when the cut
// or the cap is empty. Never inverts a triangle that V did not already invert.
NeckResult closeNeckCut(th::MatX3d& V, const th::MatX3i& F, const th::MatX3d& rest,
                        const std::vector<bool>& cap, const std::vector<bool>& fixed,
                        const TriangleBvh& input, const NeckCut& cut,
                        const NeckOptions& options = {});

// How a fitted neck meets the input's cut (report.json quality.neck), model units.
struct NeckMeasure {
  bool measured = false;  // a cap and a cut: the rest is set
  int rimVertices = 0;
  double rimToInputMax = 0, rimToInputMean = 0;  // rim vertex → closest input point
  double rimToCutMax = 0, rimToCutMean = 0;      // rim vertex → the cut's loop
  double rimAboveCutMax = 0;  // the rim's highest vertex above the cut's plane (≥ 0 ⇒ along it)
  double capBelowCutMax = 0;  // the cap's lowest vertex below the cut's plane (0: none below)
};
NeckMeasure measureNeck(const th::MatX3d& V, const th::MatX3i& F, const std::vector<bool>& cap,
                        const TriangleBvh& input, const NeckCut& cut);

}  // namespace calibrate
