#include "common/mesh_graph.h"

#include <algorithm>
#include <set>
#include <utility>

namespace th {

std::vector<std::vector<int>> vertexNeighbours(const MatX3i& F, Eigen::Index n) {
  std::vector<std::vector<int>> nb(static_cast<size_t>(n));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      nb[static_cast<size_t>(a)].push_back(b);
      nb[static_cast<size_t>(b)].push_back(a);
    }
  for (auto& v : nb) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return nb;
}

Eigen::SparseMatrix<double> graphLaplacian(const MatX3i& F, int n) {
  std::set<std::pair<int, int>> edges;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int a = F(f, k), b = F(f, (k + 1) % 3);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  std::vector<Eigen::Triplet<double>> t;
  std::vector<double> degree(static_cast<size_t>(n), 0.0);
  for (auto [a, b] : edges) {
    t.emplace_back(a, b, -1.0);
    t.emplace_back(b, a, -1.0);
    degree[static_cast<size_t>(a)] += 1;
    degree[static_cast<size_t>(b)] += 1;
  }
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, degree[static_cast<size_t>(i)]);
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  return L;
}

}  // namespace th
