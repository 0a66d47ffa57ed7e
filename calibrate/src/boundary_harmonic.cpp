#include "calibrate/boundary_harmonic.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "calibrate/cage.h"
#include "calibrate/layer_potentials.h"
#include "calibrate/parallel.h"
#include "common/error.h"
#include "common/stopwatch.h"

// LAPACK / BLAS (OpenBLAS on Debian), Fortran interface; the trailing lengths are gfortran's
// hidden character-argument lengths.
extern "C" {
void dgetrf_(const int* m, const int* n, double* a, const int* lda, int* ipiv, int* info);
void dgetrs_(const char* trans, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info, size_t transLen);
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
            const double* alpha, const double* a, const int* lda, const double* b, const int* ldb,
            const double* beta, double* c, const int* ldc, size_t transaLen, size_t transbLen);
}

namespace calibrate {
namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using th::Clock;

// Fine (flux) vertex → the original cage vertices it interpolates, with weights.
struct Spread {
  std::vector<std::vector<std::pair<int, double>>> of;
};

// All faces' layer potentials at one point, the formulas of triangleLayers() with the work
// shared between faces: |v − η| once per vertex and the edge integrals L_e = ∫_e dℓ/r (the same
// for both faces of an edge) once per edge: about half the cost of calling it per face.
class CageLayers {
 public:
  CageLayers(const th::MatX3d& V, const th::MatX3i& F, const std::vector<TriangleGeometry>& T)
      : m_V(V), m_F(F), m_T(T), m_faceEdge(static_cast<size_t>(F.rows())) {
    std::map<std::pair<int, int>, int> id;
    for (Eigen::Index g = 0; g < F.rows(); ++g)
      for (int e = 0; e < 3; ++e) {
        const int a = F(g, e), b = F(g, (e + 1) % 3);
        auto [it, inserted] =
            id.try_emplace({std::min(a, b), std::max(a, b)}, static_cast<int>(m_edges.size()));
        if (inserted) {
          m_edges.push_back({a, b});
          const Eigen::Vector3d d = V.row(b) - V.row(a);
          m_length.push_back(d.norm());
          m_direction.push_back(d / m_length.back());
        }
        m_faceEdge[static_cast<size_t>(g)][e] = it->second;
      }
  }

  struct Scratch {
    std::vector<Eigen::Vector3d> a;  // v − η per vertex
    std::vector<double> R, L;        // |v − η| per vertex, L_e per edge
  };

  // out(g, single, dbl[3]) for every face g. selfFace ≥ 0: η lies inside that face (its double
  // layer is the principal value 0, its single layer the in-plane limit).
  template <class Out>
  void evaluate(const Eigen::Vector3d& eta, int selfFace, Scratch& s, Out&& out) const {
    constexpr double kInv4Pi = 0.25 / std::numbers::pi;
    const Eigen::Index nV = m_V.rows();
    s.a.resize(static_cast<size_t>(nV));
    s.R.resize(static_cast<size_t>(nV));
    s.L.resize(m_edges.size());
    for (Eigen::Index v = 0; v < nV; ++v) {
      s.a[static_cast<size_t>(v)] = m_V.row(v).transpose() - eta;
      s.R[static_cast<size_t>(v)] = s.a[static_cast<size_t>(v)].norm();
    }
    for (size_t e = 0; e < m_edges.size(); ++e) {
      const auto [ia, ib] = m_edges[e];
      const Eigen::Vector3d& a = s.a[static_cast<size_t>(ia)];
      const double len = m_length[e];
      const Eigen::Vector3d& t = m_direction[e];
      const double sMinus = a.dot(t), sPlus = sMinus + len;
      const double r02 = (a - sMinus * t).squaredNorm();
      const double Ra = s.R[static_cast<size_t>(ia)], Rb = s.R[static_cast<size_t>(ib)];
      if (r02 <= 1e-28 * len * len)
        s.L[e] = 0;  // η on the edge's line: every use is multiplied by a factor → 0
      else if (sMinus > 0)
        s.L[e] = std::log((Rb + sPlus) / (Ra + sMinus));
      else if (sPlus < 0)
        s.L[e] = std::log((Ra - sMinus) / (Rb - sPlus));
      else
        s.L[e] = std::log((Rb + sPlus) * (Ra - sMinus) / r02);
    }
    for (Eigen::Index g = 0; g < m_F.rows(); ++g) {
      const TriangleGeometry& T = m_T[static_cast<size_t>(g)];
      const Eigen::Vector3d& a0 = s.a[static_cast<size_t>(m_F(g, 0))];
      const Eigen::Vector3d& a1 = s.a[static_cast<size_t>(m_F(g, 1))];
      const Eigen::Vector3d& a2 = s.a[static_cast<size_t>(m_F(g, 2))];
      const double h = -a0.dot(T.n);
      const bool self = g == selfFace;
      double omega = 0;
      if (!self) {
        const double R0 = s.R[static_cast<size_t>(m_F(g, 0))],
                     R1 = s.R[static_cast<size_t>(m_F(g, 1))],
                     R2 = s.R[static_cast<size_t>(m_F(g, 2))];
        omega = 2 * std::atan2(a0.dot(a1.cross(a2)),
                               R0 * R1 * R2 + a0.dot(a1) * R2 + a0.dot(a2) * R1 + a1.dot(a2) * R0);
      }
      const Eigen::Vector3d* corner[3] = {&a0, &a1, &a2};
      double sumDL = 0;
      Eigen::Vector3d sumML = Eigen::Vector3d::Zero();
      for (int e = 0; e < 3; ++e) {
        const double L = s.L[static_cast<size_t>(m_faceEdge[static_cast<size_t>(g)][e])];
        sumDL += corner[e]->dot(T.m[e]) * L;
        sumML += L * T.m[e];
      }
      Eigen::Vector3d dbl = Eigen::Vector3d::Zero();
      if (!self)
        for (int k = 0; k < 3; ++k)  // φ_k at η' = ∇φ_k·(η − v_{k+1})
          dbl[k] =
              kInv4Pi * (-T.grad[k].dot(*corner[(k + 1) % 3]) * omega + h * T.grad[k].dot(sumML));
      out(static_cast<int>(g), kInv4Pi * (sumDL + h * omega), dbl);
    }
  }

