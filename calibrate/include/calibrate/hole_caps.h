#pragma once
// Closes the boundary loops of an open mesh (neck cut, eye and mouth openings) with flat fans
// about each loop's centroid, for ray casting only: a ray from the cage centroid that leaves
// through a hole then meets the cap instead of nothing, so the cage follows the capped head
// instead of collapsing into the opening (cage.h step 4).
#include "common/mesh.h"

namespace calibrate {

struct CappedMesh {
  th::MatX3d V;       // the mesh's vertices, then one centre per loop
  th::MatX3i F;       // the mesh's triangles, then the caps
  int loops = 0;      // boundary loops capped
  int openEdges = 0;  // boundary edges that did not close into a loop (non-manifold rims)
};

CappedMesh capHoles(const th::MatX3d& V, const th::MatX3i& F);

}  // namespace calibrate
