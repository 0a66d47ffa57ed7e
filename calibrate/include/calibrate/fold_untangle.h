#pragma once
// Local fold untangling for the refined fit (refined_fit.h, stage "repair"): removes inverted
// triangles by moving single vertices a short way, before any repair pulls whole neighbourhoods
// back toward a far reference.
//
// Why: the surface projection leaves a few inverted triangles on the ears, eyelids and mouth
// corners. repairFolds (fold_repair.h) blends the corners of each fold and their rings back
// toward the paper's fit, and one fold on an ear rim cascades there over hundreds of vertices
// (docs/refined-fit.md). Almost every such fold is a sliver flipped by the closest-point pull,
// which moving one of its corners within its own 1-ring undoes.
//
// A triangle is inverted as in invertedTriangles: its normal in V against its normal in `rest`.
// Greedy, one vertex at a time, each a corner of an inverted triangle: candidate positions
// x + t·(g − x), t ∈ {¼, ½, ¾, 1}, for three goals g — the mean m of its 1-ring (umbrella);
// m plus the vertex's uniform differential coordinate in `reference` (δ = r_v − mean of r's
// ring), which restores the reference's local shape where the umbrella would flatten a curl
// (ear rims); and the mirror image 2m − x, which flips back a corner pulled through its ring
// (large folds, many times their rest area). The
// best candidate is kept when the vertex's star then inverts fewer triangles, or as many with
// less than 90 % of the inverted area; sweeps repeat while something moves.
// Vertex order and F unchanged; only `movable` vertices move.
#include <vector>

#include "common/mesh.h"

namespace calibrate {

struct UntangleResult {
  int moves = 0;      // vertex moves kept
  int sweeps = 0;     // sweeps that moved something
  int before = 0;     // inverted triangles before
  int remaining = 0;  // inverted triangles after
};

// V (#V×3) is updated in place; rest and reference are #V×3 with the same rows (reference:
// a fold-free fit of the same face, e.g. the paper's H·C'); movable: #V flags.
UntangleResult untangleFolds(th::MatX3d& V, const th::MatX3d& rest, const th::MatX3d& reference,
                             const th::MatX3i& F, const std::vector<bool>& movable,
                             int maxSweeps = 50);

}  // namespace calibrate
