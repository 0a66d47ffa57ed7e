#pragma once
// Whether a face's inner parts stay inside its skin: for every part that is not skin (eyeballs,
// teeth, tongue), the number of its edges that cross a skin triangle (outer skin, caps and
// cavities alike: an eyeball through its socket wall shows as much as one through a lid).
// A crossing edge is a segment with an intersection strictly inside a skin triangle, found
// through a BVH (calibrate/triangle_bvh.h); shapes: V #V×3, F #F×3 (the face's own mesh).
#include <string>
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

}  // namespace face
