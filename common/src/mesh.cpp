#include "common/mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <numeric>

namespace th {

double meanEdgeLength(const MatX3d& V, const MatX3i& F) {
  if (F.rows() == 0) return 0;
  double sum = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) sum += (V.row(F(f, c)) - V.row(F(f, (c + 1) % 3))).norm();
  return sum / (3.0 * static_cast<double>(F.rows()));
}

Aabb boundingBox(const MatX3d& V) {
  Aabb box;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    box.min = box.min.cwiseMin(V.row(i).transpose());
    box.max = box.max.cwiseMax(V.row(i).transpose());
  }
  return box;
}

MatX3d vertexNormals(const MatX3d& V, const MatX3i& F) {
  MatX3d N = MatX3d::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);  // length = 2 × area: area weighting
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n.transpose();
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const double len = N.row(i).norm();
    if (len > 0) N.row(i) /= len;
  }
  return N;
}

int countUnmatchedEdges(const MatX3i& F) {
  std::map<std::pair<int, int>, int> directed;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) directed[{F(f, c), F(f, (c + 1) % 3)}]++;
  int bad = 0;
  for (const auto& [e, n] : directed) {
    auto it = directed.find({e.second, e.first});
    if (n != 1 || it == directed.end() || it->second != 1) ++bad;
  }
  return bad;
}

std::vector<int> connectedComponents(int vertexCount, const MatX3i& F, int* count) {
  std::vector<int> parent(vertexCount);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 1; k < 3; ++k) {
      int a = find(F(f, 0)), b = find(F(f, k));
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<int> root(vertexCount), size(vertexCount, 0);
  for (int i = 0; i < vertexCount; ++i) size[root[i] = find(i)]++;
  std::vector<int> roots;
  for (int i = 0; i < vertexCount; ++i)
    if (root[i] == i) roots.push_back(i);
  std::stable_sort(roots.begin(), roots.end(), [&](int a, int b) { return size[a] > size[b]; });
  std::vector<int> labelOfRoot(vertexCount, -1);
  for (size_t k = 0; k < roots.size(); ++k) labelOfRoot[roots[k]] = static_cast<int>(k);
  std::vector<int> label(vertexCount);
  for (int i = 0; i < vertexCount; ++i) label[i] = labelOfRoot[root[i]];
  if (count) *count = static_cast<int>(roots.size());
  return label;
}

}  // namespace th
