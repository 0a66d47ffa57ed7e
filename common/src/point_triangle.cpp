#include "common/point_triangle.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace th {

double pointTriangleDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                    Eigen::Vector3d* closest) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  Eigen::Vector3d q;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    q = a;
  } else {
    const Eigen::Vector3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) {
      q = b;
    } else {
      const double vc = d1 * d4 - d3 * d2;
      if (vc <= 0 && d1 >= 0 && d3 <= 0 && (d1 - d3) != 0) {
        q = a + (d1 / (d1 - d3)) * ab;
      } else {
        const Eigen::Vector3d cp = p - c;
        const double d5 = ab.dot(cp), d6 = ac.dot(cp);
        if (d6 >= 0 && d5 <= d6) {
          q = c;
        } else {
          const double vb = d5 * d2 - d1 * d6;
          if (vb <= 0 && d2 >= 0 && d6 <= 0 && (d2 - d6) != 0) {
            q = a + (d2 / (d2 - d6)) * ac;
          } else {
            const double va = d3 * d6 - d5 * d4;
            if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0 && ((d4 - d3) + (d5 - d6)) != 0) {
              q = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
            } else {
              const double denom = va + vb + vc;
              if (denom == 0) {
                // Degenerate: nearest of the three edges.
                auto seg = [&](const Eigen::Vector3d& s, const Eigen::Vector3d& e) {
                  const Eigen::Vector3d d = e - s;
                  const double len2 = d.squaredNorm();
                  const double t = len2 > 0 ? std::clamp((p - s).dot(d) / len2, 0.0, 1.0) : 0.0;
                  return Eigen::Vector3d(s + t * d);
                };
                Eigen::Vector3d best = seg(a, b);
                for (const Eigen::Vector3d& cand : {seg(b, c), seg(c, a)})
                  if ((cand - p).squaredNorm() < (best - p).squaredNorm()) best = cand;
                q = best;
              } else {
                const double v = vb / denom, w = vc / denom;
                q = a + ab * v + ac * w;
              }
            }
          }
        }
      }
    }
  }
  if (closest) *closest = q;
  return (p - q).squaredNorm();
}

double distanceToMesh(const MatX3d& V, const MatX3i& F, const Eigen::Vector3d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const double d2 =
        pointTriangleDistanceSquared(q, V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2)));
    best = std::min(best, d2);
  }
  return std::sqrt(best);
}

}  // namespace th
