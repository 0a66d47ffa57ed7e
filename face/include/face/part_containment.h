#pragma once
// Whether a face's inner parts stay inside its skin: for every part that is not skin (eyeballs,
// teeth, tongue), the number of its edges that cross a skin triangle (outer skin, caps and
// cavities alike: an eyeball through its socket wall shows as much as one through a lid).
// A crossing edge is a segment with an intersection strictly inside a skin triangle, found
// through a BVH (calibrate/triangle_bvh.h); shapes: V #V×3, F #F×3 (the face's own mesh).
#include <string>
#include <utility>
#include <vector>

#include "common/mesh.h"
#include "face/face_parts.h"

namespace face {

struct PartCrossings {
  std::string name;
  PartKind kind = PartKind::Eyeball;
  int edges = 0;     // the part's distinct edges
  int crossing = 0;  // of those, edges through a skin triangle
};

// One entry per non-skin, non-marker part, in the parts' order; none when `parts` is empty.
std::vector<PartCrossings> partCrossings(const th::MatX3d& V, const th::MatX3i& F,
                                         const FaceParts& parts);

// The skin triangles and each inner part's edges, found once for the many poses of one mesh
// (an animation: only V changes). Precondition: checkFaceParts(parts, vertexCount).
struct PartEdgeSets {
  th::MatX3i skinF;  // the skin's triangles (rows of F)
  struct Part {
    std::string name;
    PartKind kind = PartKind::Eyeball;
    std::vector<std::pair<int, int>> edges;  // distinct, a < b
  };
  std::vector<Part> parts;  // as partCrossings' entries
};
PartEdgeSets partEdgeSets(const th::MatX3i& F, const FaceParts& parts, int vertexCount);
// partCrossings for one pose V (#V×3) of the mesh `sets` was made from; one BVH per call.
std::vector<PartCrossings> partCrossings(const th::MatX3d& V, const PartEdgeSets& sets);

}  // namespace face
