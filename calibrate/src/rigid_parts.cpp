#include "calibrate/rigid_parts.h"

#include <Eigen/Geometry>
#include <cassert>
#include <cmath>
#include <map>
#include <utility>

namespace calibrate {

int followCageRigidly(th::MatX3d& V, const th::MatX3d& rest, const std::vector<int>& label) {
  assert(V.rows() == rest.rows() && static_cast<Eigen::Index>(label.size()) == V.rows());
  std::map<int, std::vector<Eigen::Index>> parts;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (label[static_cast<size_t>(i)] != 0) parts[label[static_cast<size_t>(i)]].push_back(i);
  int moved = 0;
  for (const auto& [id, rows] : parts) {
    if (rows.size() < 3) continue;  // a similarity needs three points; leave tiny parts as they are
    Eigen::Matrix3Xd from(3, static_cast<Eigen::Index>(rows.size())), to(3, from.cols());
    for (size_t k = 0; k < rows.size(); ++k) {
      from.col(static_cast<Eigen::Index>(k)) = rest.row(rows[k]).transpose();
      to.col(static_cast<Eigen::Index>(k)) = V.row(rows[k]).transpose();
    }
    const Eigen::Matrix4d T = Eigen::umeyama(from, to, true);
    for (Eigen::Index r : rows)
      V.row(r) = (T.topLeftCorner<3, 3>() * rest.row(r).transpose() + T.topRightCorner<3, 1>())
                     .transpose();
    ++moved;
  }
  return moved;
}

int placePartsOnLandmarks(th::MatX3d& V, const std::vector<int>& label,
                          const std::vector<LandmarkConstraint>& landmarks) {
  assert(static_cast<Eigen::Index>(label.size()) == V.rows());
  std::map<int, std::pair<Eigen::Vector3d, int>> error;  // part → (Σ error, count)
  for (const LandmarkConstraint& l : landmarks) {
    const int part = label[static_cast<size_t>(l.vertex)];
    if (part == 0) continue;
    auto& [sum, count] = error.try_emplace(part, Eigen::Vector3d::Zero(), 0).first->second;
    sum += l.target - V.row(l.vertex).transpose();
    ++count;
  }
  int moved = 0;
  for (const auto& [part, e] : error) {
    const Eigen::RowVector3d t = (e.first / e.second).transpose();
    Eigen::RowVector3d lo = Eigen::RowVector3d::Constant(HUGE_VAL), hi = -lo;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      if (label[static_cast<size_t>(i)] == part)
        lo = lo.cwiseMin(V.row(i)), hi = hi.cwiseMax(V.row(i));
    if (t.norm() > 0.25 * (hi - lo).norm()) continue;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      if (label[static_cast<size_t>(i)] == part) V.row(i) += t;
    ++moved;
  }
  return moved;
}

}  // namespace calibrate
