#pragma once
// A sparse copy of the harmonic coordinates H for the refined fit's optimisation (cage_icp.h):
// the k largest weights per row, renormalised, so the model p = H̃·C' stays a partition of unity.
#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace calibrate {

// Rows: fitted vertices; columns: cage vertices.
using SparseWeights = Eigen::SparseMatrix<double, Eigen::RowMajor>;

// Keeps the k largest weights (by magnitude) of each row of a dense H (#V×#C), drops weights
// below `floor` (by magnitude), and renormalises each row to sum 1 (a row whose kept weights
// sum to 0 is kept as is). k is clamped to [1, #C]. maxRowError (optional) receives the
// largest L1 mass removed from a row before renormalisation.
SparseWeights truncateWeights(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>&
        H,
    int k, double floor = 0.0, double* maxRowError = nullptr);

}  // namespace calibrate