 private:
  const th::MatX3d& m_V;
  const th::MatX3i& m_F;
  const std::vector<TriangleGeometry>& m_T;
  std::vector<std::pair<int, int>> m_edges;
  std::vector<double> m_length;
  std::vector<Eigen::Vector3d> m_direction;
  std::vector<std::array<int, 3>> m_faceEdge;
};
}  // namespace

RowMatrix boundaryHarmonicCoordinates(const th::MatX3d& cageV, const th::MatX3i& cageF,
                                      const th::MatX3d& points, const HarmonicOptions& options,
                                      HarmonicStats* statsOut, const ProgressFn& progress,
                                      const std::string& source) {
  HarmonicStats stats;
  stats.method = HarmonicMethod::Boundary;
  const auto t0 = Clock::now();
  const int nC = static_cast<int>(cageV.rows());
  if (nC < 4 || cageF.rows() < 4)
    throw std::logic_error("boundaryHarmonicCoordinates: the cage has too few faces");
  if (cageF.minCoeff() < 0 || cageF.maxCoeff() >= nC)
    throw std::logic_error("boundaryHarmonicCoordinates: cage face index out of range");
  for (Eigen::Index f = 0; f < cageF.rows(); ++f)
    if (isDegenerateTriangle(cageV.row(cageF(f, 0)).transpose(), cageV.row(cageF(f, 1)).transpose(),
                             cageV.row(cageF(f, 2)).transpose()))
      throw th::InputError(source, 0,
                           "cage triangle " + std::to_string(f) +
                               " is degenerate: the boundary method needs every cage triangle "
                               "to have an area");

  // The flux mesh: the cage, or its midpoint subdivision (the data stay P1 on the cage's faces).
  th::MatX3d V = cageV;
  th::MatX3i F = cageF;
  Spread spread;
  spread.of.resize(static_cast<size_t>(nC));
  if (options.fluxSubdivisions > 0) {
    const Subdivision s = subdivideMidpoint(cageF, nC, options.fluxSubdivisions);
    F = s.F;
    V = s.S * cageV;
    spread.of.assign(static_cast<size_t>(s.S.rows()), {});
    for (Eigen::Index r = 0; r < s.S.rows(); ++r)
      for (int c = 0; c < nC; ++c)
        if (s.S(r, c) != 0) spread.of[static_cast<size_t>(r)].emplace_back(c, s.S(r, c));
  } else {
    for (int i = 0; i < nC; ++i) spread.of[static_cast<size_t>(i)].emplace_back(i, 1.0);
  }
  const int nF = static_cast<int>(F.rows());
  const bool direct = options.fluxSubdivisions <= 0;  // flux faces = cage faces
  stats.fluxUnknowns = nF;
  std::vector<TriangleGeometry> T;
  T.reserve(static_cast<size_t>(nF));
  for (int f = 0; f < nF; ++f)
    T.push_back(triangleGeometry(V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(),
                                 V.row(F(f, 2)).transpose()));

  const CageLayers layers(V, F, T);

  // Collocation rows. Row f of the single-layer matrix is stored as column f of `At` (so At is
  // the transpose, factorised as is and solved with trans = 'T'); the right-hand sides R go
  // row-major first, one row per collocation point, then column-major for LAPACK.
  Eigen::MatrixXd At(nF, nF);
  RowMatrix R = RowMatrix::Zero(nF, nC);
  parallelFor(nF, [&](long long ff) {
    const int f = static_cast<int>(ff);
    const Eigen::Vector3d c = (T[ff].v[0] + T[ff].v[1] + T[ff].v[2]) / 3.0;
    double* a = At.col(f).data();
    auto r = R.row(f);
    CageLayers::Scratch scratch;
    layers.evaluate(c, f, scratch, [&](int g, double single, const Eigen::Vector3d& dbl) {
      a[g] = single;
      for (int k = 0; k < 3; ++k)
        for (const auto& [col, w] : spread.of[static_cast<size_t>(F(g, k))]) r[col] -= w * dbl[k];
    });
    for (int k = 0; k < 3; ++k)  // ½ u(c_f): the hat functions are ⅓ at the centroid
      for (const auto& [col, w] : spread.of[static_cast<size_t>(F(f, k))]) r[col] += w / 6.0;
  });
  Eigen::MatrixXd sigma = R;  // column-major copy: #F × #C
  R.resize(0, 0);
  stats.collocationPoints = nF;
  stats.assembleSeconds = th::secondsSince(t0);
  if (progress) progress(1, 3);

  const auto t1 = Clock::now();
  std::vector<int> ipiv(static_cast<size_t>(nF));
  int info = 0;
  dgetrf_(&nF, &nF, At.data(), &nF, ipiv.data(), &info);
  // info < 0 is a bad argument (a bug); info > 0 a singular matrix, which only a cage that
  // nearly touches itself gives.
  if (info < 0) throw std::logic_error("dgetrf: argument " + std::to_string(-info) + " is bad");
  if (info > 0)
    throw th::InputError(source, 0,
                         "the cage's single-layer collocation matrix is singular (LU pivot " +
                             std::to_string(info) + "): the cage nearly touches itself");
  const char trans = 'T';
  dgetrs_(&trans, &nF, &nC, At.data(), &nF, ipiv.data(), sigma.data(), &nF, &info, 1);
  if (info != 0) throw std::logic_error("dgetrs: argument " + std::to_string(-info) + " is bad");
  if (!sigma.allFinite())
    throw th::InputError(source, 0,
                         "the single-layer solve gave non-finite fluxes: the cage is too "
                         "ill-conditioned for the boundary method");
  At.resize(0, 0);
  stats.factorSeconds = th::secondsSince(t1);
  if (progress) progress(2, 3);

  // H = Φ + Ψ·Σ by blocks of points; Ψ's block is row-major (= column-major Ψᵀ for BLAS).
  const auto t2 = Clock::now();
  const int np = static_cast<int>(points.rows());
  RowMatrix H = RowMatrix::Zero(np, nC);
  const int block = std::max(1, options.blockSize);
  RowMatrix psi(std::min(block, std::max(np, 1)), nF);
  std::vector<double> winding(static_cast<size_t>(np), 0.0);
  for (int r0 = 0; r0 < np; r0 += block) {
    const int bn = std::min(block, np - r0);
    parallelFor(bn, [&](long long bb) {
      const int row = r0 + static_cast<int>(bb);
      const Eigen::Vector3d eta = points.row(row).transpose();
      auto h = H.row(row);
      double* s = psi.row(bb).data();
      double w = 0;
      CageLayers::Scratch scratch;
      layers.evaluate(eta, -1, scratch, [&](int g, double single, const Eigen::Vector3d& dbl) {
        s[g] = single;
        w += dbl.sum();
        if (direct) {
          for (int k = 0; k < 3; ++k) h[F(g, k)] += dbl[k];
        } else {
          for (int k = 0; k < 3; ++k)
            for (const auto& [col, wt] : spread.of[static_cast<size_t>(F(g, k))])
              h[col] += wt * dbl[k];
        }
      });
      winding[static_cast<size_t>(row)] = w;
    });
    const double one = 1.0;
    const char tr = 'T', nt = 'N';
    dgemm_(&tr, &nt, &nC, &bn, &nF, &one, sigma.data(), &nF, psi.data(), &nF, &one,
           H.row(r0).data(), &nC, 1, 1);
  }
  for (int r = 0; r < np; ++r)
    if (!(winding[static_cast<size_t>(r)] > 0.5))
      throw std::logic_error("boundaryHarmonicCoordinates: point " + std::to_string(r) +
                             " lies outside the cage");
  stats.minWinding = np ? *std::min_element(winding.begin(), winding.end()) : 0.0;
  stats.solveSeconds = th::secondsSince(t2);
  if (progress) progress(3, 3);
  if (statsOut) *statsOut = stats;
  return H;
}

}  // namespace calibrate
