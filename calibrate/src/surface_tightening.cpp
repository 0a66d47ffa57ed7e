#include "calibrate/surface_tightening.h"

#include <algorithm>
#include <utility>

#include "calibrate/fold_repair.h"
#include "calibrate/fold_untangle.h"

namespace calibrate {

th::MatX3d tightenToSurface(const th::MatX3d& V, const th::MatX3i& F, const th::MatX3d& rest,
                            const std::vector<bool>& movable, const TriangleBvh& input,
                            const th::MatX3d& inputNormals,
                            const std::vector<LandmarkConstraint>& landmarks,
                            const TightenOptions& options, TightenResult* result) {
  TightenResult local;
  TightenResult& r = result ? *result : local;
  const auto countInverted = [&](const th::MatX3d& X) {
    const std::vector<bool> inv = invertedTriangles(rest, F, X);
    return static_cast<int>(std::count(inv.begin(), inv.end(), true));
  };
  const int allowed = countInverted(V);
  std::vector<bool> untangleMask = movable;
  if (options.holdLandmarks)
    for (const LandmarkConstraint& l : landmarks)
      untangleMask[static_cast<size_t>(l.vertex)] = false;
  th::MatX3d X = V;
  ProjectionSystem system(F, static_cast<int>(V.rows()));  // shared by the rounds
  for (int round = 0; round < options.rounds; ++round) {
    th::MatX3d Y = system.project(X, movable, input, inputNormals, landmarks, options.project,
                                  options.foldGuard ? &rest : nullptr);
    const UntangleResult u = untangleFolds(Y, rest, X, F, untangleMask, options.untangleSweeps);
    FoldRepairResult repaired = repairFolds(Y, X, rest, F, movable, 40, options.repairReach);
    if (repaired.inverted > allowed) break;
    X = std::move(repaired.V);
    ++r.rounds;
    r.untangleMoves += u.moves;
    r.repairPulled += repaired.verticesPulled;
  }
  return X;
}

}  // namespace calibrate
