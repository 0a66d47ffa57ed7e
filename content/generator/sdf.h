#pragma once
// Signed-distance building blocks for the procedural head (units: cm, the MPEG-4 neutral
// frame: +y up, +z out of the face, +x the face's own left). Negative inside.
// The primitives are exact or close lower bounds; the smooth booleans follow the usual
// polynomial smooth-min, so the field stays Lipschitz ≈ 1 and Newton projection converges.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace content {

using Vec3 = Eigen::Vector3d;

inline double smin(double a, double b, double k) {
  if (k <= 0) return std::min(a, b);
  const double h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
  return b + (a - b) * h - k * h * (1 - h);
}
// Smooth subtraction: a minus b.
inline double ssub(double a, double b, double k) {
  return -smin(-a, b, k);
}
inline double sint(double a, double b, double k) {
  return -smin(-a, -b, k);
}

inline double sphere(const Vec3& p, const Vec3& c, double r) {
  return (p - c).norm() - r;
}

// Ellipsoid (Quílez's bound: k0·(k0−1)/k1).
inline double ellipsoid(const Vec3& p, const Vec3& c, const Vec3& r) {
  const Vec3 q = p - c;
  const double k0 = q.cwiseQuotient(r).norm();
  const double k1 = q.cwiseQuotient(r.cwiseProduct(r)).norm();
  if (k1 < 1e-12) return -r.minCoeff();
  return k0 * (k0 - 1.0) / k1;
}

// Capsule from a to b with radii ra at a and rb at b (a "round cone", linear radius).
inline double roundCone(const Vec3& p, const Vec3& a, const Vec3& b, double ra, double rb) {
  const Vec3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm() - (ra + t * (rb - ra));
}

inline double capsule(const Vec3& p, const Vec3& a, const Vec3& b, double r) {
  return roundCone(p, a, b, r, r);
}

// Axis-aligned rounded box centred at c with half extents h and corner radius rr.
inline double roundBox(const Vec3& p, const Vec3& c, const Vec3& h, double rr) {
  const Vec3 q = (p - c).cwiseAbs() - h + Vec3::Constant(rr);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - rr;
}

}  // namespace content
