#include "calibrate/weight_truncation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

namespace calibrate {

SparseWeights truncateWeights(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>&
        H,
    int k, double floor, double* maxRowError) {
  const Eigen::Index rows = H.rows(), cols = H.cols();
  k = std::max(1, std::min<int>(k, static_cast<int>(cols)));
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<size_t>(rows) * static_cast<size_t>(k));
  std::vector<int> order(static_cast<size_t>(cols));
  double worst = 0;
  for (Eigen::Index r = 0; r < rows; ++r) {
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + k, order.end(),
                      [&](int a, int b) { return std::abs(H(r, a)) > std::abs(H(r, b)); });
    double kept = 0, total = 0;
    for (Eigen::Index c = 0; c < cols; ++c) total += std::abs(H(r, c));
    std::vector<std::pair<int, double>> row;
    for (int j = 0; j < k; ++j) {
      const double w = H(r, order[static_cast<size_t>(j)]);
      if (std::abs(w) < floor) continue;
      row.emplace_back(order[static_cast<size_t>(j)], w);
      kept += std::abs(w);
    }
    worst = std::max(worst, total - kept);
    double sum = 0;
    for (auto& [c, w] : row) sum += w;
    for (auto& [c, w] : row) t.emplace_back(static_cast<int>(r), c, sum != 0 ? w / sum : w);
  }
  SparseWeights S(rows, cols);
  S.setFromTriplets(t.begin(), t.end());
  S.makeCompressed();
  if (maxRowError) *maxRowError = worst;
  return S;
}

}  // namespace calibrate
