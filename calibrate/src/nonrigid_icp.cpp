#include "calibrate/nonrigid_icp.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "calibrate/parallel.h"

namespace calibrate {
namespace {

constexpr int kMaxNodes = 4;  // vertexNodes is clamped to this

struct VertexNodes {
  std::array<int, kMaxNodes> node{};
  std::array<double, kMaxNodes> weight{};
  int count = 0;
};

// A data pair: the point x + Σ w·d (rest x, node weights) should reach p along n.
struct Pair {
  std::array<int, 3 * kMaxNodes> node{};
  std::array<double, 3 * kMaxNodes> weight{};
  int count = 0;
  Eigen::Vector3d rest = Eigen::Vector3d::Zero(), target = Eigen::Vector3d::Zero(),
                  normal = Eigen::Vector3d::Zero();
  double distance = 0, scale = 1;
  bool ok = false;
};

void addWeighted(Pair& p, const VertexNodes& vn, double w) {
  for (int k = 0; k < vn.count; ++k) {
    int slot = 0;
    while (slot < p.count && p.node[static_cast<size_t>(slot)] != vn.node[static_cast<size_t>(k)])
      ++slot;
    if (slot == p.count) {
      p.node[static_cast<size_t>(slot)] = vn.node[static_cast<size_t>(k)];
      p.weight[static_cast<size_t>(slot)] = 0;
      ++p.count;
    }
    p.weight[static_cast<size_t>(slot)] += w * vn.weight[static_cast<size_t>(k)];
  }
}

std::vector<int> farthestPoints(const th::MatX3d& V, const std::vector<int>& pool, int count) {
  std::vector<int> chosen;
  if (pool.empty()) return chosen;
  std::vector<double> d(pool.size(), std::numeric_limits<double>::infinity());
  // Start from the pool's first vertex: deterministic; later picks do not depend on it much.
  size_t next = 0;
  for (int c = 0; c < count && c < static_cast<int>(pool.size()); ++c) {
    chosen.push_back(pool[next]);
    const Eigen::Vector3d q = V.row(pool[next]).transpose();
    double far = -1;
    for (size_t i = 0; i < pool.size(); ++i) {
      d[i] = std::min(d[i], (V.row(pool[i]).transpose() - q).squaredNorm());
      if (d[i] > far) far = d[i], next = i;
    }
  }
  return chosen;
}

// Drops pairs beyond factor × the median distance of the accepted ones (and returns it).
double dropFar(std::vector<Pair>& pairs, double factor, double floor) {
  std::vector<double> d;
  for (const Pair& p : pairs)
    if (p.ok) d.push_back(p.distance);
  if (d.empty()) return 0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  const double median = d[d.size() / 2], cut = std::max(factor * median, floor);
  for (Pair& p : pairs)
    if (p.ok && p.distance > cut) p.ok = false;
  return median;
}

}  // namespace

NonrigidResult fitNonrigid(const th::MatX3d& V, const th::MatX3i& skinF, const AlignTarget& head,
                           const Similarity& toHead, const NonrigidOptions& o,
                           const std::vector<NonrigidAnchor>& anchors) {
  NonrigidResult result;
  result.V = V;
  result.Vprevious = V;
  std::vector<char> isSkin(static_cast<size_t>(V.rows()), 0);
  for (int f = 0; f < skinF.rows(); ++f)
    for (int k = 0; k < 3; ++k) isSkin[static_cast<size_t>(skinF(f, k))] = 1;
  std::vector<int> skin;
  for (int i = 0; i < V.rows(); ++i)
    if (isSkin[static_cast<size_t>(i)]) skin.push_back(i);
  if (skin.size() < 4) return result;

  const std::vector<int> nodes = farthestPoints(V, skin, o.nodes);
  const int N = static_cast<int>(nodes.size());
  const int kv = std::clamp(o.vertexNodes, 1, std::min(kMaxNodes, N - 1));
  th::MatX3d nodeP(N, 3);
  for (int j = 0; j < N; ++j) nodeP.row(j) = V.row(nodes[static_cast<size_t>(j)]);

  // Each vertex's kv nearest nodes, weights (1 − d/d_{kv+1})², normalised (Sumner et al. 2007).
  std::vector<VertexNodes> vertexNodes(static_cast<size_t>(V.rows()));
  parallelFor(V.rows(), [&](long long i) {
    std::vector<std::pair<double, int>> d(static_cast<size_t>(N));
    for (int j = 0; j < N; ++j) d[static_cast<size_t>(j)] = {(nodeP.row(j) - V.row(i)).norm(), j};
    std::partial_sort(d.begin(), d.begin() + kv + 1, d.end());
    VertexNodes& vn = vertexNodes[static_cast<size_t>(i)];
    const double dmax = std::max(d[static_cast<size_t>(kv)].first, 1e-300);
    double sum = 0;
    for (int k = 0; k < kv; ++k) {
      const double w = std::pow(1 - d[static_cast<size_t>(k)].first / dmax, 2);
      vn.node[static_cast<size_t>(k)] = d[static_cast<size_t>(k)].second;
      vn.weight[static_cast<size_t>(k)] = w;
      sum += w;
    }
    vn.count = kv;
    if (sum > 0)
      for (int k = 0; k < kv; ++k) vn.weight[static_cast<size_t>(k)] /= sum;
    else
      vn.weight.fill(1.0 / kv);
  });
  // Smoothness edges: each node to its nearest nodes, both ways.
  std::vector<std::pair<int, int>> edges;
  for (int j = 0; j < N; ++j) {
    std::vector<std::pair<double, int>> d;
    for (int l = 0; l < N; ++l)
      if (l != j) d.push_back({(nodeP.row(j) - nodeP.row(l)).squaredNorm(), l});
    const int k = std::min<int>(o.graphNeighbours, static_cast<int>(d.size()));
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    for (int m = 0; m < k; ++m) {
      const int l = d[static_cast<size_t>(m)].second;
      edges.push_back({std::min(j, l), std::max(j, l)});
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());

  // Data points: strided skin vertices; head samples seen in the generic's frame.
  std::vector<int> forward;
  const size_t stride = std::max<size_t>(1, skin.size() / std::max(o.forwardSamples, 1));
  for (size_t i = 0; i < skin.size(); i += stride) forward.push_back(skin[i]);
  const SurfaceSamples hs =
      sampleSurface(head.bvh().vertices(), head.bvh().faces(), o.backwardSamples);
  th::MatX3d hq(hs.P.rows(), 3), hn(hs.P.rows(), 3);
  for (int i = 0; i < hs.P.rows(); ++i) {
    hq.row(i) = toHead.inverse(hs.P.row(i).transpose()).transpose();
    hn.row(i) = (toHead.R.transpose() * (head.normalSign() * hs.N.row(i).transpose())).transpose();
  }

  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(N, 3);
  th::MatX3d Vd = V;
  const auto deform = [&] {
    for (int i = 0; i < V.rows(); ++i) {
      const VertexNodes& vn = vertexNodes[static_cast<size_t>(i)];
      Eigen::RowVector3d u = Eigen::RowVector3d::Zero();
      for (int k = 0; k < vn.count; ++k)
        u += vn.weight[static_cast<size_t>(k)] * D.row(vn.node[static_cast<size_t>(k)]);
      Vd.row(i) = V.row(i) + u;
    }
  };
  const double floor = 1e-3 * (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  const std::vector<double>& stiffness = o.stiffness;
  for (size_t stage = 0; stage < stiffness.size(); ++stage) {
    if (stage + 1 == stiffness.size()) result.Vprevious = Vd;
    for (int it = 0; it < o.iterationsPerStage; ++it) {
      const th::MatX3d normals = th::vertexNormals(Vd, skinF);
      std::vector<Pair> fwd(forward.size());
      parallelFor(static_cast<long long>(forward.size()), [&](long long s) {
        const int i = forward[static_cast<size_t>(s)];
        Pair& p = fwd[static_cast<size_t>(s)];
        const SurfacePoint sp = head.bvh().closest(toHead.apply(Vd.row(i).transpose()));
        if (sp.face < 0 || head.onBoundary(sp)) return;
        p.normal = toHead.R.transpose() * head.normal(sp.face);
        if (p.normal.dot(normals.row(i).transpose()) < o.normalAgreement) return;
        p.target = toHead.inverse(sp.point);
        p.rest = V.row(i).transpose();
        p.distance = (p.target - Vd.row(i).transpose()).norm();
        addWeighted(p, vertexNodes[static_cast<size_t>(i)], 1);
        p.ok = true;
      });
      std::vector<Pair> bwd(o.backwardWeight > 0 ? static_cast<size_t>(hq.rows()) : 0);
      std::optional<AlignTarget> deformedSkin;  // built only when head→generic pairs count
      if (!bwd.empty()) deformedSkin.emplace(Vd, skinF);
      const AlignTarget* deformed = deformedSkin ? &*deformedSkin : nullptr;
      parallelFor(static_cast<long long>(bwd.size()), [&](long long s) {
        Pair& p = bwd[static_cast<size_t>(s)];
        const SurfacePoint sp = deformed->bvh().closest(hq.row(s).transpose());
        if (sp.face < 0 || deformed->onBoundary(sp)) return;
        p.normal = hn.row(s).transpose();
        if (p.normal.dot(deformed->normal(sp.face)) < o.normalAgreement) return;
        p.target = hq.row(s).transpose();
        p.rest.setZero();
        for (int k = 0; k < 3; ++k) {
          const int v = skinF(sp.face, k);
          p.rest += sp.barycentric[k] * V.row(v).transpose();
          addWeighted(p, vertexNodes[static_cast<size_t>(v)], sp.barycentric[k]);
        }
        p.distance = sp.distance;
        p.ok = true;
      });
      result.residual = dropFar(fwd, o.outlierFactor, floor);
      dropFar(bwd, o.outlierFactor, floor);
      long long nf = 0, nb = 0;
      for (const Pair& p : fwd) nf += p.ok;
      for (const Pair& p : bwd) nb += p.ok;
      if (nf == 0) break;
      const double wb = nb > 0 ? o.backwardWeight * static_cast<double>(nf) / nb : 0;

      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * N, 3 * N);
      Eigen::VectorXd b = Eigen::VectorXd::Zero(3 * N);
      const auto accumulate = [&](const Pair& p, double w) {
        if (!p.ok) return;
        const Eigen::Vector3d r = p.target - p.rest;
        const double rn = p.normal.dot(r);
        for (int a = 0; a < p.count; ++a) {
          const int ja = p.node[static_cast<size_t>(a)];
          const double wa = p.weight[static_cast<size_t>(a)];
          for (int c = 0; c < p.count; ++c) {
            const int jc = p.node[static_cast<size_t>(c)];
            const double ww = w * wa * p.weight[static_cast<size_t>(c)];
            A.block<3, 3>(3 * ja, 3 * jc) += ww * (p.normal * p.normal.transpose() +
                                                   o.pointToPoint * Eigen::Matrix3d::Identity());
          }
          b.segment<3>(3 * ja) += w * wa * (rn * p.normal + o.pointToPoint * r);
        }
      };
      for (const Pair& p : fwd) accumulate(p, 1);
      for (const Pair& p : bwd) accumulate(p, wb);
      if (!anchors.empty()) {
        const double wa = o.anchorWeight * static_cast<double>(nf) / anchors.size();
        for (const NonrigidAnchor& a : anchors) {
          const VertexNodes& vn = vertexNodes[static_cast<size_t>(a.vertex)];
          const Eigen::Vector3d r = a.target - V.row(a.vertex).transpose();
          for (int k = 0; k < vn.count; ++k) {
            const int jk = vn.node[static_cast<size_t>(k)];
            const double wk = vn.weight[static_cast<size_t>(k)];
            for (int l = 0; l < vn.count; ++l)
              A.block<3, 3>(3 * jk, 3 * vn.node[static_cast<size_t>(l)]) +=
                  wa * wk * vn.weight[static_cast<size_t>(l)] * Eigen::Matrix3d::Identity();
            b.segment<3>(3 * jk) += wa * wk * r;
          }
        }
      }
      const double lambda = stiffness[stage] * static_cast<double>(nf) / N;
      for (const auto& [j, l] : edges)
        for (int a = 0; a < 3; ++a) {
          A(3 * j + a, 3 * j + a) += lambda;
          A(3 * l + a, 3 * l + a) += lambda;
          A(3 * j + a, 3 * l + a) -= lambda;
          A(3 * l + a, 3 * j + a) -= lambda;
        }
      // A node no pair reaches is held by its neighbours; the tiny ridge keeps A definite
      // where a group of nodes has neither.
      A.diagonal().array() += 1e-6 * lambda;
      const Eigen::VectorXd x = A.ldlt().solve(b);
      if (!x.allFinite()) break;
      for (int j = 0; j < N; ++j) D.row(j) = x.segment<3>(3 * j).transpose();
      deform();
      ++result.iterations;
    }
  }
  result.V = Vd;
  return result;
}

}  // namespace calibrate
