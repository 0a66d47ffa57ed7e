#pragma once
// Closed-form Laplace layer potentials of one planar triangle, the building blocks of the
// boundary-element harmonic coordinates (boundary_harmonic.h). With G(ξ, η) = 1/(4π|ξ − η|) and
// the triangle's unit normal n (counter-clockwise corners v0, v1, v2):
//   single(η)  = ∫_T G(ξ, η) dξ                               (constant density)
//   dbl_k(η)   = ∫_T φ_k(ξ) n·(ξ − η) / (4π|ξ − η|³) dξ       (hat function φ_k of corner k)
// The same integrals as the 3D Green coordinates of Lipman, Levin & Cohen-Or 2008, derived here
// from the plane's divergence theorem: with h the signed height of η over the plane, η' its
// foot, Ω the signed solid angle (Van Oosterom & Strackee; positive seen from below) and
// L_e = ∫_e dℓ/|ξ − η| per edge,
//   ∫_T 1/r = Σ_e d_e L_e + h Ω,   ∫_T φ_k n·(ξ−η)/r³ = φ_k(η') Ω + h ∇φ_k · Σ_e m_e L_e,
// d_e the in-plane distance of η' to edge e (positive inside), m_e its outward edge normal.
// Exact at any distance, including points on or next to the triangle (no quadrature).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace calibrate {

struct TriangleGeometry {
  Eigen::Vector3d v[3];
  Eigen::Vector3d n;        // unit normal (right-hand rule on v0, v1, v2)
  Eigen::Vector3d t[3];     // unit direction of edge e = v_e → v_{e+1}
  Eigen::Vector3d m[3];     // outward in-plane normal of edge e
  double length[3] = {};    // edge lengths
  Eigen::Vector3d grad[3];  // in-plane gradient of the hat function φ_k
  double area = 0;
};

// True when the triangle's area is zero to round-off (relative to its longest edge squared).
bool isDegenerateTriangle(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                          const Eigen::Vector3d& v2);

// Precondition: !isDegenerateTriangle(v0, v1, v2) (std::logic_error otherwise).
TriangleGeometry triangleGeometry(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                  const Eigen::Vector3d& v2);

struct TriangleLayers {
  double single = 0;                              // ∫_T G
  Eigen::Vector3d dbl = Eigen::Vector3d::Zero();  // double layer of φ_0, φ_1, φ_2
};

// selfTerm: η is a point inside T itself (collocation); the double layer is then its principal
// value (0: the kernel vanishes in the plane) and the single layer its finite limit.
// Inline: it is the inner loop of the boundary method (#points × #faces calls).
inline TriangleLayers triangleLayers(const TriangleGeometry& T, const Eigen::Vector3d& eta,
                                     bool selfTerm = false) {
  constexpr double kInv4Pi = 0.25 / std::numbers::pi;
  Eigen::Vector3d a[3];
  double R[3];
  for (int k = 0; k < 3; ++k) {
    a[k] = T.v[k] - eta;
    R[k] = a[k].norm();
  }
  const double h = -a[0].dot(T.n);  // height of η over the plane
  // Signed solid angle: positive when η sees the triangle from below (the cage's inside).
  double omega = 0;
  if (!selfTerm) {
    const double num = a[0].dot(a[1].cross(a[2]));
    const double den =
        R[0] * R[1] * R[2] + a[0].dot(a[1]) * R[2] + a[0].dot(a[2]) * R[1] + a[1].dot(a[2]) * R[0];
    omega = 2 * std::atan2(num, den);
  }
  double sumDL = 0;
  Eigen::Vector3d sumML = Eigen::Vector3d::Zero();
  const double h2 = h * h;
  for (int e = 0; e < 3; ++e) {
    const int f = (e + 1) % 3;
    const double sMinus = a[e].dot(T.t[e]), sPlus = sMinus + T.length[e];
    const double d = a[e].dot(T.m[e]);  // (v_e − η')·m_e: positive when η' is inside
    const double r02 = d * d + h2;
    // L_e = ln((R⁺ + s⁺)/(R⁻ + s⁻)), in the form without cancellation for each case.
    if (r02 <= 1e-28 * T.length[e] * T.length[e]) continue;  // η on the edge's line: d·L, h·L → 0
    double L;
    if (sMinus > 0)
      L = std::log((R[f] + sPlus) / (R[e] + sMinus));
    else if (sPlus < 0)
      L = std::log((R[e] - sMinus) / (R[f] - sPlus));
    else
      L = std::log((R[f] + sPlus) * (R[e] - sMinus) / r02);
    sumDL += d * L;
    sumML += L * T.m[e];
  }
  TriangleLayers out;
  out.single = kInv4Pi * (sumDL + h * omega);
  if (!selfTerm)
    for (int k = 0; k < 3; ++k) {
      const double phiFoot = T.grad[k].dot(eta - T.v[(k + 1) % 3]);  // φ_k at η' (grad ⊥ n)
      out.dbl[k] = kInv4Pi * (phiFoot * omega + h * T.grad[k].dot(sumML));
    }
  return out;
}

}  // namespace calibrate
