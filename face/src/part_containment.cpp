#include "face/part_containment.h"

#include <algorithm>
#include <utility>

#include "calibrate/triangle_bvh.h"

namespace face {

PartEdgeSets partEdgeSets(const th::MatX3i& F, const FaceParts& parts, int vertexCount) {
  PartEdgeSets out;
  if (parts.parts.empty()) return out;
  const std::vector<VertexKind> kinds = vertexKinds(parts, vertexCount);
  const auto isSkin = [&](int v) {
    const VertexKind k = kinds[static_cast<size_t>(v)];
    return k == VertexKind::OuterSkin || k == VertexKind::Cap || k == VertexKind::Cavity;
  };
  std::vector<int> skinFaces;
  for (int f = 0; f < F.rows(); ++f)
    if (isSkin(F(f, 0)) && isSkin(F(f, 1)) && isSkin(F(f, 2))) skinFaces.push_back(f);
  out.skinF.resize(static_cast<Eigen::Index>(skinFaces.size()), 3);
  for (size_t i = 0; i < skinFaces.size(); ++i)
    out.skinF.row(static_cast<Eigen::Index>(i)) = F.row(skinFaces[i]);

  for (const FacePart& p : parts.parts) {
    if (p.kind == PartKind::Skin || p.kind == PartKind::Marker) continue;
    const int lo = p.firstVertex, hi = p.firstVertex + p.vertexCount;
    PartEdgeSets::Part part{p.name, p.kind, {}};
    for (int f = 0; f < F.rows(); ++f) {
      if (F(f, 0) < lo || F(f, 0) >= hi) continue;
      for (int c = 0; c < 3; ++c) {
        const int a = F(f, c), b = F(f, (c + 1) % 3);
        part.edges.emplace_back(std::min(a, b), std::max(a, b));
      }
    }
    std::sort(part.edges.begin(), part.edges.end());
    part.edges.erase(std::unique(part.edges.begin(), part.edges.end()), part.edges.end());
    out.parts.push_back(std::move(part));
  }
  return out;
}

std::vector<PartCrossings> partCrossings(const th::MatX3d& V, const PartEdgeSets& sets) {
  std::vector<PartCrossings> out;
  if (sets.parts.empty()) return out;
  const calibrate::TriangleBvh skin(V, sets.skinF);
  for (const PartEdgeSets::Part& p : sets.parts) {
    PartCrossings r{p.name, p.kind, static_cast<int>(p.edges.size()), 0};
    for (const auto& [a, b] : p.edges) {
      const Eigen::Vector3d pa = V.row(a).transpose(), pb = V.row(b).transpose();
      if (!skin.intersect(pa, pb - pa, 0.0, 1.0).empty()) ++r.crossing;
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<PartCrossings> partCrossings(const th::MatX3d& V, const th::MatX3i& F,
                                         const FaceParts& parts) {
  return partCrossings(V, partEdgeSets(F, parts, static_cast<int>(V.rows())));
}

}  // namespace face
