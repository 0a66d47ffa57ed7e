#include "calibrate/cage_icp.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cassert>
#include <cmath>

#include "calibrate/parallel.h"
#include "common/mesh_graph.h"
#include "surface_pair.h"

namespace calibrate {
namespace {
using Triplet = Eigen::Triplet<double>;
using SpMat = Eigen::SparseMatrix<double>;
}  // namespace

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
  const SpMat L = th::graphLaplacian(cageF, nc);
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
      const auto pair = closestPair(input, inputNormals, p, hint[static_cast<size_t>(i)],
                                    maxDistance, fittedNormals.row(i), options.minNormalDot);
      if (!pair) return;
      const SurfacePoint& sp = pair->point;
      const Eigen::Vector3d& n = pair->normal;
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

}  // namespace calibrate
