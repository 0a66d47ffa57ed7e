#include "calibrate/surface_projection.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>

#include "calibrate/fold_repair.h"
#include "calibrate/parallel.h"
#include "common/mesh_graph.h"
#include "surface_pair.h"

namespace calibrate {
namespace {
using Triplet = Eigen::Triplet<double>;
using SpMat = Eigen::SparseMatrix<double>;
}  // namespace

ProjectionSystem::ProjectionSystem(const th::MatX3i& F, int vertexCount)
    : m_F(F), m_neighbours(th::vertexNeighbours(F, vertexCount)) {
  const SpMat L = th::graphLaplacian(F, vertexCount);
  m_LtL = SpMat(L.transpose()) * L;
}

th::MatX3d ProjectionSystem::project(const th::MatX3d& V, const std::vector<bool>& dataMask,
                                     const TriangleBvh& input, const th::MatX3d& inputNormals,
                                     const std::vector<LandmarkConstraint>& landmarks,
                                     const ProjectOptions& options, const th::MatX3d* rest) {
  assert(V.rows() == static_cast<Eigen::Index>(m_neighbours.size()));
  const int n = static_cast<int>(V.rows());
  const double diagonal = th::boundingBox(input.vertices()).extent().norm();
  const double maxDistance = options.maxDistance > 0 ? options.maxDistance : 0.03 * diagonal;
  const th::MatX3i& F = m_F;
  const SpMat& LtL = m_LtL;
  const std::vector<std::vector<int>>& nb = m_neighbours;
  std::vector<char> isLandmark(static_cast<size_t>(n), 0);
  for (const LandmarkConstraint& l : landmarks) isLandmark[static_cast<size_t>(l.vertex)] = 1;
  Eigen::SimplicialLDLT<SpMat>& solver = m_solver;
  bool& analysed = m_analysed;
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
  std::vector<int> hint(static_cast<size_t>(n), -1), sampleHint(sampled.size(), -1);
  for (int pass = 0; pass < options.passes; ++pass) {
    const th::MatX3d normals = th::vertexNormals(P, F);
    // Per vertex: weight and residual d = q − p (point-to-point).
    Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd residual = Eigen::MatrixXd::Zero(n, 3);
    parallelFor(n, [&](long long i) {
      if (!dataMask[static_cast<size_t>(i)]) return;
      const Eigen::Vector3d p = P.row(i).transpose();
      const auto pair = closestPair(input, inputNormals, p, hint[static_cast<size_t>(i)],
                                    maxDistance, normals.row(i), options.minNormalDot);
      if (!pair) return;
      w(i) = 1.0;
      residual.row(i) = (pair->point.point - p).transpose();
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
      const auto pair =
          closestPair(input, inputNormals, centroid, sampleHint[static_cast<size_t>(s)],
                      maxDistance, nf.normalized(), options.minNormalDot);
      if (!pair) return;
      sampleW(s) = options.faceSampleWeight;
      sampleResidual.row(s) = (pair->point.point - centroid).transpose();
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

th::MatX3d projectToSurface(const th::MatX3d& V, const th::MatX3i& F,
                            const std::vector<bool>& dataMask, const TriangleBvh& input,
                            const th::MatX3d& inputNormals,
                            const std::vector<LandmarkConstraint>& landmarks,
                            const ProjectOptions& options, const th::MatX3d* rest) {
  ProjectionSystem system(F, static_cast<int>(V.rows()));
  return system.project(V, dataMask, input, inputNormals, landmarks, options, rest);
}

}  // namespace calibrate
