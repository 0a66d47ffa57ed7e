#pragma once
// Harmonic coordinates (Joshi, Meyer, DeRose, Green & Sanocki 2007) of points w.r.t. a closed,
// outward-wound cage. Two discretisations behind one call (HarmonicOptions::method):
// Boundary (boundary_harmonic.h): boundary elements with closed-form layer potentials, exact for
// linear functions; Grid (the default), a regular grid over the cage's bounding box:
//   - grid nodes strictly inside the cage (winding parity along z columns) are unknowns;
//   - each unknown satisfies the 7-point Laplace equation; where a grid link leaves the cage
//     the neighbour is replaced by the exact crossing point on the cage at distance θh, carrying
//     the cage's piecewise-linear boundary data (barycentric weights of the crossed triangle),
//     with the symmetric cut-cell weight 1/θ. Every row is exact for linear functions, the
//     matrix A is a symmetric M-matrix, so the coordinates have partition of unity,
//     non-negativity at the nodes and linear precision to solver precision;
//   - a query point takes the trilinear interpolation of its cell's corners; a corner outside
//     the cage takes mean value coordinates (mean_value.h), also linearly precise;
//   - a query point near the cage adds the grid's error at its closest cage point, faded out
//     with the distance (HarmonicOptions::boundaryBand), so the coordinates are exact on the cage.
// So H = E·A⁻¹·B (E: trilinear rows, B: boundary coupling), solved with one sparse Cholesky
// factorisation (CHOLMOD supernodal, METIS ordering) over small blocks of right-hand sides,
// solved on all cores at once, on whichever side is narrower (#cage columns of B or #points
// columns of Eᵀ).
#include <Eigen/Core>
#include <functional>
#include <string>

#include "common/mesh.h"

namespace calibrate {

enum class HarmonicMethod { Grid, Boundary };

struct HarmonicOptions {
  int resolution = 32;  // grid: cells along the longest side of the cage's box (refinement)
  int padding = 2;      // grid: empty cells around the box
  int blockSize = 512;  // boundary: points per BLAS-3 product
  // grid: right-hand sides per CHOLMOD solve, each thread solving its own blocks. Small blocks
  // keep the solve's n×block work arrays in cache (docs/harmonic-coordinates.md).
  int solveBlockSize = 32;
  // grid: points closer to the cage than boundaryBand × the cage's mean edge length get the
  // grid's error at their closest cage point (where the exact coordinates are the barycentric
  // weights of its triangle) added back, faded out across the band. Keeps partition of unity
  // and linear precision exactly and makes the coordinates exact on the cage; 0 = plain
  // trilinear interpolation everywhere. Units: mean cage edge lengths (why 0.6:
  // docs/harmonic-coordinates.md).
  double boundaryBand = 0.6;
  // Grid is the default; boundary is faster, smaller and exactly linear (the comparison:
  // docs/harmonic-coordinates.md).
  HarmonicMethod method = HarmonicMethod::Grid;
  int fluxSubdivisions = 0;  // boundary: 4^levels flux faces per cage face (refinement)
};

const char* harmonicMethodName(HarmonicMethod method);  // "grid" | "boundary"

struct HarmonicStats {
  HarmonicMethod method = HarmonicMethod::Grid;
  // grid
  int nx = 0, ny = 0, nz = 0;
  double cellSize = 0;
  int unknowns = 0;        // interior grid nodes
  int cutLinks = 0;        // grid links crossing the cage
  int cutFallbacks = 0;    // crossings recovered by closest point (grazing rays)
  int mvcCorners = 0;      // outside cell corners evaluated with mean value coordinates
  int nearCagePoints = 0;  // points within boundaryBand cells of the cage (corrected)
  long long factorNonzeros = 0;
  // boundary
  int fluxUnknowns = 0;       // P0 flux faces
  int collocationPoints = 0;  // one per flux face
  double minWinding = 0;      // smallest winding number of the points (1 inside)
  // grid: assembly, Cholesky, solves; boundary: collocation system, LU + solve, evaluation
  double assembleSeconds = 0, factorSeconds = 0, solveSeconds = 0;
  // grid: the same stages in CPU seconds of the whole process, all threads (steadier than wall
  // time on a shared machine; solve CPU / solve wall ≈ the cores the solve kept busy).
  double assembleCpuSeconds = 0, factorCpuSeconds = 0, solveCpuSeconds = 0;
};

// progress(done, total) is called after each block of solves (from the solving threads, one call
// at a time).
using ProgressFn = std::function<void(int done, int total)>;

// H: #points × #cageV, row-major. Preconditions (std::logic_error when broken): cageF is a
// closed, outward-wound triangulation of cageV (validateClosedSurface) and every point lies
// inside the cage (callers check with a winding number; buildCage's cages enclose their mesh).
// A cage the method cannot discretise (zero extent, no grid node at this resolution, a
// degenerate or nearly self-touching triangle for the boundary method) throws
// th::InputError(source, …), source naming what the cage was built from.
Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> harmonicCoordinates(
    const th::MatX3d& cageV, const th::MatX3i& cageF, const th::MatX3d& points,
    const HarmonicOptions& options = {}, HarmonicStats* stats = nullptr,
    const ProgressFn& progress = {}, const std::string& source = "cage");

}  // namespace calibrate
