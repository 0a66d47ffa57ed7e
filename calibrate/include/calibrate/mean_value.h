#pragma once
// Mean value coordinates of a point w.r.t. a closed triangle mesh (Ju, Schaefer & Warren 2005,
// "Mean Value Coordinates for Closed Triangular Meshes", Fig. 4 pseudocode). Linearly precise
// for points inside and outside the mesh; on the mesh they reduce to barycentric coordinates.
// Used for the harmonic grid's nodes just outside the cage (harmonic.h).
#include <Eigen/Core>

#include "common/mesh.h"

namespace calibrate {

// Writes #V weights into w (resized); they sum to 1.
void meanValueCoordinates(const th::MatX3d& V, const th::MatX3i& F, const Eigen::Vector3d& x,
                          Eigen::VectorXd& w);

}  // namespace calibrate
