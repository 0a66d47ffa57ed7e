#include "face/part_containment.h"

#include "calibrate/part_seating.h"
#include "calibrate/triangle_bvh.h"

namespace face {

std::vector<PartCrossings> partCrossings(const th::MatX3d& V, const th::MatX3i& F,
                                         const FaceParts& parts) {
  std::vector<PartCrossings> out;
  if (parts.parts.empty()) return out;
  const std::vector<VertexKind> kinds = vertexKinds(parts, static_cast<int>(V.rows()));
  const auto isSkin = [&](int v) {
    const VertexKind k = kinds[static_cast<size_t>(v)];
    return k == VertexKind::OuterSkin || k == VertexKind::Cap || k == VertexKind::Cavity;
  };
  std::vector<int> skinFaces;
  for (int f = 0; f < F.rows(); ++f)
    if (isSkin(F(f, 0)) && isSkin(F(f, 1)) && isSkin(F(f, 2))) skinFaces.push_back(f);
  th::MatX3i skinF(static_cast<Eigen::Index>(skinFaces.size()), 3);
  for (size_t i = 0; i < skinFaces.size(); ++i)
    skinF.row(static_cast<Eigen::Index>(i)) = F.row(skinFaces[i]);
  const calibrate::TriangleBvh skin(V, skinF);

  for (const FacePart& p : parts.parts) {
    if (p.kind == PartKind::Skin || p.kind == PartKind::Marker) continue;
    const int lo = p.firstVertex, hi = p.firstVertex + p.vertexCount;
    const auto edges = calibrate::edgesOf(F, [&](int v) { return v >= lo && v < hi; });
    out.push_back(
        {p.name, p.kind, static_cast<int>(edges.size()), calibrate::edgesCrossing(skin, V, edges)});
  }
  return out;
}

}  // namespace face
