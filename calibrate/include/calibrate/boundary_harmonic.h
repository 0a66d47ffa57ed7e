#pragma once
// Harmonic coordinates by a boundary-element method (harmonic.h: the grid, and the switch).
// Green's representation inside the cage Γ (outward normals, G = 1/(4π r)):
//   u(η) = Σ_i u_i Φ_i(η) + Σ_f σ_f Ψ_f(η),
// Φ_i the double layer of the P1 hat function of cage vertex i, Ψ_f the single layer of face f
// with constant density (layer_potentials.h, closed forms), σ the P0 outward flux ∂u/∂n.
// σ for the data "hat function of vertex i", all i at once, comes from collocation at the face
// centroids c_f on Γ, where the interior limit of the representation carries the ½ jump:
//   Σ_g Ψ_g(c_f) σ_g = ½ u(c_f) − Σ_i u_i PV Φ_i(c_f),
// one dense #F × #F system with #C right-hand sides (LAPACK LU through OpenBLAS, threaded).
// Then H = Φ + Ψ·Σ (one BLAS-3 product per block of points).
//
// Properties: constants and linear functions have P1 traces and per-face constant fluxes, so the
// representation and the collocation are exact for them and partition of unity and linear
// precision hold to solver precision; Σ_i Φ_i(η) is the cage's winding number at η, so points
// outside are detected and rejected. Non-negativity holds up to the discretisation error of σ.
// fluxSubdivisions > 0 splits every face into 4^levels for σ (the data stay linear on the
// original faces): the refinement the bench measures.
#include "calibrate/harmonic.h"

namespace calibrate {

// Shapes and errors as harmonicCoordinates(); options.fluxSubdivisions is the refinement level.
Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> boundaryHarmonicCoordinates(
    const th::MatX3d& cageV, const th::MatX3i& cageF, const th::MatX3d& points,
    const HarmonicOptions& options = {}, HarmonicStats* stats = nullptr,
    const ProgressFn& progress = {}, const std::string& source = "cage");

}  // namespace calibrate
