#include "face/animation_containment.h"

#include <algorithm>
#include <initializer_list>
#include <stdexcept>
#include <utility>

#include "face/part_containment.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"

namespace face {

std::vector<FapValues> streamFrameValues(const std::filesystem::path& fap) {
  faps::FapReadOptions read;
  read.allowFractional = true;
  read.allowFrameCountMismatch = true;
  const faps::FapStream stream = faps::readFap(fap, read);
  std::vector<FapValues> out;
  for (const faps::ResolvedFrame& frame : faps::resolveFrames(stream))
    out.push_back(faps::lowLevelValues(frame));
  return out;
}

AnimationCrossings animationCrossings(const faps::FaceRig& rig, const th::MatX3i& F,
                                      const FaceParts& parts, const std::vector<FapValues>& frames,
                                      int stride) {
  if (stride < 1) throw std::invalid_argument("animationCrossings: stride < 1");
  if (F.size() > 0 && (F.maxCoeff() >= rig.vertexCount() || F.minCoeff() < 0))
    throw std::invalid_argument("animationCrossings: F indexes past the rig's vertices");
  AnimationCrossings out;
  const PartEdgeSets sets = partEdgeSets(F, parts, rig.vertexCount());
  for (const PartEdgeSets::Part& p : sets.parts)
    out.parts.push_back({p.name, p.kind, static_cast<int>(p.edges.size()), 0, -1, 0});
  if (sets.parts.empty()) return out;
  th::MatX3d V;
  const int n = static_cast<int>(frames.size());
  for (int i = 0; i < n; i = (i + stride < n || i == n - 1) ? i + stride : n - 1) {
    rig.deform(frames[static_cast<size_t>(i)], V);
    const std::vector<PartCrossings> c = partCrossings(V, sets);
    ++out.framesMeasured;
    bool any = false;
    for (size_t k = 0; k < c.size(); ++k) {
      PartAnimationCrossings& r = out.parts[k];
      if (c[k].crossing == 0) continue;
      any = true;
      ++r.framesCrossing;
      if (c[k].crossing > r.worst) {
        r.worst = c[k].crossing;
        r.worstFrame = i;
      }
    }
    out.framesCrossing += any;
  }
  return out;
}

std::vector<FapValues> seatingPoses() {
  std::vector<FapValues> out;
  const auto pose = [&](std::initializer_list<std::pair<int, double>> values) {
    FapValues v{};
    for (const auto& [fap, x] : values) v[static_cast<size_t>(fap - 1)] = x;
    out.push_back(v);
  };
  const double closed = 1.1 * 1024, raised = 0.6 * 1024;
  pose({{19, closed}, {20, closed}, {21, raised}, {22, raised}});
  pose({{19, closed}, {20, closed}});
  pose({{21, raised}, {22, raised}});
  pose({{3, 600}});
  pose({{3, 600}, {14, 1000}});
  pose({{3, 600}, {14, -1000}});
  for (const auto& [fap, x] : {std::pair{14, 1000.0}, {15, 400.0}, {18, 400.0}}) {
    pose({{fap, x}});
    pose({{fap, -x}});
  }
  for (int fap :
       {4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 16, 17, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60}) {
    pose({{fap, 450}});
    pose({{fap, -450}});
  }
  for (int fap = 31; fap <= 46; ++fap) {
    pose({{fap, 300}});
    pose({{fap, -300}});
  }
  for (int v = 1; v < faps::kVisemeCount; ++v) out.push_back(faps::visemeTable(v));
  for (int e = 1; e < faps::kExpressionCount; ++e) out.push_back(faps::expressionTable(e));
  return out;
}

}  // namespace face
