#include "mesh_checks.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <unordered_map>

namespace th::test {

namespace {

// Segment pq against triangle abc (Möller–Trumbore on the segment's parameter range).
bool segmentHitsTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                         const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = q - p, e1 = b - a, e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-14) return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = p - a;
  const double u = inv * s.dot(h);
  if (u < 0 || u > 1) return false;
  const Eigen::Vector3d qv = s.cross(e1);
  const double v = inv * d.dot(qv);
  if (v < 0 || u + v > 1) return false;
  const double t = inv * e2.dot(qv);
  return t > 0 && t < 1;
}

bool trianglesIntersect(const Eigen::Vector3d A[3], const Eigen::Vector3d B[3]) {
  for (int k = 0; k < 3; ++k) {
    if (segmentHitsTriangle(A[k], A[(k + 1) % 3], B[0], B[1], B[2])) return true;
    if (segmentHitsTriangle(B[k], B[(k + 1) % 3], A[0], A[1], A[2])) return true;
  }
  return false;
}

}  // namespace

int intersectingTrianglePairs(const MatX3d& V, const MatX3i& F,
                              std::vector<std::pair<int, int>>* pairs) {
  const Aabb box = boundingBox(V);
  double meanEdge = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) meanEdge += (V.row(F(f, 0)) - V.row(F(f, 1))).norm();
  meanEdge /= std::max<Eigen::Index>(1, F.rows());
  const double cell = 2.0 * meanEdge;
  auto key = [&](int i, int j, int k) { return (static_cast<long long>(i) * 4096 + j) * 4096 + k; };
  std::unordered_map<long long, std::vector<int>> grid;
  auto cellOf = [&](double x, double lo) { return static_cast<int>(std::floor((x - lo) / cell)); };
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    Eigen::Vector3d lo = V.row(F(f, 0)), hi = lo;
    for (int c = 1; c < 3; ++c) {
      lo = lo.cwiseMin(V.row(F(f, c)).transpose());
      hi = hi.cwiseMax(V.row(F(f, c)).transpose());
    }
    for (int i = cellOf(lo.x(), box.min.x()); i <= cellOf(hi.x(), box.min.x()); ++i)
      for (int j = cellOf(lo.y(), box.min.y()); j <= cellOf(hi.y(), box.min.y()); ++j)
        for (int k = cellOf(lo.z(), box.min.z()); k <= cellOf(hi.z(), box.min.z()); ++k)
          grid[key(i, j, k)].push_back(static_cast<int>(f));
  }
  std::vector<std::pair<int, int>> tested;
  for (auto& [k, list] : grid) {
    for (size_t x = 0; x < list.size(); ++x)
      for (size_t y = x + 1; y < list.size(); ++y) {
        const int fa = std::min(list[x], list[y]), fb = std::max(list[x], list[y]);
        bool share = false;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) share |= F(fa, a) == F(fb, b);
        if (share) continue;
        Eigen::Vector3d A[3], B[3];
        for (int c = 0; c < 3; ++c) {
          A[c] = V.row(F(fa, c));
          B[c] = V.row(F(fb, c));
        }
        if (trianglesIntersect(A, B)) tested.push_back({fa, fb});
      }
  }
  std::sort(tested.begin(), tested.end());
  tested.erase(std::unique(tested.begin(), tested.end()), tested.end());
  if (pairs) *pairs = tested;
  return static_cast<int>(tested.size());
}

std::vector<double> edgeGeodesic(const MatX3d& V, const MatX3i& F, int source) {
  const int n = static_cast<int>(V.rows());
  std::vector<std::vector<int>> adj(static_cast<size_t>(n));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      adj[static_cast<size_t>(F(f, c))].push_back(F(f, (c + 1) % 3));
      adj[static_cast<size_t>(F(f, (c + 1) % 3))].push_back(F(f, c));
    }
  std::vector<double> dist(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  dist[static_cast<size_t>(source)] = 0;
  heap.push({0, source});
  while (!heap.empty()) {
    auto [d, v] = heap.top();
    heap.pop();
    if (d > dist[static_cast<size_t>(v)]) continue;
    for (int w : adj[static_cast<size_t>(v)]) {
      const double nd = d + (V.row(v) - V.row(w)).norm();
      if (nd < dist[static_cast<size_t>(w)]) {
        dist[static_cast<size_t>(w)] = nd;
        heap.push({nd, w});
      }
    }
  }
  return dist;
}

double rayHit(const MatX3d& V, const MatX3i& F, const std::vector<int>& component, int label,
              const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (component[static_cast<size_t>(F(f, 0))] != label) continue;
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d e1 = b - a, e2 = c - a, h = dir.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-14) continue;
    const Eigen::Vector3d s = origin - a;
    const double u = s.dot(h) / det;
    if (u < 0 || u > 1) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = dir.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    const double t = e2.dot(q) / det;
    if (t > 1e-9) best = std::min(best, t);
  }
  return best;
}

double signedVolume(const MatX3d& V, const MatX3i& F, const std::vector<int>& component,
                    int label) {
  double vol = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (component[static_cast<size_t>(F(f, 0))] != label) continue;
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    vol += a.dot(b.cross(c)) / 6.0;
  }
  return vol;
}

}  // namespace th::test
