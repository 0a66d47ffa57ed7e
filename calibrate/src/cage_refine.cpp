#include "calibrate/cage_refine.h"

#include "calibrate/fold_untangle.h"
#include "calibrate/parallel.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

namespace calibrate {
namespace {

using Triplet = Eigen::Triplet<double>;
using SpMat = Eigen::SparseMatrix<double>;

// Uniform graph Laplacian of a triangle mesh's edges (#C×#C): row i = deg(i)·e_i − Σ_neighbours
// e_j.
SpMat graphLaplacian(const th::MatX3i& F, int n) {
  std::set<std::pair<int, int>> edges;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int a = F(f, k), b = F(f, (k + 1) % 3);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  std::vector<Triplet> t;
  std::vector<double> degree(static_cast<size_t>(n), 0.0);
  for (auto [a, b] : edges) {
    t.emplace_back(a, b, -1.0);
    t.emplace_back(b, a, -1.0);
    degree[static_cast<size_t>(a)] += 1;
    degree[static_cast<size_t>(b)] += 1;
  }
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, degree[static_cast<size_t>(i)]);
  SpMat L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  return L;
}

std::vector<std::vector<int>> vertexNeighbours(const th::MatX3i& F, Eigen::Index n) {
  std::vector<std::vector<int>> nb(static_cast<size_t>(n));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      nb[static_cast<size_t>(a)].push_back(b);
      nb[static_cast<size_t>(b)].push_back(a);
    }
  for (auto& v : nb) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return nb;
}

}  // namespace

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
  const std::vector<std::vector<int>> nb = vertexNeighbours(F, n);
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
      for (int k = 0; k < 3; ++k) {
        const int v = F(f, k);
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

int followCageRigidly(th::MatX3d& V, const th::MatX3d& rest, const std::vector<int>& label) {
  assert(V.rows() == rest.rows() && static_cast<Eigen::Index>(label.size()) == V.rows());
  std::map<int, std::vector<Eigen::Index>> parts;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (label[static_cast<size_t>(i)] != 0) parts[label[static_cast<size_t>(i)]].push_back(i);
  int moved = 0;
  for (const auto& [id, rows] : parts) {
    if (rows.size() < 3) continue;  // a similarity needs three points; leave tiny parts as they are
    Eigen::Matrix3Xd from(3, static_cast<Eigen::Index>(rows.size())), to(3, from.cols());
    for (size_t k = 0; k < rows.size(); ++k) {
      from.col(static_cast<Eigen::Index>(k)) = rest.row(rows[k]).transpose();
      to.col(static_cast<Eigen::Index>(k)) = V.row(rows[k]).transpose();
    }
    const Eigen::Matrix4d T = Eigen::umeyama(from, to, true);
    for (Eigen::Index r : rows)
      V.row(r) = (T.topLeftCorner<3, 3>() * rest.row(r).transpose() + T.topRightCorner<3, 1>())
                     .transpose();
    ++moved;
  }
  return moved;
}

int placePartsOnLandmarks(th::MatX3d& V, const std::vector<int>& label,
                          const std::vector<LandmarkConstraint>& landmarks) {
  assert(static_cast<Eigen::Index>(label.size()) == V.rows());
  std::map<int, std::pair<Eigen::Vector3d, int>> error;  // part → (Σ error, count)
  for (const LandmarkConstraint& l : landmarks) {
    const int part = label[static_cast<size_t>(l.vertex)];
    if (part == 0) continue;
    auto& [sum, count] = error.try_emplace(part, Eigen::Vector3d::Zero(), 0).first->second;
    sum += l.target - V.row(l.vertex).transpose();
    ++count;
  }
  int moved = 0;
  for (const auto& [part, e] : error) {
    const Eigen::RowVector3d t = (e.first / e.second).transpose();
    Eigen::RowVector3d lo = Eigen::RowVector3d::Constant(HUGE_VAL), hi = -lo;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      if (label[static_cast<size_t>(i)] == part)
        lo = lo.cwiseMin(V.row(i)), hi = hi.cwiseMax(V.row(i));
    if (t.norm() > 0.25 * (hi - lo).norm()) continue;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      if (label[static_cast<size_t>(i)] == part) V.row(i) += t;
    ++moved;
  }
  return moved;
}

SparseWeights truncateWeights(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>&
        H,
    int k, double floor, double* maxRowError) {
  const Eigen::Index rows = H.rows(), cols = H.cols();
  k = std::max(1, std::min<int>(k, static_cast<int>(cols)));
  std::vector<Triplet> t;
  t.reserve(static_cast<size_t>(rows) * static_cast<size_t>(k));
  std::vector<int> order(static_cast<size_t>(cols));
  double worst = 0;
  for (Eigen::Index r = 0; r < rows; ++r) {
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + k, order.end(),
                      [&](int a, int b) { return std::abs(H(r, a)) > std::abs(H(r, b)); });
    double kept = 0, total = 0;
    for (Eigen::Index c = 0; c < cols; ++c) total += std::abs(H(r, c));
    std::vector<std::pair<int, double>> row;
    for (int j = 0; j < k; ++j) {
      const double w = H(r, order[static_cast<size_t>(j)]);
      if (std::abs(w) < floor) continue;
      row.emplace_back(order[static_cast<size_t>(j)], w);
      kept += std::abs(w);
    }
    worst = std::max(worst, total - kept);
    double sum = 0;
    for (auto& [c, w] : row) sum += w;
    for (auto& [c, w] : row) t.emplace_back(static_cast<int>(r), c, sum != 0 ? w / sum : w);
  }
  SparseWeights S(rows, cols);
  S.setFromTriplets(t.begin(), t.end());
  S.makeCompressed();
  if (maxRowError) *maxRowError = worst;
  return S;
}

