#pragma once
// Fold repair for the refined fit: which triangles a deformation inverts, and pulling the
// face back toward a fold-free reference where it inverts one the reference does not (the
// local, single-vertex untangling that runs before it is fold_untangle.h).
#include <vector>

#include "common/mesh.h"

namespace calibrate {

// A triangle is *inverted* when its normal in V points against its own normal in `rest` (the
// generic as modelled): the count `fit` reports. Flags per triangle of F; rest and V #V×3.
// (Comparing with the sum of the corners' vertex normals instead flags a few triangles of the
// generics' own creases, teeth and tongue even at rest.)
std::vector<bool> invertedTriangles(const th::MatX3d& rest, const th::MatX3i& F,
                                    const th::MatX3d& V);

// Pulls V back toward `reference` (a fit without the folds, e.g. the paper's H·C') wherever V
// inverts a triangle that `reference` does not: X = R + s⊙(V − R) with a per-vertex s ∈ [0, 1],
// halved on the corners of such triangles and their 1-ring each round, spread by a few
// lowering-only smoothing sweeps (no seams), until no new inversion is left; after
// `maxRounds`/2 rounds the offending vertices go straight to the reference. So X inverts at most
// the triangles `reference` already inverts. Those left are then untangled by umbrella
// relaxation of their corners, kept only while the count drops. Vertex order and F unchanged.
struct FoldRepairResult {
  th::MatX3d V;
  int rounds = 0;          // repair rounds that changed something
  int verticesPulled = 0;  // vertices with s < 1
  int newInversions = 0;   // before the repair: inverted in V, not in reference
  int remaining = 0;       // after: inverted in X, not in reference (0 unless maxRounds ran out)
  int untangleRounds = 0;  // relaxation rounds kept
  int inverted = 0;        // inverted triangles of the result
};
// What a repair round pulls back: the folds' corners and their 1-ring, faded over two more
// rings (Neighbourhood), or the folds' corners alone (Corners: a fold next to a held feature
// point then no longer pulls back the skin around it; a corner's pull that folds a neighbour
// makes that neighbour a corner of the next round, and of a triangle folded so, whose corners'
// s differ, only those above its lowest s are lowered: the laggard stays, the others come to
// it, where halving all three kept the fold until each was ~0: docs/fitted-face.md).
enum class RepairReach { Neighbourhood, Corners };
// V, reference, rest: #V×3; movable: #V flags, the vertices the repair may move (the skin;
// parts stay rigid).
FoldRepairResult repairFolds(const th::MatX3d& V, const th::MatX3d& reference,
                             const th::MatX3d& rest, const th::MatX3i& F,
                             const std::vector<bool>& movable, int maxRounds = 40,
                             RepairReach reach = RepairReach::Neighbourhood);

}  // namespace calibrate
