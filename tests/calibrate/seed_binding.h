#pragma once
// The seed's generic model bound to its own cage (landmarks → derived topology → cage →
// harmonic coordinates), and the affine-precision error of that binding: the tests of both
// harmonic methods on the real generic share this set-up.
#include <Eigen/Core>
#include <filesystem>

#include "calibrate/fit.h"
#include "common/mesh.h"
#include "common/obj_io.h"

namespace th::test {

struct SeedBinding {
  th::Mesh generic;
  calibrate::GenericBinding binding;
  calibrate::BindReport report;
};

inline SeedBinding bindSeedGeneric(const std::filesystem::path& standardizeme,
                                   const calibrate::FitOptions& options) {
  SeedBinding s;
  s.generic = th::readObj(standardizeme / "generic_model.obj");
  const calibrate::Landmarks l =
      calibrate::readLandmarks(standardizeme / "generic_landmarks.json", s.generic);
  const calibrate::CageTopology t =
      calibrate::deriveCageTopology(calibrate::baseCagePoints(l, s.generic.V), "landmarks");
  s.binding = calibrate::bindGeneric(s.generic, l, t, options, {}, &s.report);
  return s;
}

// max |H·(A·C + t) − (A·p + t)| over the generic's vertices, over its bounding-box diagonal,
// for a fixed non-trivial affine map (linear precision of the coordinates).
inline double affinePrecisionError(const SeedBinding& s) {
  Eigen::Matrix3d A;
  A << 0.9, 0.3, 0, -0.2, 1.2, 0.1, 0.05, 0, 1.4;
  const Eigen::RowVector3d shift(3, -1, 2);
  const th::MatX3d moved = s.binding.H * ((s.binding.cage.V * A.transpose()).rowwise() + shift);
  const th::MatX3d expected = (s.generic.V * A.transpose()).rowwise() + shift;
  return (moved - expected).rowwise().norm().maxCoeff() /
         th::boundingBox(s.generic.V).extent().norm();
}

}  // namespace th::test
