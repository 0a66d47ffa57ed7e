#include "calibrate/hole_caps.h"

#include <map>
#include <set>
#include <vector>

namespace calibrate {

CappedMesh capHoles(const th::MatX3d& V, const th::MatX3i& F) {
  std::map<std::pair<int, int>, int> directed;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++directed[{F(f, k), F(f, (k + 1) % 3)}];
  // Boundary half-edges: no opposite. A cap face runs the loop backwards, so it is wound
  // consistently with the mesh.
  std::multimap<int, int> next;  // from → to
  for (const auto& [e, count] : directed)
    if (!directed.count({e.second, e.first})) next.emplace(e.first, e.second);
  CappedMesh out;
  std::vector<Eigen::Vector3d> centres;
  std::vector<std::array<int, 3>> caps;
  std::set<std::pair<int, int>> used;
  for (const auto& [start, first] : next) {
    if (used.count({start, first})) continue;
    std::vector<int> loop{start};
    int a = start, b = first;
    bool closed = false;
    used.insert({a, b});
    for (size_t guard = 0; guard <= next.size(); ++guard) {
      if (b == start) {
        closed = true;
        break;
      }
      loop.push_back(b);
      int c = -1;
      auto [lo, hi] = next.equal_range(b);
      for (auto it = lo; it != hi; ++it)
        if (!used.count({b, it->second})) {
          c = it->second;
          break;
        }
      if (c < 0) break;
      used.insert({b, c});
      a = b;
      b = c;
    }
    if (!closed || loop.size() < 3) {
      out.openEdges += static_cast<int>(loop.size());
      continue;
    }
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int v : loop) centre += V.row(v).transpose();
    centre /= static_cast<double>(loop.size());
    const int ci = static_cast<int>(V.rows() + static_cast<Eigen::Index>(centres.size()));
    centres.push_back(centre);
    for (size_t i = 0; i < loop.size(); ++i)
      caps.push_back({loop[(i + 1) % loop.size()], loop[i], ci});
    ++out.loops;
  }
  out.V.resize(V.rows() + static_cast<Eigen::Index>(centres.size()), 3);
  out.V.topRows(V.rows()) = V;
  for (size_t i = 0; i < centres.size(); ++i)
    out.V.row(V.rows() + static_cast<Eigen::Index>(i)) = centres[i].transpose();
  out.F.resize(F.rows() + static_cast<Eigen::Index>(caps.size()), 3);
  out.F.topRows(F.rows()) = F;
  for (size_t i = 0; i < caps.size(); ++i)
    out.F.row(F.rows() + static_cast<Eigen::Index>(i)) << caps[i][0], caps[i][1], caps[i][2];
  return out;
}

}  // namespace calibrate
