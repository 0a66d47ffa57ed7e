#include "calibrate/triangle_bvh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include "common/point_triangle.h"

namespace calibrate {
namespace {
constexpr int kLeafSize = 4;

double boxDistanceSquared(const Eigen::Vector3d& q, const Eigen::Vector3d& lo,
                          const Eigen::Vector3d& hi) {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double e = std::max({lo[k] - q[k], 0.0, q[k] - hi[k]});
    d2 += e * e;
  }
  return d2;
}

// Slab test; returns false when the ray misses the box within [t0, t1].
bool rayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& invD, const Eigen::Vector3d& lo,
            const Eigen::Vector3d& hi, double t0, double t1) {
  for (int k = 0; k < 3; ++k) {
    double a = (lo[k] - o[k]) * invD[k], b = (hi[k] - o[k]) * invD[k];
    if (std::isnan(a) || std::isnan(b)) {  // direction 0 on this axis and origin on a slab face
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}
}  // namespace

Eigen::Vector3d barycentricOf(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d v0 = b - a, v1 = c - a, v2 = p - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0),
               d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  if (!(std::abs(den) > 0)) return {1, 0, 0};
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return {1 - v - w, v, w};
}

TriangleBvh::TriangleBvh(const th::MatX3d& V, const th::MatX3i& F) : m_V(V), m_F(F) {
  const int n = static_cast<int>(F.rows());
  m_order.resize(static_cast<size_t>(n));
  m_centroid.resize(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f) {
    m_order[static_cast<size_t>(f)] = f;
    m_centroid[static_cast<size_t>(f)] =
        (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
  }
  m_nodes.reserve(static_cast<size_t>(2 * n / kLeafSize + 2));
  if (n > 0) build(0, n);
}

int TriangleBvh::build(int first, int count) {
  const int index = static_cast<int>(m_nodes.size());
  m_nodes.push_back({});
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int i = first; i < first + count; ++i)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = m_V.row(m_F(m_order[static_cast<size_t>(i)], k)).transpose();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  m_nodes[static_cast<size_t>(index)].lo = lo;
  m_nodes[static_cast<size_t>(index)].hi = hi;
  if (count <= kLeafSize) {
    m_nodes[static_cast<size_t>(index)].first = first;
    m_nodes[static_cast<size_t>(index)].count = count;
    return index;
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int mid = first + count / 2;
  std::nth_element(m_order.begin() + first, m_order.begin() + mid, m_order.begin() + first + count,
                   [&](int a, int b) {
                     return m_centroid[static_cast<size_t>(a)][axis] <
                            m_centroid[static_cast<size_t>(b)][axis];
                   });
  const int left = build(first, mid - first);
  const int right = build(mid, first + count - mid);
  m_nodes[static_cast<size_t>(index)].left = left;
  m_nodes[static_cast<size_t>(index)].right = right;
  return index;
}

void TriangleBvh::refit() {
  // Children are stored after their parent: back to front, every child is done before it.
  for (size_t i = m_nodes.size(); i-- > 0;) {
    Node& n = m_nodes[i];
    if (n.left < 0) {
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
      Eigen::Vector3d hi = -lo;
      for (int j = n.first; j < n.first + n.count; ++j)
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector3d p = m_V.row(m_F(m_order[static_cast<size_t>(j)], k)).transpose();
          lo = lo.cwiseMin(p);
          hi = hi.cwiseMax(p);
        }
      n.lo = lo;
      n.hi = hi;
    } else {
      const Node& a = m_nodes[static_cast<size_t>(n.left)];
      const Node& b = m_nodes[static_cast<size_t>(n.right)];
      n.lo = a.lo.cwiseMin(b.lo);
      n.hi = a.hi.cwiseMax(b.hi);
    }
  }
}

