#include "calibrate/neck_cut.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "calibrate/fold_repair.h"
#include "calibrate/fold_untangle.h"
#include "common/mesh_graph.h"
#include "common/stopwatch.h"

namespace calibrate {
namespace {

// The open boundary loops of F, each as its vertices in order (a boundary edge is one that a
// single triangle uses; loops are followed along the triangles' orientation).
std::vector<std::vector<int>> boundaryLoops(const th::MatX3i& F) {
  std::map<std::pair<int, int>, int> uses;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  std::map<int, int> next;  // boundary vertex → the next one along its triangle's edge
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (uses[{std::min(a, b), std::max(a, b)}] == 1) next.emplace(a, b);
    }
  std::vector<std::vector<int>> loops;
  std::map<int, bool> done;
  for (const auto& [start, unused] : next) {
    (void)unused;
    if (done[start]) continue;
    std::vector<int> loop;
    int v = start;
    while (!done[v]) {
      done[v] = true;
      loop.push_back(v);
      const auto it = next.find(v);
      if (it == next.end()) break;
      v = it->second;
    }
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}

Eigen::Vector3d closestOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                 const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

// Where the input's neck is at p's height: the hit nearest to p of the ray from the cut's axis
// (through its centre along its normal) at p's height out through p. The closest input point
// would slide the rim up the nape's slope onto the ring above it (folding the strip between);
// radially the rim keeps its height. No hit within three times the closest distance: the
// closest point.
Eigen::Vector3d alongNeck(const TriangleBvh& input, const NeckCut& cut, const Eigen::Vector3d& p) {
  const SurfacePoint closest = input.closest(p);
  const Eigen::Vector3d axis = cut.centre + cut.height(p) * cut.normal, radial = p - axis;
  const double r = radial.norm();
  if (r <= 0) return closest.point;
  const Eigen::Vector3d dir = radial / r;
  Eigen::Vector3d best = closest.point;
  double bestD = 3 * closest.distance + 1e-12 * r;
  for (const RayHit& hit : input.intersect(axis, dir, 0, 4 * r, 1e-9)) {
    const double d = std::abs(hit.t - r);
    if (d < bestD) bestD = d, best = axis + hit.t * dir;
  }
  return best;
}

}  // namespace

Eigen::Vector3d NeckCut::closestOnLoop(const Eigen::Vector3d& p) const {
  Eigen::Vector3d best = loop.empty() ? p : loop.front();
  double bestD = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector3d q = closestOnSegment(p, loop[i], loop[(i + 1) % loop.size()]);
    const double d = (q - p).squaredNorm();
    if (d < bestD) bestD = d, best = q;
  }
  return best;
}

NeckCut findNeckCut(const th::MatX3d& V, const th::MatX3i& F, double belowY) {
  NeckCut cut;
  const std::vector<int>* lowest = nullptr;
  double lowestY = belowY;
  const std::vector<std::vector<int>> loops = boundaryLoops(F);
  for (const std::vector<int>& loop : loops) {
    double y = 0;
    for (int v : loop) y += V(v, 1);
    y /= static_cast<double>(loop.size());
    if (y < lowestY) lowestY = y, lowest = &loop;
  }
  if (!lowest) return cut;
  for (int v : *lowest) cut.loop.push_back(V.row(v).transpose());
  for (const Eigen::Vector3d& p : cut.loop) cut.centre += p;
  cut.centre /= static_cast<double>(cut.loop.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : cut.loop) C += (p - cut.centre) * (p - cut.centre).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  cut.normal = eig.eigenvectors().col(0).normalized();  // the smallest spread
  if (cut.normal.y() < 0) cut.normal = -cut.normal;
  return cut;
}

std::vector<int> capRim(const th::MatX3i& F, const std::vector<bool>& cap) {
  std::vector<int> rim;
  if (cap.empty()) return rim;
  std::vector<char> isRim(cap.size(), 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    bool touches = false;
    for (int k = 0; k < 3; ++k) touches = touches || cap[static_cast<size_t>(F(f, k))];
    if (!touches) continue;
    for (int k = 0; k < 3; ++k)
      if (!cap[static_cast<size_t>(F(f, k))]) isRim[static_cast<size_t>(F(f, k))] = 1;
  }
  for (size_t v = 0; v < isRim.size(); ++v)
    if (isRim[v]) rim.push_back(static_cast<int>(v));
  return rim;
}

