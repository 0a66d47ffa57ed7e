#include "build_surfaces.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "head_sculpt.h"
#include "mesher.h"

namespace content {

th::Mesh buildSkin(double gridStep) {
  const Field f = [](const Vec3& p) { return skinSdf(p); };
  th::Mesh m = surfaceNets(f, Vec3(-9.2, -13.1, -11.0), Vec3(9.2, 13.2, 12.2), gridStep);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    Vec3 p = m.V.row(i).transpose();
    projectToSurface(f, p, 4, 0.9 * gridStep);  // within its cell, or not at all
    m.V.row(i) = p.transpose();
  }
  const Field target = [](const Vec3& p) { return targetEdgeLength(p); };
  adaptiveDecimate(m, f, target, 0.75);
  relaxTangential(m, f, 4);
  return m;
}

th::Mesh buildSmallPart(double (*sdf)(const Eigen::Vector3d&), const Eigen::Vector3d& lo,
                        const Eigen::Vector3d& hi, double gridStep, double edgeLength) {
  const Field f = [sdf](const Vec3& p) { return sdf(p); };
  th::Mesh m = surfaceNets(f, lo, hi, gridStep);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    Vec3 p = m.V.row(i).transpose();
    projectToSurface(f, p, 4, 0.9 * gridStep);  // within its cell, or not at all
    m.V.row(i) = p.transpose();
  }
  const Field target = [edgeLength](const Vec3&) { return edgeLength; };
  adaptiveDecimate(m, f, target, 0.75);
  relaxTangential(m, f, 3);
  return m;
}

th::Mesh buildEyeball(const Eigen::Vector3d& centre, double radius, int rings, int segments) {
  // Vertex 0 is the front pole (+z, the pupil), the last one the back pole.
  th::Mesh m;
  const int n = 2 + (rings - 1) * segments;
  m.V.resize(n, 3);
  m.V.row(0) = (centre + Eigen::Vector3d(0, 0, radius)).transpose();
  for (int r = 1; r < rings; ++r) {
    const double theta = std::numbers::pi * r / rings;  // from the front pole
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * std::numbers::pi * s / segments;
      const Eigen::Vector3d d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                              std::cos(theta));
      m.V.row(1 + (r - 1) * segments + s) = (centre + radius * d).transpose();
    }
  }
  m.V.row(n - 1) = (centre - Eigen::Vector3d(0, 0, radius)).transpose();
  std::vector<Eigen::Vector3i> faces;
  auto ring = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) faces.emplace_back(0, ring(1, s), ring(1, s + 1));
  for (int r = 1; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      faces.emplace_back(ring(r, s), ring(r + 1, s), ring(r + 1, s + 1));
      faces.emplace_back(ring(r, s), ring(r + 1, s + 1), ring(r, s + 1));
    }
  for (int s = 0; s < segments; ++s)
    faces.emplace_back(n - 1, ring(rings - 1, s + 1), ring(rings - 1, s));
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i)
    m.F.row(static_cast<Eigen::Index>(i)) = faces[i].transpose();
  // Outward orientation check: (v1 − v0) × (v2 − v0) of the first face must point to +z.
  const Eigen::Vector3d a = m.V.row(m.F(0, 0)), b = m.V.row(m.F(0, 1)), c = m.V.row(m.F(0, 2));
  if ((b - a).cross(c - a).z() < 0) m.F.col(1).swap(m.F.col(2));
  return m;
}

th::Mesh concatenate(const std::vector<Part>& parts, std::vector<int>* partOfVertex) {
  th::Mesh out;
  Eigen::Index nv = 0, nf = 0;
  for (const Part& p : parts) {
    nv += p.mesh.V.rows();
    nf += p.mesh.F.rows();
  }
  out.V.resize(nv, 3);
  out.F.resize(nf, 3);
  Eigen::Index ov = 0, of = 0;
  if (partOfVertex) partOfVertex->clear();
  for (size_t k = 0; k < parts.size(); ++k) {
    const th::Mesh& m = parts[k].mesh;
    out.V.middleRows(ov, m.V.rows()) = m.V;
    out.F.middleRows(of, m.F.rows()) = m.F.array() + static_cast<int>(ov);
    if (partOfVertex)
      partOfVertex->insert(partOfVertex->end(), static_cast<size_t>(m.V.rows()),
                           static_cast<int>(k));
    ov += m.V.rows();
    of += m.F.rows();
  }
  return out;
}

}  // namespace content
