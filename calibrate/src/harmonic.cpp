#include "calibrate/harmonic.h"

#include <time.h>
#include <Eigen/SparseCore>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "calibrate/boundary_harmonic.h"
#include "calibrate/mean_value.h"
#include "calibrate/parallel.h"
#include "calibrate/triangle_bvh.h"
#include "cholmod_factor.h"
#include "common/error.h"
#include "common/stopwatch.h"

namespace calibrate {
namespace {
using th::Clock;

double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> gridHarmonicCoordinates(
    const th::MatX3d& cageV, const th::MatX3i& cageF, const th::MatX3d& points,
    const HarmonicOptions& options, HarmonicStats* statsOut, const ProgressFn& progress,
    const std::string& source) {
  HarmonicStats stats;
  const auto t0 = Clock::now();
  const double cpu0 = processCpuSeconds();
  const int m = static_cast<int>(cageV.rows());
  const th::Aabb box = th::boundingBox(cageV);
  const double h = box.extent().maxCoeff() / options.resolution;
  if (!(h > 0)) throw th::InputError(source, 0, "the cage has zero extent");
  const Eigen::Vector3d lo = box.min - Eigen::Vector3d::Constant(options.padding * h);
  int dims[3];
  for (int k = 0; k < 3; ++k)
    dims[k] = static_cast<int>(std::ceil(box.extent()[k] / h)) + 2 * options.padding + 1;
  const int nx = dims[0], ny = dims[1], nz = dims[2];
  stats.nx = nx, stats.ny = ny, stats.nz = nz, stats.cellSize = h;
  auto node = [&](int i, int j, int k) { return (static_cast<long long>(k) * ny + j) * nx + i; };
  auto pos = [&](int i, int j, int k) {
    return Eigen::Vector3d(lo + h * Eigen::Vector3d(i, j, k));
  };
  const long long total = static_cast<long long>(nx) * ny * nz;

  const TriangleBvh bvh(cageV, cageF);

  // Inside/outside by signed crossings along z columns (the cage is closed and outward-wound).
  std::vector<int> unknown(static_cast<size_t>(total), -1);
  parallelFor(static_cast<long long>(ny), [&](long long jj) {
    const int j = static_cast<int>(jj);
    for (int i = 0; i < nx; ++i) {
      // A tiny irrational shift keeps the ray off cage edges and vertices.
      const Eigen::Vector3d o = pos(i, j, 0) + Eigen::Vector3d(1.3e-9 * h, 0.7e-9 * h, -h);
      const auto hits = bvh.intersect(o, Eigen::Vector3d::UnitZ(), 0, (nz + 2) * h);
      size_t next = 0;
      int winding = 0;
      for (int k = 0; k < nz; ++k) {
        const double zk = h * (k + 1);  // node k along the ray
        while (next < hits.size() && hits[next].t <= zk)
          winding -= static_cast<int>(hits[next++].facing);
        const bool onBoundary = next < hits.size() && std::abs(hits[next].t - zk) < 1e-9 * h;
        if (winding > 0 && !onBoundary) unknown[static_cast<size_t>(node(i, j, k))] = 1;
      }
    }
  });
  int n = 0;
  for (auto& u : unknown)
    if (u > 0) u = n++;
  stats.unknowns = n;
  if (n == 0)
    throw th::InputError(source, 0, "the cage contains no grid node; raise the resolution",
                         "resolution");

  // Assemble A (n×n) and B (n×m) row by row.
  std::vector<Eigen::Triplet<double>> at, bt;
  at.reserve(static_cast<size_t>(n) * 7);
  int cutLinks = 0, fallbacks = 0;
  const int step[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int row = unknown[static_cast<size_t>(node(i, j, k))];
        if (row < 0) continue;
        double diag = 0;
        const Eigen::Vector3d p = pos(i, j, k);
        for (const auto& s : step) {
          const int qi = i + s[0], qj = j + s[1], qk = k + s[2];
          const int col =
              unknown[static_cast<size_t>(node(qi, qj, qk))];  // padding: always in range
          if (col >= 0) {
            at.emplace_back(row, col, -1.0);
            diag += 1.0;
            continue;
          }
          ++cutLinks;
          const Eigen::Vector3d d = h * Eigen::Vector3d(s[0], s[1], s[2]);
          const auto hits = bvh.intersect(p, d, 0, 1);
          int face;
          Eigen::Vector3d bary;
          double theta;
          if (!hits.empty()) {
            face = hits.front().face;
            bary = hits.front().barycentric;
            theta = hits.front().t;
          } else {
            ++fallbacks;
            const SurfacePoint sp = bvh.closest(p + d);
            face = sp.face;
            bary = sp.barycentric;
            theta = 1.0;
          }
          theta = std::max(theta, 1e-6);
          diag += 1.0 / theta;
          for (int c = 0; c < 3; ++c) bt.emplace_back(row, cageF(face, c), bary[c] / theta);
        }
        at.emplace_back(row, row, diag);
      }
  stats.cutLinks = cutLinks;
  stats.cutFallbacks = fallbacks;
  Eigen::SparseMatrix<double> A(n, n), B(n, m);
  A.setFromTriplets(at.begin(), at.end());
  B.setFromTriplets(bt.begin(), bt.end());

  // Near-cage correction (HarmonicOptions::boundaryBand): a point p closer than the band to the
  // cage also evaluates the grid at its closest cage point q, whose exact coordinates are
  // the barycentric weights φ(q) of q's triangle. The grid's error there, φ(q) − H(q), is added
  // to H(p) faded out with the distance: H(p) += s(|p − q|)·(φ(q) − H(q)). The error row sums to
  // zero and has zero linear moment (both H(q) and φ(q) are partitions of unity and linearly
  // precise), so the correction keeps partition of unity and linear precision for any s, and
  // makes the coordinates exact on the cage (s(0) = 1).
  struct NearCage {
    Eigen::Index row;  // of the query point
    double fade;       // s(|p − q|)
    SurfacePoint q;
  };
  std::vector<NearCage> nearCage;
  if (options.boundaryBand > 0) {
    // The band is a length of the cage (its mean edge), not of the grid, so that the corrected
    // coordinates are one function of the cage refined by the grid: a band in cells made
    // the 32→64 refinement change worse just inside it (measured, calibrate/README.md).
    const double band = options.boundaryBand * th::meanEdgeLength(cageV, cageF);
    std::vector<SurfacePoint> closest(static_cast<size_t>(points.rows()));
    parallelFor(static_cast<long long>(points.rows()), [&](long long r) {
      closest[static_cast<size_t>(r)] = bvh.closest(points.row(r).transpose());
    });
    for (Eigen::Index r = 0; r < points.rows(); ++r) {
      const SurfacePoint& q = closest[static_cast<size_t>(r)];
      if (q.distance >= band) continue;
      const double t = q.distance / band;
      // (1 − t)²: full at the cage, gone at the band's edge. The smoothstep (1 − t)²(1 + 2t),
      // which corrects more in the band's inner half, gave the same largest refinement change
      // but weights down to −3e-3 on the seed's generic (this: −4e-7).
      nearCage.push_back({r, (1 - t) * (1 - t), q});
    }
  }
  stats.nearCagePoints = static_cast<int>(nearCage.size());
  th::MatX3d evaluated(points.rows() + static_cast<Eigen::Index>(nearCage.size()), 3);
  evaluated.topRows(points.rows()) = points;
  for (size_t k = 0; k < nearCage.size(); ++k)
    evaluated.row(points.rows() + static_cast<Eigen::Index>(k)) = nearCage[k].q.point.transpose();

  // Trilinear rows: interior corners into E (#evaluated×n), outside corners into the MVC part.
  const Eigen::Index np = evaluated.rows();
  std::vector<Eigen::Triplet<double>> et;
  std::unordered_map<long long, int> outsideCorner;
  std::vector<long long> outsideNodes;
  std::vector<std::tuple<Eigen::Index, int, double>> outsideUse;
  for (Eigen::Index r = 0; r < np; ++r) {
    const Eigen::Vector3d g = (evaluated.row(r).transpose() - lo) / h;
    int c0[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
      c0[a] = static_cast<int>(std::floor(g[a]));
      if (c0[a] < 0 || c0[a] + 1 >= dims[a] || !std::isfinite(g[a]))
        throw std::logic_error("harmonicCoordinates: point " + std::to_string(r) +
                               " lies outside the cage's grid");
      f[a] = g[a] - c0[a];
    }
    for (int corner = 0; corner < 8; ++corner) {
      const int di = corner & 1, dj = (corner >> 1) & 1, dk = (corner >> 2) & 1;
      const double w = (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]);
      if (w == 0) continue;
      const long long id = node(c0[0] + di, c0[1] + dj, c0[2] + dk);
      const int col = unknown[static_cast<size_t>(id)];
      if (col >= 0) {
        et.emplace_back(static_cast<int>(r), col, w);
      } else {
        auto [it, inserted] = outsideCorner.try_emplace(id, static_cast<int>(outsideNodes.size()));
        if (inserted) outsideNodes.push_back(id);
        outsideUse.emplace_back(r, it->second, w);
      }
    }
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> E(np, n);
  E.setFromTriplets(et.begin(), et.end());
  stats.mvcCorners = static_cast<int>(outsideNodes.size());
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> H =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(np, m);
  {
    Eigen::MatrixXd M(outsideNodes.size(), m);
    parallelFor(static_cast<long long>(outsideNodes.size()), [&](long long o) {
      const long long id = outsideNodes[static_cast<size_t>(o)];
      const int i = static_cast<int>(id % nx), j = static_cast<int>((id / nx) % ny),
                k = static_cast<int>(id / (static_cast<long long>(nx) * ny));
      Eigen::VectorXd w;
      meanValueCoordinates(cageV, cageF, pos(i, j, k), w);
      M.row(o) = w.transpose();
    });
    for (const auto& [r, o, w] : outsideUse) H.row(r) += w * M.row(o);
  }
  stats.assembleSeconds = th::secondsSince(t0);
  const double cpu1 = processCpuSeconds();
  stats.assembleCpuSeconds = cpu1 - cpu0;

  const auto t1 = Clock::now();
  const CholmodFactor factor(A);
  stats.factorNonzeros = factor.nonzeros();
  stats.factorSeconds = th::secondsSince(t1);
  const double cpu2 = processCpuSeconds();
  stats.factorCpuSeconds = cpu2 - cpu1;

  // The right-hand sides are independent: split them into blocks and solve the blocks on all
  // cores at once against the one factor, each thread with its own CHOLMOD workspace and
  // OpenBLAS single-threaded inside (its supernodes are too small for threaded BLAS to pay:
  // measured, one solve with 2 BLAS threads is no faster than with 1).
  const auto t2 = Clock::now();
  const int threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 8);
  const bool cageSide = m <= np;  // solve for B's columns, else for Eᵀ's (A is symmetric)
  const int count = cageSide ? m : static_cast<int>(np);
  const int wanted = std::max(1, options.solveBlockSize);
  int blocks = (count + wanted - 1) / wanted;
  blocks = std::min(count, std::max(blocks, threads));
  blocks = (blocks + threads - 1) / threads * threads;  // the same number per thread
  const int bs = (count + blocks - 1) / blocks;
  blocks = (count + bs - 1) / bs;
  const Eigen::SparseMatrix<double> Et = cageSide ? Eigen::SparseMatrix<double>() : E.transpose();
  const Eigen::SparseMatrix<double, Eigen::RowMajor> Bt =
      cageSide ? Eigen::SparseMatrix<double, Eigen::RowMajor>() : B.transpose();
  std::mutex progressMutex;
  int done = 0;
  std::exception_ptr failure;
  auto solveBlock = [&](CholmodFactor::Workspace& workspace, Eigen::MatrixXd& rhs,
                        Eigen::MatrixXd& X, int b) {
    const int c0 = b * bs, cn = std::min(bs, count - c0);
    if (cageSide) {
      // H += E · A⁻¹ · B for B's columns c0..c0+cn (disjoint columns of H per block).
      rhs = B.middleCols(c0, cn);
      workspace.solve(rhs, X);
      H.middleCols(c0, cn) += E * X;
    } else {
      // H += (A⁻¹ Eᵀ)ᵀ · B for points c0..c0+cn.
      rhs = Et.middleCols(c0, cn);
      workspace.solve(rhs, X);
      H.middleRows(c0, cn) += (Bt * X).transpose();
    }
    const std::lock_guard<std::mutex> lock(progressMutex);
    ++done;
    if (progress) progress(done, blocks);
  };
  {
    const SingleThreadedBlas singleThreadedBlas;
    std::vector<std::thread> pool;
    const int used = std::min(threads, blocks);
    for (int t = 0; t < used; ++t)
      pool.emplace_back([&, t] {
        try {
          CholmodFactor::Workspace workspace(factor);
          Eigen::MatrixXd rhs, X;
          for (int b = t; b < blocks; b += used) solveBlock(workspace, rhs, X, b);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(progressMutex);
          if (!failure) failure = std::current_exception();
        }
      });
    for (auto& worker : pool) worker.join();
  }
  if (failure) std::rethrow_exception(failure);
  stats.solveSeconds = th::secondsSince(t2);
  stats.solveCpuSeconds = processCpuSeconds() - cpu2;

  for (size_t k = 0; k < nearCage.size(); ++k) {
    const NearCage& c = nearCage[k];
    const Eigen::Index qRow = points.rows() + static_cast<Eigen::Index>(k);
    H.row(c.row) -= c.fade * H.row(qRow);
    for (int v = 0; v < 3; ++v) H(c.row, cageF(c.q.face, v)) += c.fade * c.q.barycentric[v];
  }
  if (!nearCage.empty()) H.conservativeResize(points.rows(), Eigen::NoChange);
  if (statsOut) *statsOut = stats;
  return H;
}

}  // namespace

const char* harmonicMethodName(HarmonicMethod method) {
  return method == HarmonicMethod::Grid ? "grid" : "boundary";
}

Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> harmonicCoordinates(
    const th::MatX3d& cageV, const th::MatX3i& cageF, const th::MatX3d& points,
    const HarmonicOptions& options, HarmonicStats* stats, const ProgressFn& progress,
    const std::string& source) {
  if (options.method == HarmonicMethod::Boundary)
    return boundaryHarmonicCoordinates(cageV, cageF, points, options, stats, progress, source);
  return gridHarmonicCoordinates(cageV, cageF, points, options, stats, progress, source);
}

}  // namespace calibrate