NeckResult closeNeckCut(th::MatX3d& V, const th::MatX3i& F, const th::MatX3d& rest,
                        const std::vector<bool>& cap, const std::vector<bool>& fixed,
                        const TriangleBvh& input, const NeckCut& cut, const NeckOptions& options) {
  const th::Clock::time_point t0 = th::Clock::now();
  NeckResult r;
  if (cut.empty() || cap.empty()) return r;
  const std::vector<int> rim = capRim(F, cap);
  r.rimVertices = static_cast<int>(rim.size());
  if (rim.empty()) return r;

  // Each rim vertex's target and displacement.
  th::MatX3d D = th::MatX3d::Zero(V.rows(), 3);
  std::vector<int> moving;
  const double tolerance = options.tolerance > 0
                               ? options.tolerance
                               : 0.0025 * th::boundingBox(input.vertices()).extent().norm();
  for (int v : rim) {
    if (!fixed.empty() && fixed[static_cast<size_t>(v)]) continue;
    const Eigen::Vector3d p = V.row(v).transpose();
    if (input.closest(p).distance <= tolerance) continue;
    Eigen::Vector3d target;
    if (cut.height(p) < 0) {
      target = cut.closestOnLoop(p);
      ++r.clamped;
    } else {
      target = alongNeck(input, cut, p);
      ++r.projected;
    }
    D.row(v) = (target - p).transpose();
    r.rimMaxBefore = std::max(r.rimMaxBefore, (target - p).norm());
    moving.push_back(v);
  }
  if (moving.empty()) {
    r.seconds = th::secondsSince(t0);
    return r;
  }

  // The cap's fill: L_cc·D_c = −L_cr·D_r over the cap's vertices (uniform Laplacian).
  std::vector<int> capIndex(cap.size(), -1), capVertices;
  for (size_t v = 0; v < cap.size(); ++v)
    if (cap[v]) {
      capIndex[v] = static_cast<int>(capVertices.size());
      capVertices.push_back(static_cast<int>(v));
    }
  r.capVertices = static_cast<int>(capVertices.size());
  const std::vector<std::vector<int>> ring = th::vertexNeighbours(F, V.rows());
  std::vector<Eigen::Triplet<double>> entries;
  for (size_t i = 0; i < capVertices.size(); ++i) {
    const std::vector<int>& n = ring[static_cast<size_t>(capVertices[i])];
    // A tiny diagonal term keeps a cap component that touches no rim solvable (it stays).
    entries.emplace_back(static_cast<int>(i), static_cast<int>(i),
                         static_cast<double>(n.size()) + 1e-9);
    for (int j : n)
      if (capIndex[static_cast<size_t>(j)] >= 0)
        entries.emplace_back(static_cast<int>(i), capIndex[static_cast<size_t>(j)], -1.0);
  }
  Eigen::SparseMatrix<double> L(static_cast<Eigen::Index>(capVertices.size()),
                                static_cast<Eigen::Index>(capVertices.size()));
  L.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  if (!capVertices.empty()) solver.compute(L);

  const th::MatX3d V0 = V;
  const std::vector<bool> before = invertedTriangles(rest, F, V0);
  std::vector<double> share(V.rows() > 0 ? static_cast<size_t>(V.rows()) : 0, 0.0);
  for (int v : moving) share[static_cast<size_t>(v)] = 1;
  // The rim moved by its shares, the cap following: the displacement's harmonic fill over the
  // cap added to where the cap was, then the slivers that flips (the cap as the tightening
  // left it is crumpled where it lay on the input's neck wall) untangled by moving cap vertices
  // alone (fold_untangle.h).
  const auto apply = [&] {
    th::MatX3d X = V0;
    for (int v : moving) X.row(v) += share[static_cast<size_t>(v)] * D.row(v);
    if (capVertices.empty()) return X;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(capVertices.size()), 3);
    for (size_t i = 0; i < capVertices.size(); ++i)
      for (int j : ring[static_cast<size_t>(capVertices[i])])
        if (capIndex[static_cast<size_t>(j)] < 0)
          rhs.row(static_cast<Eigen::Index>(i)) += share[static_cast<size_t>(j)] * D.row(j);
    const Eigen::MatrixXd Dc = solver.solve(rhs);
    for (size_t i = 0; i < capVertices.size(); ++i)
      X.row(capVertices[i]) += Dc.row(static_cast<Eigen::Index>(i));
    untangleFolds(X, rest, rest, F, cap);
    return X;
  };
  th::MatX3d X = apply();
  // New folds: the moving rim vertices nearest to each (its corners, else within 1, 2, 3
  // rings) have their share halved, or zeroed after undoRounds rounds; a fold with none
  // within 3 rings reduces every rim vertex's share.
  std::vector<char> reduced(share.size(), 0), seen(share.size(), 0);
  for (int round = 0;; ++round) {
    const std::vector<bool> now = invertedTriangles(rest, F, X);
    std::vector<int> folds;
    for (size_t f = 0; f < now.size(); ++f)
      if (now[f] && !before[f]) folds.push_back(static_cast<int>(f));
    if (folds.empty()) break;
    const bool last = round >= options.undoRounds;
    std::vector<int> reduce;  // the rim vertices whose share this round reduces
    bool everyone = false;
    for (int f : folds) {
      std::vector<int> front = {F(f, 0), F(f, 1), F(f, 2)}, visited = front;
      for (int v : front) seen[static_cast<size_t>(v)] = 1;
      bool found = false;
      for (int depth = 0; depth <= 3 && !found && !front.empty(); ++depth) {
        for (int v : front)
          if (share[static_cast<size_t>(v)] > 0) reduce.push_back(v), found = true;
        std::vector<int> next;
        for (int v : front)
          for (int w : ring[static_cast<size_t>(v)])
            if (!seen[static_cast<size_t>(w)]) {
              seen[static_cast<size_t>(w)] = 1;
              next.push_back(w);
              visited.push_back(w);
            }
        front = std::move(next);
      }
      for (int v : visited) seen[static_cast<size_t>(v)] = 0;
      everyone = everyone || !found;
    }
    if (everyone) reduce = moving;
    std::sort(reduce.begin(), reduce.end());
    reduce.erase(std::unique(reduce.begin(), reduce.end()), reduce.end());
    bool any = false;
    for (int v : reduce) {
      double& s = share[static_cast<size_t>(v)];
      if (s > 0) any = true;
      s = last ? 0 : s / 2;
      reduced[static_cast<size_t>(v)] = 1;
    }
    X = apply();
    if (!any) {
      // Nothing left to reduce and the cap's fill still folds: the face as it was.
      X = V0;
      for (int v : moving) share[static_cast<size_t>(v)] = 0;
      break;
    }
  }
  V = std::move(X);
  for (int v : moving) {
    if (reduced[static_cast<size_t>(v)]) ++r.pulledBack;
    r.rimMaxAfter = std::max(r.rimMaxAfter, (1 - share[static_cast<size_t>(v)]) * D.row(v).norm());
  }
  r.seconds = th::secondsSince(t0);
  return r;
}