RefineResult refineCage(const th::MatX3d& P0, const SparseWeights& H, const th::MatX3d& cage0,
                        const th::MatX3i& cageF, const th::MatX3i& genericF,
                        const std::vector<bool>& dataMask, const TriangleBvh& input,
                        const th::MatX3d& inputNormals,
                        const std::vector<LandmarkConstraint>& landmarks,
                        const RefineOptions& options) {
  assert(H.cols() == cage0.rows());
  assert(P0.rows() == H.rows());
  assert(static_cast<Eigen::Index>(dataMask.size()) == H.rows());
  const int nc = static_cast<int>(cage0.rows());
  const Eigen::Index nv = H.rows();
  RefineResult result;
  result.cage = cage0;
  const double diagonal = th::boundingBox(input.vertices()).extent().norm();
  const double maxDistance = options.maxDistance > 0 ? options.maxDistance : 0.05 * diagonal;

  int dataCount = 0;
  for (bool b : dataMask) dataCount += b;
  const SpMat L = graphLaplacian(cageF, nc);
  const SpMat LtL = SpMat(L.transpose()) * L;
  // Scale-free weights: the smoothness term is α times the data term's scale (#data), measured
  // in the same squared units.
  const double alpha = options.smoothness * std::max(1, dataCount) / std::max(1, nc);
  const double mu = options.landmarkWeight;

  // Landmark rows of H.
  SpMat HL(static_cast<Eigen::Index>(landmarks.size()), nc);
  {
    std::vector<Triplet> t;
    for (size_t l = 0; l < landmarks.size(); ++l)
      for (SparseWeights::InnerIterator it(H, landmarks[l].vertex); it; ++it)
        t.emplace_back(static_cast<int>(l), static_cast<int>(it.col()), it.value());
    HL.setFromTriplets(t.begin(), t.end());
  }
  Eigen::MatrixXd landmarkTargets(static_cast<Eigen::Index>(landmarks.size()), 3);
  // Landmark targets for the correction H̃_l·C' = ℓ_l − P₀_l + H̃_l·C₀.
  for (size_t l = 0; l < landmarks.size(); ++l) {
    const Eigen::Index row = static_cast<Eigen::Index>(l);
    landmarkTargets.row(row) =
        (landmarks[l].target - P0.row(landmarks[l].vertex).transpose()).transpose();
  }
  landmarkTargets += HL * Eigen::MatrixXd(cage0);
  const SpMat HLtHL = SpMat(HL.transpose()) * HL;
  const Eigen::MatrixXd HLtl = HL.transpose() * landmarkTargets;

  Eigen::SimplicialLDLT<SpMat> solver;  // reads the lower triangle only
  bool analysed = false;
  const SpMat Hc(H);                                         // column-major copy
  const Eigen::MatrixXd HcC0 = Hc * Eigen::MatrixXd(cage0);  // constant across iterations
  // The normal matrix Hᵀ W H + α LᵀL + μ H_Lᵀ H_L changes only through W. Its lower triangle's
  // pattern and the constant part are built once; each iteration adds w_i·h_ij·h_ik of every
  // row i at positions looked up here (the sparse product Hᵀ·W·H it replaces took ~9 ms per
  // iteration on the seed's generic; the cage stage went from ~0.40 to ~0.37 s).
  SpMat A;
  Eigen::VectorXd constantValues;
  std::vector<int> pairStart(static_cast<size_t>(nv) + 1, 0), pairSlot;
  {
    const SpMat K =
        alpha * LtL + mu * HLtHL + 1e-12 * SpMat(Eigen::VectorXd::Ones(nc).asDiagonal());
    const SpMat HtH = SpMat(Hc.transpose()) * Hc;
    A = SpMat((0.0 * HtH + K).triangularView<Eigen::Lower>());
    A.makeCompressed();
    // Before any weight is added, A's values are the constant part alone.
    constantValues = Eigen::Map<const Eigen::VectorXd>(A.valuePtr(), A.nonZeros());
    for (Eigen::Index i = 0; i < nv; ++i) {
      for (SparseWeights::InnerIterator a(H, i); a; ++a)
        for (SparseWeights::InnerIterator b(H, i); b && b.col() <= a.col(); ++b) {
          // Entry (row a.col(), column b.col()) of the lower triangle.
          const int* first = A.innerIndexPtr() + A.outerIndexPtr()[b.col()];
          const int* last = A.innerIndexPtr() + A.outerIndexPtr()[b.col() + 1];
          const int* at = std::lower_bound(first, last, static_cast<int>(a.col()));
          assert(at != last && *at == a.col());
          pairSlot.push_back(static_cast<int>(at - A.innerIndexPtr()));
        }
      pairStart[static_cast<size_t>(i) + 1] = static_cast<int>(pairSlot.size());
    }
  }
  th::MatX3d P(nv, 3);
  std::vector<int> hint(static_cast<size_t>(nv), -1);  // last closest face, a query bound
  for (int iter = 0; iter < options.iterations; ++iter) {
    P = P0 + H * (result.cage - cage0);
    const th::MatX3d fittedNormals = th::vertexNormals(P, genericF);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(nv);
    th::MatX3d targets = P;
    RefineIteration stats;
    double sumDistance = 0;
    // Closest points in parallel (the BVH is read-only); the statistics are summed after.
    Eigen::VectorXd pairDistance = Eigen::VectorXd::Constant(nv, -1.0);
    parallelFor(nv, [&](long long i) {
      if (!dataMask[static_cast<size_t>(i)]) return;
      const Eigen::Vector3d p = P.row(i).transpose();
      const SurfacePoint sp = input.closest(p, hint[static_cast<size_t>(i)]);
      hint[static_cast<size_t>(i)] = sp.face;
      if (sp.face < 0 || sp.distance > maxDistance) return;
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k)
        n += sp.barycentric[k] * inputNormals.row(input.faces()(sp.face, k)).transpose();
      if (n.norm() == 0) return;
      n.normalize();
      if (fittedNormals.row(i).dot(n) < options.minNormalDot) return;
      const Eigen::Vector3d d = sp.point - p;
      const double sigma = 0.5 * maxDistance;
      w(i) = std::exp(-(sp.distance * sp.distance) / (sigma * sigma));  // robust (Welsch) weight
      targets.row(i) =
          (p + options.pointToPoint * d + (1 - options.pointToPoint) * n * n.dot(d)).transpose();
      pairDistance(i) = sp.distance;
    });
    for (Eigen::Index i = 0; i < nv; ++i)
      if (pairDistance(i) >= 0) ++stats.pairs, sumDistance += pairDistance(i);
    stats.meanDistance = stats.pairs ? sumDistance / stats.pairs : 0;
    if (stats.pairs == 0) {
      result.iterations.push_back(stats);
      break;
    }
    // Normal equations: (Hᵀ W H + α LᵀL + μ H_Lᵀ H_L) C = Hᵀ W t + α LᵀL C₀ + μ H_Lᵀ ℓ.
    // The pattern stays the same across iterations (rejected vertices get weight 0).
    Eigen::Map<Eigen::VectorXd> values(A.valuePtr(), A.nonZeros());
    values = constantValues;
    for (Eigen::Index i = 0; i < nv; ++i) {
      if (w(i) == 0) continue;
      const int* slot = pairSlot.data() + pairStart[static_cast<size_t>(i)];
      for (SparseWeights::InnerIterator a(H, i); a; ++a) {
        const double wa = w(i) * a.value();
        for (SparseWeights::InnerIterator b(H, i); b && b.col() <= a.col(); ++b)
          values(*slot++) += wa * b.value();
      }
    }
    // Targets for H̃·C': t − P₀ + H̃·C₀.
    const Eigen::MatrixXd shifted = Eigen::MatrixXd(targets - P0) + HcC0;
    const Eigen::MatrixXd rhs = Hc.transpose() * (w.asDiagonal() * shifted) +
                                alpha * (LtL * Eigen::MatrixXd(cage0)) + mu * HLtl;
    if (!analysed) {
      solver.analyzePattern(A);
      analysed = true;
    }
    solver.factorize(A);
    if (solver.info() != Eigen::Success) break;
    const Eigen::MatrixXd next = solver.solve(rhs);
    if (solver.info() != Eigen::Success) break;
    stats.cageMotion = (next - Eigen::MatrixXd(result.cage)).rowwise().norm().maxCoeff();
    result.cage = next;
    result.iterations.push_back(stats);
    if (stats.cageMotion < options.convergence * diagonal) break;
  }
  result.V = P0 + H * (result.cage - cage0);
  return result;
}