SurfacePoint TriangleBvh::closest(const Eigen::Vector3d& q, int hintFace) const {
  SurfacePoint best;
  double best2 = std::numeric_limits<double>::infinity();
  if (m_nodes.empty()) {
    best.distance = best2;
    return best;
  }
  const auto consider = [&](int f) {
    Eigen::Vector3d c;
    const double d2 = th::pointTriangleDistanceSquared(q, m_V.row(m_F(f, 0)), m_V.row(m_F(f, 1)),
                                                       m_V.row(m_F(f, 2)), &c);
    if (d2 < best2) {
      best2 = d2;
      best.face = f;
      best.point = c;
    }
  };
  // The hint's distance bounds the search from the start, so most boxes are skipped.
  if (hintFace >= 0 && hintFace < m_F.rows()) consider(hintFace);
  // Median splits keep the depth ≤ 31 (counts are int), and a pop pushes at most two: a fixed
  // stack suffices and a query allocates nothing.
  std::array<int, 80> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = m_nodes[static_cast<size_t>(stack[static_cast<size_t>(--top)])];
    if (boxDistanceSquared(q, node.lo, node.hi) >= best2) continue;
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i)
        consider(m_order[static_cast<size_t>(i)]);
      continue;
    }
    const Node& l = m_nodes[static_cast<size_t>(node.left)];
    const Node& r = m_nodes[static_cast<size_t>(node.right)];
    const double dl = boxDistanceSquared(q, l.lo, l.hi), dr = boxDistanceSquared(q, r.lo, r.hi);
    // Visit the nearer child first (pushed last).
    assert(top + 2 <= static_cast<int>(stack.size()));
    if (dl < dr) {
      stack[static_cast<size_t>(top++)] = node.right;
      stack[static_cast<size_t>(top++)] = node.left;
    } else {
      stack[static_cast<size_t>(top++)] = node.left;
      stack[static_cast<size_t>(top++)] = node.right;
    }
  }
  best.distance = std::sqrt(best2);
  if (best.face >= 0)
    best.barycentric = barycentricOf(best.point, m_V.row(m_F(best.face, 0)),
                                     m_V.row(m_F(best.face, 1)), m_V.row(m_F(best.face, 2)));
  return best;
}

std::vector<RayHit> TriangleBvh::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                           double tMin, double tMax, double edgeTolerance) const {
  std::vector<RayHit> hits;
  if (m_nodes.empty()) return hits;
  const Eigen::Vector3d invD = d.cwiseInverse();
  std::vector<int> stack{0};
  stack.reserve(64);
  while (!stack.empty()) {
    const Node& node = m_nodes[static_cast<size_t>(stack.back())];
    stack.pop_back();
    if (!rayBox(o, invD, node.lo, node.hi, tMin, tMax)) continue;
    if (node.left >= 0) {
      stack.push_back(node.left);
      stack.push_back(node.right);
      continue;
    }
    for (int i = node.first; i < node.first + node.count; ++i) {
      const int f = m_order[static_cast<size_t>(i)];
      // Möller–Trumbore, two-sided.
      const Eigen::Vector3d a = m_V.row(m_F(f, 0)), b = m_V.row(m_F(f, 1)), c = m_V.row(m_F(f, 2));
      const Eigen::Vector3d e1 = b - a, e2 = c - a;
      const Eigen::Vector3d p = d.cross(e2);
      const double det = e1.dot(p);
      const double scale = e1.norm() * e2.norm() * d.norm();
      if (!(std::abs(det) > 1e-14 * scale)) continue;
      const double inv = 1.0 / det;
      const Eigen::Vector3d s = o - a;
      const double u = s.dot(p) * inv;
      const double tol = edgeTolerance;
      if (u < -tol || u > 1 + tol) continue;
      const Eigen::Vector3d qv = s.cross(e1);
      const double v = d.dot(qv) * inv;
      if (v < -tol || u + v > 1 + tol) continue;
      const double t = e2.dot(qv) * inv;
      if (t < tMin || t > tMax) continue;
      hits.push_back({t, f, {1 - u - v, u, v}, d.dot(e1.cross(e2)) > 0 ? 1.0 : -1.0});
    }
  }
  std::sort(hits.begin(), hits.end(), [](const RayHit& x, const RayHit& y) { return x.t < y.t; });
  return hits;
}

}  // namespace calibrate
