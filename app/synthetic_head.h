#pragma once
// A "different person" made from a face by a smooth, known, invertible-looking warp: used as the
// input head of the README's main job on a fresh clone (no ../shared) and by fitting tests that
// need a head whose true correspondence to the generic is known.
//
// The warp is p' = c + A·(p − c) + Σ_j a_j·exp(−|p − q_j|² / r_j²)·d_j in units of the head's
// bounding box (c its centre): an anisotropic scale plus a few Gaussian bumps (wider jaw, longer
// nose, fuller cheeks, higher cranium). strength = 0 is the identity.
#include "common/mesh.h"

namespace app {

th::MatX3d warpHead(const th::MatX3d& V, double strength = 1.0);

// The same surface with another triangulation and other vertex positions: every triangle is
// split 1→4 at its edge midpoints, then every vertex slides to a point inside one of its incident
// triangles (barycentric (0.6, 0.2, 0.2) of the first incident face), so no vertex of the result
// coincides with a vertex of the input while the piecewise-linear surface barely changes.
// Deterministic. UVs are dropped.
th::Mesh retriangulate(const th::Mesh& mesh);

}  // namespace app
