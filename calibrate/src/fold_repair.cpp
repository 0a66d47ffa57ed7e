#include "calibrate/fold_repair.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>

#include "common/mesh_graph.h"

namespace calibrate {

std::vector<bool> invertedTriangles(const th::MatX3d& rest, const th::MatX3i& F,
                                    const th::MatX3d& V) {
  std::vector<bool> inverted(static_cast<size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const auto normal = [&](const th::MatX3d& X) {
      const Eigen::Vector3d a = X.row(F(f, 0)), b = X.row(F(f, 1)), c = X.row(F(f, 2));
      return Eigen::Vector3d((b - a).cross(c - a));
    };
    inverted[static_cast<size_t>(f)] = normal(V).dot(normal(rest)) < 0;
  }
  return inverted;
}

FoldRepairResult repairFolds(const th::MatX3d& V, const th::MatX3d& reference,
                             const th::MatX3d& rest, const th::MatX3i& F,
                             const std::vector<bool>& movable, int maxRounds, RepairReach reach) {
  assert(static_cast<Eigen::Index>(movable.size()) == V.rows());
  assert(V.rows() == reference.rows() && V.rows() == rest.rows());
  const Eigen::Index n = V.rows();
  const std::vector<bool> allowed = invertedTriangles(rest, F, reference);
  const std::vector<std::vector<int>> nb = th::vertexNeighbours(F, n);
  const th::MatX3d D = V - reference;
  const bool cornersOnly = reach == RepairReach::Corners;
  Eigen::VectorXd s = Eigen::VectorXd::Ones(n);
  FoldRepairResult r;
  r.V = V;
  std::vector<char> marked(static_cast<size_t>(n));
  std::vector<char> zone(static_cast<size_t>(n), 0);  // where the fade may spread: 2 rings
  for (int round = 0;; ++round) {
    const std::vector<bool> inv = invertedTriangles(rest, F, r.V);
    std::fill(marked.begin(), marked.end(), 0);
    int bad = 0;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      if (!inv[static_cast<size_t>(f)] || allowed[static_cast<size_t>(f)]) continue;
      ++bad;
      // Corners: a triangle folded because one corner lags (pulled back further than the
      // others, by a fold next to it) is mended by bringing the others toward it; lowering
      // the laggard with them keeps their ratio, and with it the fold, until all reach ~0.
      const double low = std::min({s(F(f, 0)), s(F(f, 1)), s(F(f, 2))});
      const double high = std::max({s(F(f, 0)), s(F(f, 1)), s(F(f, 2))});
      for (int k = 0; k < 3; ++k) {
        const int v = F(f, k);
        if (cornersOnly && high > low && s(v) == low) continue;
        marked[static_cast<size_t>(v)] = 1;
        if (!cornersOnly)
          for (int w : nb[static_cast<size_t>(v)]) marked[static_cast<size_t>(w)] = 1;
      }
    }
    if (round == 0) r.newInversions = bad;
    r.remaining = bad;
    if (bad == 0 || round == maxRounds) break;
    ++r.rounds;
    const bool last = 2 * round >= maxRounds;
    for (Eigen::Index v = 0; v < n; ++v) {
      if (!marked[static_cast<size_t>(v)] || !movable[static_cast<size_t>(v)]) continue;
      s(v) = last ? 0.0 : 0.5 * s(v);
      if (cornersOnly) continue;
      for (int w : nb[static_cast<size_t>(v)]) {
        zone[static_cast<size_t>(w)] = 1;
        for (int u : nb[static_cast<size_t>(w)]) zone[static_cast<size_t>(u)] = 1;
      }
    }
    // Lowering-only sweeps: the pull fades out over a few rings instead of ending at a seam
    // (only within the zone, which the corners-only reach leaves empty).
    for (int sweep = 0; sweep < (cornersOnly ? 0 : 3); ++sweep) {
      Eigen::VectorXd next = s;
      for (Eigen::Index v = 0; v < n; ++v) {
        const auto& ring = nb[static_cast<size_t>(v)];
        if (ring.empty() || !zone[static_cast<size_t>(v)] || !movable[static_cast<size_t>(v)])
          continue;
        double mean = 0;
        for (int w : ring) mean += s(w);
        mean /= static_cast<double>(ring.size());
        next(v) = std::min(s(v), 0.5 * (s(v) + mean));
      }
      s = next;
    }
    r.V = reference + s.asDiagonal() * D;
  }
  r.verticesPulled = static_cast<int>((s.array() < 1).count());
  // Then untangle what the reference itself folds: the corners of inverted triangles move
  // halfway to their neighbours' mean (umbrella relaxation), kept only while the count drops.
  std::vector<bool> inv = invertedTriangles(rest, F, r.V);
  long count = std::count(inv.begin(), inv.end(), true);
  for (int round = 0; round < maxRounds && count > 0; ++round) {
    th::MatX3d X = r.V;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      if (!inv[static_cast<size_t>(f)]) continue;
      for (int k = 0; k < 3; ++k) {
        const int v = F(f, k);
        if (!movable[static_cast<size_t>(v)]) continue;
        Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
        for (int w : nb[static_cast<size_t>(v)]) mean += r.V.row(w);
        mean /= static_cast<double>(nb[static_cast<size_t>(v)].size());
        X.row(v) = 0.5 * (r.V.row(v) + mean);
      }
    }
    const std::vector<bool> next = invertedTriangles(rest, F, X);
    const long nextCount = std::count(next.begin(), next.end(), true);
    if (nextCount >= count) break;
    r.V = X;
    inv = next;
    count = nextCount;
    ++r.untangleRounds;
  }
  r.inverted = static_cast<int>(count);
  return r;
}

}  // namespace calibrate
