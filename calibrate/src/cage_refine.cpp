#include "calibrate/cage_refine.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>
#include <set>

namespace calibrate {
namespace {

using Triplet = Eigen::Triplet<double>;
using SpMat = Eigen::SparseMatrix<double>;

// Uniform graph Laplacian of a triangle mesh's edges (#C×#C): row i = deg(i)·e_i − Σ_neighbours e_j.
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

}  // namespace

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

  Eigen::SimplicialLDLT<SpMat> solver;
  bool analysed = false;
  const SpMat Hc(H);  // column-major copy for Hᵀ·W·H
  const Eigen::MatrixXd HcC0 = Hc * Eigen::MatrixXd(cage0);  // constant across iterations
  th::MatX3d P(nv, 3);
  for (int iter = 0; iter < options.iterations; ++iter) {
    P = P0 + H * (result.cage - cage0);
    const th::MatX3d fittedNormals = th::vertexNormals(P, genericF);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(nv);
    th::MatX3d targets = P;
    RefineIteration stats;
    double sumDistance = 0;
    for (Eigen::Index i = 0; i < nv; ++i) {
      if (!dataMask[static_cast<size_t>(i)]) continue;
      const Eigen::Vector3d p = P.row(i).transpose();
      const SurfacePoint sp = input.closest(p);
      if (sp.face < 0 || sp.distance > maxDistance) continue;
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k)
        n += sp.barycentric[k] * inputNormals.row(input.faces()(sp.face, k)).transpose();
      if (n.norm() == 0) continue;
      n.normalize();
      if (fittedNormals.row(i).dot(n) < options.minNormalDot) continue;
      const Eigen::Vector3d d = sp.point - p;
      const double sigma = 0.5 * maxDistance;
      w(i) = std::exp(-(sp.distance * sp.distance) / (sigma * sigma));  // robust (Welsch) weight
      targets.row(i) =
          (p + options.pointToPoint * d + (1 - options.pointToPoint) * n * n.dot(d)).transpose();
      ++stats.pairs;
      sumDistance += sp.distance;
    }
    stats.meanDistance = stats.pairs ? sumDistance / stats.pairs : 0;
    if (stats.pairs == 0) {
      result.iterations.push_back(stats);
      break;
    }
    // Normal equations: (Hᵀ W H + α LᵀL + μ H_Lᵀ H_L) C = Hᵀ W t + α LᵀL C₀ + μ H_Lᵀ ℓ.
    const SpMat Wd = SpMat(w.asDiagonal());
    SpMat A = SpMat(Hc.transpose()) * Wd * Hc + alpha * LtL + mu * HLtHL;
    // Keep the pattern stable across iterations (rejected vertices get weight 0, not removal).
    A += 1e-12 * SpMat(Eigen::VectorXd::Ones(nc).asDiagonal());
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

th::MatX3d projectToSurface(const th::MatX3d& V, const th::MatX3i& F,
                            const std::vector<bool>& dataMask, const TriangleBvh& input,
                            const th::MatX3d& inputNormals,
                            const std::vector<LandmarkConstraint>& landmarks,
                            const ProjectOptions& options) {
  const int n = static_cast<int>(V.rows());
  const double diagonal = th::boundingBox(input.vertices()).extent().norm();
  const double maxDistance = options.maxDistance > 0 ? options.maxDistance : 0.03 * diagonal;
  const SpMat L = graphLaplacian(F, n);  // the same uniform graph Laplacian, on the face
  const SpMat LtL = SpMat(L.transpose()) * L;
  Eigen::SimplicialLDLT<SpMat> solver;
  bool analysed = false;
  th::MatX3d P = V;
  for (int pass = 0; pass < options.passes; ++pass) {
    const th::MatX3d normals = th::vertexNormals(P, F);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 3);
    for (int i = 0; i < n; ++i) {
      if (!dataMask[static_cast<size_t>(i)]) continue;
      const Eigen::Vector3d p = P.row(i).transpose();
      const SurfacePoint sp = input.closest(p);
      if (sp.face < 0 || sp.distance > maxDistance) continue;
      Eigen::Vector3d nin = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k)
        nin += sp.barycentric[k] * inputNormals.row(input.faces()(sp.face, k)).transpose();
      if (nin.norm() == 0 || normals.row(i).dot(nin.normalized()) < options.minNormalDot) continue;
      w(i) = 1.0;
      rhs.row(i) = (sp.point - p).transpose();
    }
    for (const LandmarkConstraint& l : landmarks) {
      w(l.vertex) = options.landmarkWeight;
      rhs.row(l.vertex) =
          options.landmarkWeight * (l.target - P.row(l.vertex).transpose()).transpose();
    }
    SpMat A = SpMat(w.asDiagonal()) + options.stiffness * LtL +
              1e-6 * SpMat(Eigen::VectorXd::Ones(n).asDiagonal());
    if (!analysed) {
      solver.analyzePattern(A);
      analysed = true;
    }
    solver.factorize(A);
    if (solver.info() != Eigen::Success) break;
    const Eigen::MatrixXd D = solver.solve(rhs);
    if (solver.info() != Eigen::Success) break;
    P += D;
  }
  return P;
}

}  // namespace calibrate
