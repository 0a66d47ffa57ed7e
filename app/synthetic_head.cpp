#include "synthetic_head.h"

#include <cmath>
#include <map>
#include <vector>

namespace app {

th::MatX3d warpHead(const th::MatX3d& V, double strength) {
  const th::Aabb box = th::boundingBox(V);
  const Eigen::Vector3d c = box.center(), e = box.extent();
  const double s = strength;
  const Eigen::Vector3d scale(1 + 0.07 * s, 1 - 0.04 * s, 1 + 0.05 * s);
  struct Bump {
    Eigen::Vector3d center;  // in box-normalised coordinates, [-0.5, 0.5]^3
    double radius;           // same units
    Eigen::Vector3d push;    // displacement at the centre, same units
  };
  // Positions relative to a head looking along +z, +y up, +x the face's left.
  const Bump bumps[] = {
      {{0.35, -0.25, 0.1}, 0.22, {0.03, 0, 0}},       // jaw widens (left)
      {{-0.35, -0.25, 0.1}, 0.22, {-0.03, 0, 0}},     // jaw widens (right)
      {{0.0, 0.02, 0.5}, 0.12, {0, -0.01, 0.025}},    // longer nose
      {{0.25, -0.05, 0.35}, 0.15, {0.015, 0, 0.01}},  // fuller cheeks
      {{-0.25, -0.05, 0.35}, 0.15, {-0.015, 0, 0.01}},
      {{0.0, 0.5, -0.1}, 0.35, {0, 0.03, -0.01}},  // higher cranium
  };
  th::MatX3d out(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d p = V.row(i).transpose();
    const Eigen::Vector3d u = (p - c).cwiseQuotient(e);  // normalised
    Eigen::Vector3d q = scale.cwiseProduct(u);
    for (const Bump& b : bumps) {
      const double g = std::exp(-(u - b.center).squaredNorm() / (b.radius * b.radius));
      q += s * g * b.push;
    }
    out.row(i) = (c + q.cwiseProduct(e)).transpose();
  }
  return out;
}

th::Mesh retriangulate(const th::Mesh& mesh) {
  std::vector<Eigen::Vector3d> v;
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) v.push_back(mesh.V.row(i).transpose());
  std::map<std::pair<int, int>, int> midpoint;
  auto mid = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto it = midpoint.find(key);
    if (it != midpoint.end()) return it->second;
    v.push_back(0.5 * (v[static_cast<size_t>(a)] + v[static_cast<size_t>(b)]));
    return midpoint[key] = static_cast<int>(v.size()) - 1;
  };
  std::vector<Eigen::Vector3i> f;
  for (Eigen::Index t = 0; t < mesh.F.rows(); ++t) {
    const int a = mesh.F(t, 0), b = mesh.F(t, 1), c = mesh.F(t, 2);
    const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    f.emplace_back(a, ab, ca);
    f.emplace_back(ab, b, bc);
    f.emplace_back(ca, bc, c);
    f.emplace_back(ab, bc, ca);
  }
  // Slide each vertex into its first incident (fine) triangle.
  std::vector<int> firstFace(v.size(), -1);
  for (size_t t = 0; t < f.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (firstFace[static_cast<size_t>(f[t][k])] < 0)
        firstFace[static_cast<size_t>(f[t][k])] = static_cast<int>(t);
  th::Mesh out;
  out.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) {
    Eigen::Vector3d p = v[i];
    if (firstFace[i] >= 0) {
      const Eigen::Vector3i& tri = f[static_cast<size_t>(firstFace[i])];
      Eigen::Vector3d q = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k)
        q += (tri[k] == static_cast<int>(i) ? 0.6 : 0.2) * v[static_cast<size_t>(tri[k])];
      p = q;
    }
    out.V.row(static_cast<Eigen::Index>(i)) = p.transpose();
  }
  out.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t t = 0; t < f.size(); ++t) out.F.row(static_cast<Eigen::Index>(t)) = f[t].transpose();
  return out;
}

}  // namespace app