NeckMeasure measureNeck(const th::MatX3d& V, const th::MatX3i& F, const std::vector<bool>& cap,
                        const TriangleBvh& input, const NeckCut& cut) {
  NeckMeasure m;
  if (cut.empty() || cap.empty()) return m;
  const std::vector<int> rim = capRim(F, cap);
  if (rim.empty()) return m;
  m.measured = true;
  m.rimVertices = static_cast<int>(rim.size());
  m.rimAboveCutMax = -std::numeric_limits<double>::infinity();
  for (int v : rim) {
    const Eigen::Vector3d p = V.row(v).transpose();
    const double toInput = input.closest(p).distance, toCut = (cut.closestOnLoop(p) - p).norm();
    m.rimToInputMax = std::max(m.rimToInputMax, toInput);
    m.rimToInputMean += toInput;
    m.rimToCutMax = std::max(m.rimToCutMax, toCut);
    m.rimToCutMean += toCut;
    m.rimAboveCutMax = std::max(m.rimAboveCutMax, cut.height(p));
  }
  m.rimToInputMean /= static_cast<double>(rim.size());
  m.rimToCutMean /= static_cast<double>(rim.size());
  for (size_t v = 0; v < cap.size(); ++v)
    if (cap[v]) m.capBelowCutMax = std::max(m.capBelowCutMax, -cut.height(V.row(v).transpose()));
  return m;
}

}  // namespace calibrate
