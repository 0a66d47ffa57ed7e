#include "calibrate/surface_samples.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace calibrate {

Eigen::Vector3d faceNormal(const th::MatX3d& V, const th::MatX3i& F, int f) {
  const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

SurfaceSamples sampleSurface(const th::MatX3d& V, const th::MatX3i& F, int count,
                             const std::vector<bool>* faceMask) {
  SurfaceSamples s;
  std::vector<double> cumulative(static_cast<size_t>(F.rows()), 0.0);
  double total = 0;
  for (int f = 0; f < F.rows(); ++f) {
    if (!faceMask || (*faceMask)[static_cast<size_t>(f)]) {
      const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      const double area = 0.5 * (b - a).cross(c - a).norm();
      if (std::isfinite(area)) total += area;
    }
    cumulative[static_cast<size_t>(f)] = total;
  }
  if (!(total > 0) || count <= 0) {
    s.P.resize(0, 3);
    s.N.resize(0, 3);
    return s;
  }
  s.P.resize(count, 3);
  s.N.resize(count, 3);
  s.face.resize(static_cast<size_t>(count));
  // Additive recurrences (the plastic number's inverses): stratified along the
  // cumulative area, well spread inside each triangle, and reproducible.
  const double g2 = 0.7548776662466927, g3 = 0.5698402909980532;
  for (int i = 0; i < count; ++i) {
    const double u = (i + 0.5) / count;
    const double r1 = std::fmod(0.5 + g2 * (i + 1), 1.0), r2 = std::fmod(0.5 + g3 * (i + 1), 1.0);
    const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), u * total);
    const int f = static_cast<int>(std::min<std::ptrdiff_t>(it - cumulative.begin(), F.rows() - 1));
    double a = r1, b = r2;
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const Eigen::Vector3d p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
    s.P.row(i) = p0 + a * (p1 - p0) + b * (p2 - p0);
    s.N.row(i) = faceNormal(V, F, f);
    s.face[static_cast<size_t>(i)] = f;
  }
  return s;
}

}  // namespace calibrate