namespace {

// What projectToSurface needs of the face's connectivity, built once per face and shared by
// every round of tightenToSurface: LᵀL of the uniform graph Laplacian, the 1-rings, and the
// solver with the symbolic factorisation of W + λLᵀL + εI (+ the face samples' blocks), whose
// pattern is LᵀL's whatever the weights.
struct ProjectionSystem {
  ProjectionSystem(const th::MatX3i& F, int n) : nb(vertexNeighbours(F, n)) {
    const SpMat L = graphLaplacian(F, n);
    LtL = SpMat(L.transpose()) * L;
  }
  SpMat LtL;
  std::vector<std::vector<int>> nb;
  Eigen::SimplicialLDLT<SpMat> solver;
  bool analysed = false;
};

th::MatX3d projectWith(ProjectionSystem& system, const th::MatX3d& V, const th::MatX3i& F,
                       const std::vector<bool>& dataMask, const TriangleBvh& input,
                       const th::MatX3d& inputNormals,
                       const std::vector<LandmarkConstraint>& landmarks,
                       const ProjectOptions& options, const th::MatX3d* rest) {
  const int n = static_cast<int>(V.rows());
  const double diagonal = th::boundingBox(input.vertices()).extent().norm();
  const double maxDistance = options.maxDistance > 0 ? options.maxDistance : 0.03 * diagonal;
  const SpMat& LtL = system.LtL;
  const std::vector<std::vector<int>>& nb = system.nb;
  std::vector<char> isLandmark(static_cast<size_t>(n), 0);
  for (const LandmarkConstraint& l : landmarks) isLandmark[static_cast<size_t>(l.vertex)] = 1;
  Eigen::SimplicialLDLT<SpMat>& solver = system.solver;
  bool& analysed = system.analysed;
  th::MatX3d P = V;
  // Vertices whose pull folded a triangle: no data term, held where the pass found them.
  std::vector<char> frozen(static_cast<size_t>(n), 0);
  // Face samples (options.faceSampleWeight > 0): the centroid of every face whose corners are
  // all data vertices. Its row Σ_k ⅓·D_k ≈ q − s pulls the triangle's inside too: on the
  // curved or creased parts of a head (ear rims, the nose's sides) a triangle whose corners
  // touch the input can stay a whole sagitta off it, and that is where the fit→input max lies.
  // Faces within the 1-ring of a held landmark are not sampled: there the landmark decides,
  // and a sample pulling its triangle elsewhere (eye corners, eyelids over the eyeball) only
  // folds the skin around it.
  std::vector<int> sampled;
  if (options.faceSampleWeight > 0) {
    std::vector<char> nearLandmark(static_cast<size_t>(n), 0);
    for (const LandmarkConstraint& l : landmarks) {
      nearLandmark[static_cast<size_t>(l.vertex)] = 1;
      for (int u : nb[static_cast<size_t>(l.vertex)]) nearLandmark[static_cast<size_t>(u)] = 1;
    }
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      bool take = true;
      for (int k = 0; k < 3; ++k) {
        const size_t v = static_cast<size_t>(F(f, k));
        take = take && dataMask[v] && !nearLandmark[v];
      }
      if (take) sampled.push_back(static_cast<int>(f));
    }
  }
  const auto interpolatedNormal = [&](const SurfacePoint& sp) {
    Eigen::Vector3d nin = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      nin += sp.barycentric[k] * inputNormals.row(input.faces()(sp.face, k)).transpose();
    return nin;
  };
  std::vector<int> hint(static_cast<size_t>(n), -1), sampleHint(sampled.size(), -1);
  for (int pass = 0; pass < options.passes; ++pass) {
    const th::MatX3d normals = th::vertexNormals(P, F);
    // Per vertex: weight and residual d = q − p (point-to-point).
    Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd residual = Eigen::MatrixXd::Zero(n, 3);
    parallelFor(n, [&](long long i) {
      if (!dataMask[static_cast<size_t>(i)]) return;
      const Eigen::Vector3d p = P.row(i).transpose();
      const SurfacePoint sp = input.closest(p, hint[static_cast<size_t>(i)]);
      hint[static_cast<size_t>(i)] = sp.face;
      if (sp.face < 0 || sp.distance > maxDistance) return;
      const Eigen::Vector3d nin = interpolatedNormal(sp);
      if (nin.norm() == 0 || normals.row(i).dot(nin.normalized()) < options.minNormalDot) return;
      w(i) = 1.0;
      residual.row(i) = (sp.point - p).transpose();
    });
    // Per face sample: weight (0: rejected) and residual.
    const long long nSamples = static_cast<long long>(sampled.size());
    Eigen::VectorXd sampleW = Eigen::VectorXd::Zero(nSamples);
    Eigen::MatrixXd sampleResidual = Eigen::MatrixXd::Zero(nSamples, 3);
    parallelFor(nSamples, [&](long long s) {
      const int f = sampled[static_cast<size_t>(s)];
      const Eigen::Vector3d a = P.row(F(f, 0)), b = P.row(F(f, 1)), c = P.row(F(f, 2));
      const Eigen::Vector3d nf = (b - a).cross(c - a);
      if (nf.norm() == 0) return;
      const Eigen::Vector3d centroid = (a + b + c) / 3;
      const SurfacePoint sp = input.closest(centroid, sampleHint[static_cast<size_t>(s)]);
      sampleHint[static_cast<size_t>(s)] = sp.face;
      if (sp.face < 0 || sp.distance > maxDistance) return;
      const Eigen::Vector3d nin = interpolatedNormal(sp);
      if (nin.norm() == 0 || nf.normalized().dot(nin.normalized()) < options.minNormalDot) return;
      sampleW(s) = options.faceSampleWeight;
      sampleResidual.row(s) = (sp.point - centroid).transpose();
    });
    // The samples' rows as normal-matrix blocks (inside LᵀL's pattern: a face's corners are
    // neighbours) and right-hand sides. A sample on a face with a frozen corner would pull that
    // corner after all: weight 0 then (an explicit zero, so the pattern, and with it the
    // symbolic factorisation, stays the same).
    const auto addSamples = [&](SpMat& A, Eigen::MatrixXd& rhs) {
      if (nSamples == 0) return;
      std::vector<Triplet> t;
      t.reserve(static_cast<size_t>(9 * nSamples));
      for (long long s = 0; s < nSamples; ++s) {
        const int f = sampled[static_cast<size_t>(s)];
        const bool keep = !frozen[static_cast<size_t>(F(f, 0))] &&
                          !frozen[static_cast<size_t>(F(f, 1))] &&
                          !frozen[static_cast<size_t>(F(f, 2))];
        const double ws = keep ? sampleW(s) : 0.0;
        for (int j = 0; j < 3; ++j) {
          for (int k = 0; k < 3; ++k) t.emplace_back(F(f, j), F(f, k), ws / 9);
          rhs.row(F(f, j)) += (ws / 3) * sampleResidual.row(s);
        }
      }
      SpMat S(n, n);
      S.setFromTriplets(t.begin(), t.end());
      A += S;
    };
    for (const LandmarkConstraint& l : landmarks) {
      w(l.vertex) = options.landmarkWeight;
      residual.row(l.vertex) = (l.target - P.row(l.vertex).transpose()).transpose();
    }
    const std::vector<bool> before =
        rest ? invertedTriangles(*rest, F, P) : std::vector<bool>(static_cast<size_t>(F.rows()));
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, 3);
    for (int attempt = 0; attempt <= options.foldRetries; ++attempt) {
      Eigen::VectorXd wi = w;
      Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 3);
      for (int i = 0; i < n; ++i) {
        if (frozen[static_cast<size_t>(i)] && !isLandmark[static_cast<size_t>(i)])
          wi(i) = options.holdWeight;  // target: stay put
        else
          rhs.row(i) = wi(i) * residual.row(i);
      }
      SpMat A = SpMat(wi.asDiagonal()) + options.stiffness * LtL +
                1e-6 * SpMat(Eigen::VectorXd::Ones(n).asDiagonal());
      addSamples(A, rhs);
      if (!analysed) {
        solver.analyzePattern(A);
        analysed = true;
      }
      solver.factorize(A);
      if (solver.info() != Eigen::Success) return P;
      D = solver.solve(rhs);
      if (solver.info() != Eigen::Success) return P;
      if (!rest) break;
      // Fold guard: the corners (and 1-ring) of triangles this pass would newly invert lose
      // their data pull and stay where they are; solve again.
      const std::vector<bool> after = invertedTriangles(*rest, F, P + D);
      int added = 0;
      for (Eigen::Index f = 0; f < F.rows(); ++f) {
        if (!after[static_cast<size_t>(f)] || before[static_cast<size_t>(f)]) continue;
        for (int k = 0; k < 3; ++k) {
          const int v = F(f, k);
          for (int u : nb[static_cast<size_t>(v)]) added += !frozen[static_cast<size_t>(u)];
          for (int u : nb[static_cast<size_t>(v)]) frozen[static_cast<size_t>(u)] = 1;
          added += !frozen[static_cast<size_t>(v)];
          frozen[static_cast<size_t>(v)] = 1;
        }
      }
      if (added == 0) break;
    }
    P += D;
  }
  return P;
}

}  // namespace

th::MatX3d projectToSurface(const th::MatX3d& V, const th::MatX3i& F,
                            const std::vector<bool>& dataMask, const TriangleBvh& input,
                            const th::MatX3d& inputNormals,
                            const std::vector<LandmarkConstraint>& landmarks,
                            const ProjectOptions& options, const th::MatX3d* rest) {
  ProjectionSystem system(F, static_cast<int>(V.rows()));
  return projectWith(system, V, F, dataMask, input, inputNormals, landmarks, options, rest);
}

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
    th::MatX3d Y = projectWith(system, X, F, movable, input, inputNormals, landmarks,
                               options.project, options.foldGuard ? &rest : nullptr);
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
