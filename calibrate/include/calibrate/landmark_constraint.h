#pragma once
// A feature point the refined fit holds: a vertex of the generic and its landmark on the input.
#include <Eigen/Core>

namespace calibrate {

struct LandmarkConstraint {
  int vertex;              // row of H (a generic vertex)
  Eigen::Vector3d target;  // landmark position on the input, model units
};

}  // namespace calibrate
