#include "calibrate/fold_untangle.h"

#include "common/mesh_graph.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cassert>

namespace calibrate {

UntangleResult untangleFolds(th::MatX3d& V, const th::MatX3d& rest, const th::MatX3d& reference,
                             const th::MatX3i& F, const std::vector<bool>& movable, int maxSweeps) {
  assert(V.rows() == rest.rows() && V.rows() == reference.rows());
  assert(static_cast<Eigen::Index>(movable.size()) == V.rows());
  const Eigen::Index n = V.rows();
  std::vector<Eigen::Vector3d> restNormal(static_cast<size_t>(F.rows()));
  std::vector<std::vector<int>> star(static_cast<size_t>(n));
  const std::vector<std::vector<int>> ring = th::vertexNeighbours(F, n);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = rest.row(F(f, 0)), b = rest.row(F(f, 1)), c = rest.row(F(f, 2));
    const Eigen::Vector3d nr = (b - a).cross(c - a);
    restNormal[static_cast<size_t>(f)] = nr.norm() > 0 ? Eigen::Vector3d(nr.normalized()) : nr;
    for (int k = 0; k < 3; ++k) star[static_cast<size_t>(F(f, k))].push_back(static_cast<int>(f));
  }
  // Twice the signed area along the rest normal: < 0 ⇔ inverted.
  const auto signedArea = [&](int f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    return (b - a).cross(c - a).dot(restNormal[static_cast<size_t>(f)]);
  };
  struct Score {
    int inverted = 0;
    double area = 0;  // inverted area
  };
  const auto starScore = [&](int v) {
    Score s;
    for (int f : star[static_cast<size_t>(v)])
      if (const double a = signedArea(f); a < 0) ++s.inverted, s.area -= a;
    return s;
  };
  const auto countInverted = [&] {
    int c = 0;
    for (Eigen::Index f = 0; f < F.rows(); ++f) c += signedArea(static_cast<int>(f)) < 0;
    return c;
  };
  UntangleResult r;
  r.before = countInverted();
  for (int sweep = 0; sweep < maxSweeps && r.before > 0; ++sweep) {
    int moved = 0;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      if (signedArea(static_cast<int>(f)) >= 0) continue;
      for (int k = 0; k < 3; ++k) {
        const int v = F(f, k);
        const auto& nb = ring[static_cast<size_t>(v)];
        if (!movable[static_cast<size_t>(v)] || nb.empty()) continue;
        const Score current = starScore(v);
        if (current.inverted == 0) continue;
        const Eigen::RowVector3d keep = V.row(v);
        Eigen::RowVector3d mean = Eigen::RowVector3d::Zero(), refMean = Eigen::RowVector3d::Zero();
        for (int w : nb) mean += V.row(w), refMean += reference.row(w);
        mean /= static_cast<double>(nb.size());
        refMean /= static_cast<double>(nb.size());
        const std::array<Eigen::RowVector3d, 3> goals = {
            mean, Eigen::RowVector3d(mean + reference.row(v) - refMean),
            Eigen::RowVector3d(2 * mean - keep)};
        Score best = current;
        Eigen::RowVector3d bestPosition = keep;
        for (const Eigen::RowVector3d& goal : goals)
          for (const double t : {0.25, 0.5, 0.75, 1.0}) {
            V.row(v) = keep + t * (goal - keep);
            const Score s = starScore(v);
            if (s.inverted < best.inverted ||
                (s.inverted == best.inverted && s.area < 0.9 * best.area)) {
              best = s;
              bestPosition = V.row(v);
            }
          }
        V.row(v) = bestPosition;
        if (bestPosition != keep) ++moved, ++r.moves;
      }
    }
    if (moved == 0) break;
    ++r.sweeps;
  }
  r.remaining = countInverted();
  return r;
}

}  // namespace calibrate
