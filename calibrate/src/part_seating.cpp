#include "calibrate/part_seating.h"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace calibrate {
namespace {

Eigen::Vector3d at(const Landmarks& l, const char* name) {
  const Landmark* p = l.find(name);
  return p ? p->position : Eigen::Vector3d::Zero();
}

Eigen::Vector3d faceNormal(const th::MatX3d& V, const th::MatX3i& F, Eigen::Index f) {
  const Eigen::Vector3d a = V.row(F(f, 0)).transpose();
  return (V.row(F(f, 1)).transpose() - a).cross(V.row(F(f, 2)).transpose() - a);
}

// Hidden skin vertices inside the round part `placed` moved out radially to its radius plus
// the gap; a push that would turn a skin triangle against its modelled orientation (what
// `fit` counts as inverted) is undone: its corners keep their place.
int pushWallsOut(th::MatX3d& V, const th::MatX3i& F, const th::MatX3d& modelled,
                 const std::vector<int>& label, const std::vector<bool>& cavity,
                 const th::MatX3d& placed, double gap) {
  const Eigen::RowVector3d c = placed.colwise().mean();
  const double clear = (placed.rowwise() - c).rowwise().norm().maxCoeff() * (1 + gap);
  const th::MatX3d before = V;
  std::vector<bool> pushed(static_cast<size_t>(V.rows()), false);
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (label[static_cast<size_t>(v)] != 0 || !cavity[static_cast<size_t>(v)]) continue;
    const Eigen::RowVector3d d = V.row(v) - c;
    const double r = d.norm();
    if (r >= clear || r == 0) continue;
    V.row(v) = c + d * (clear / r);
    pushed[static_cast<size_t>(v)] = true;
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      bool touched = false;
      for (int k = 0; k < 3; ++k) touched = touched || pushed[static_cast<size_t>(F(f, k))];
      if (!touched || faceNormal(V, F, f).dot(faceNormal(modelled, F, f)) > 0) continue;
      for (int k = 0; k < 3; ++k) {
        const int v = F(f, k);
        if (!pushed[static_cast<size_t>(v)]) continue;
        V.row(v) = before.row(v);
        pushed[static_cast<size_t>(v)] = false;
        changed = true;
      }
    }
  }
  return static_cast<int>(std::count(pushed.begin(), pushed.end(), true));
}

// A round part moved to the centre of its fitted socket (the sphere through the hidden walls
// within 1.6 radii of it, least squares) and shrunk, never grown, to sit inside it with the
// gap: the socket is the generic's sphere around its eyeball, deformed with the skin.
void centreInSocket(th::MatX3d& part, const th::MatX3d& V, const std::vector<int>& label,
                    const std::vector<bool>& cavity, double gap, PartSeat& seat) {
  const Eigen::RowVector3d c = part.colwise().mean();
  const double radius = (part.rowwise() - c).rowwise().norm().mean();
  std::vector<Eigen::Index> walls;
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    if (label[static_cast<size_t>(v)] == 0 && cavity[static_cast<size_t>(v)] &&
        (V.row(v) - c).norm() < 1.6 * radius)
      walls.push_back(v);
  if (walls.size() < 10) return;
  // |p|² = 2 c·p + k, linear in (c, k); r² = k + |c|².
  Eigen::MatrixXd A(static_cast<Eigen::Index>(walls.size()), 4);
  Eigen::VectorXd b(static_cast<Eigen::Index>(walls.size()));
  for (size_t i = 0; i < walls.size(); ++i) {
    const Eigen::RowVector3d p = V.row(walls[i]);
    A.row(static_cast<Eigen::Index>(i)) << 2 * p, 1;
    b(static_cast<Eigen::Index>(i)) = p.squaredNorm();
  }
  const Eigen::Vector4d x = A.colPivHouseholderQr().solve(b);
  const Eigen::RowVector3d socket = x.head<3>().transpose();
  const double r2 = x(3) + socket.squaredNorm();
  if (!(r2 > 0) || (socket - c).norm() > radius) return;  // not a socket around this part
  const double fits = std::sqrt(r2) / (1 + gap) / radius;
  const double s = std::min(1.0, fits);
  part = ((part.rowwise() - c) * s).rowwise() + socket;
  seat.centred = (socket - c).norm();
  seat.scale *= s;
}

struct Placement {
  th::MatX3d placed;
  double retreat = 0, scale = 1;
};

// The cheapest retreat along −forward and shrink about the centroid of `part` that leaves
// none of its edges through `skin` (cost: the retreat as a fraction of the part's diagonal
// plus the shrink, so an eyeball 10 % smaller is preferred to one sunk a fifth of its size
// deeper); the fewest crossings when none does.
Placement clearOf(const TriangleBvh& skin, const th::MatX3d& part,
                  const std::vector<std::pair<int, int>>& edges, const Eigen::Vector3d& forward,
                  const SeatOptions& options, bool retreat) {
  Placement best{part, 0, 1};
  int fewest = edgesCrossing(skin, part, edges);
  if (fewest == 0) return best;
  const Eigen::RowVector3d centre = part.colwise().mean();
  const double diagonal = (part.colwise().maxCoeff() - part.colwise().minCoeff()).norm();
  const Eigen::RowVector3d back = -forward.normalized().transpose();
  struct Trial {
    double cost, retreat, scale;
  };
  std::vector<Trial> trials;
  for (double sc : options.scales)
    for (int k = 0; k <= (retreat ? options.retreatSteps : 0); ++k) {
      const double f = options.maxRetreat * k / options.retreatSteps;
      trials.push_back({f + (1 - sc), f * diagonal, sc});
    }
  std::stable_sort(trials.begin(), trials.end(),
                   [](const Trial& a, const Trial& b) { return a.cost < b.cost; });
  th::MatX3d trial(part.rows(), 3);
  for (const Trial& t : trials) {
    trial = ((part.rowwise() - centre) * t.scale).rowwise() + (centre + t.retreat * back);
    const int n = edgesCrossing(skin, trial, edges);
    if (n >= fewest) continue;
    fewest = n;
    best = {trial, t.retreat, t.scale};
    if (n == 0) break;
  }
  return best;
}

}  // namespace

std::vector<PartAnchor> eyeAnchors(const Landmarks& generic, const Landmarks& input,
                                   const std::vector<int>& label) {
  static const char* const kEyes[2][5] = {{"3.5", "3.7", "3.11", "3.1", "3.3"},
                                          {"3.6", "3.12", "3.8", "3.2", "3.4"}};
  std::vector<PartAnchor> out;
  for (const auto& names : kEyes) {
    const Landmark* pupil = generic.find(names[0]);
    if (!pupil || pupil->vertex < 0 || static_cast<size_t>(pupil->vertex) >= label.size() ||
        label[static_cast<size_t>(pupil->vertex)] == 0)
      continue;
    PartAnchor a;
    a.label = label[static_cast<size_t>(pupil->vertex)];
    a.from.resize(5, 3);
    a.to.resize(5, 3);
    int k = 0;
    for (const char* n : names) {
      const Landmark* g = generic.find(n);
      const Landmark* h = input.find(n);
      if (!g || !h) continue;
      a.from.row(k) = g->position.transpose();
      a.to.row(k) = h->position.transpose();
      ++k;
    }
    a.from.conservativeResize(k, 3);
    a.to.conservativeResize(k, 3);
    if (k >= 3) out.push_back(std::move(a));
  }
  return out;
}

int edgesCrossing(const TriangleBvh& skin, const th::MatX3d& P,
                  const std::vector<std::pair<int, int>>& edges) {
  int n = 0;
  for (const auto& [a, b] : edges) {
    const Eigen::Vector3d pa = P.row(a).transpose(), pb = P.row(b).transpose();
    if (!skin.intersect(pa, pb - pa, 0.0, 1.0).empty()) ++n;
  }
  return n;
}

Eigen::Vector3d faceForward(const Landmarks& l) {
  const Eigen::Vector3d lateral =
      (at(l, "3.7") + at(l, "3.11") + at(l, "10.1") - at(l, "3.12") - at(l, "3.8") - at(l, "10.2"))
          .normalized();
  const Eigen::Vector3d eyes = 0.25 * (at(l, "3.7") + at(l, "3.11") + at(l, "3.12") + at(l, "3.8"));
  Eigen::Vector3d up = eyes - at(l, "2.1");
  up = (up - up.dot(lateral) * lateral).normalized();
  Eigen::Vector3d f = at(l, "9.3") - 0.5 * (at(l, "10.1") + at(l, "10.2"));
  f -= f.dot(lateral) * lateral + f.dot(up) * up;
  return f.normalized();
}

std::vector<PartSeat> seatInnerParts(th::MatX3d& V, const th::MatX3i& F, const th::MatX3d& modelled,
                                     const std::vector<int>& label, const Eigen::Vector3d& forward,
                                     const std::vector<bool>& cavity,
                                     const std::vector<PartAnchor>& anchors,
                                     const SeatOptions& options) {
  std::vector<Eigen::Index> skinFaces;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    if (label[static_cast<size_t>(F(f, 0))] == 0) skinFaces.push_back(f);
  std::vector<Eigen::Index> seenFaces;  // skin triangles not wholly hidden wall
  for (Eigen::Index f : skinFaces)
    if (cavity.empty() ||
        !(cavity[static_cast<size_t>(F(f, 0))] && cavity[static_cast<size_t>(F(f, 1))] &&
          cavity[static_cast<size_t>(F(f, 2))]))
      seenFaces.push_back(f);
  const auto rowsOf = [&](const std::vector<Eigen::Index>& faces) {
    th::MatX3i rows(static_cast<Eigen::Index>(faces.size()), 3);
    for (size_t i = 0; i < faces.size(); ++i)
      rows.row(static_cast<Eigen::Index>(i)) = F.row(faces[i]);
    return rows;
  };
  const th::MatX3i skinF = rowsOf(skinFaces), seenF = rowsOf(seenFaces);

  int parts = 0;
  for (int l : label) parts = std::max(parts, l + 1);
  std::vector<std::vector<int>> members(static_cast<size_t>(parts));
  for (size_t v = 0; v < label.size(); ++v)
    members[static_cast<size_t>(label[v])].push_back(static_cast<int>(v));

  std::vector<PartSeat> out;
  for (int part = 1; part < parts; ++part) {
    const std::vector<int>& vs = members[static_cast<size_t>(part)];
    if (vs.size() < 3) continue;
    // The skin as it is now (walls pushed for an earlier part count), over a copy of V: the
    // BVH reads positions at query time.
    th::MatX3d skinV = V;
    // The part's own vertices, re-indexed, and its edges in that indexing.
    std::vector<int> local(label.size(), -1);
    th::MatX3d rest(static_cast<Eigen::Index>(vs.size()), 3);
    for (size_t i = 0; i < vs.size(); ++i) {
      local[static_cast<size_t>(vs[i])] = static_cast<int>(i);
      rest.row(static_cast<Eigen::Index>(i)) = V.row(vs[i]);
    }
    std::vector<std::pair<int, int>> edges =
        edgesOf(F, [&](int v) { return label[static_cast<size_t>(v)] == part; });
    for (auto& [a, b] : edges) a = local[static_cast<size_t>(a)], b = local[static_cast<size_t>(b)];

    PartSeat seat;
    seat.label = part;
    seat.edges = static_cast<int>(edges.size());
    seat.crossingBefore = edgesCrossing(TriangleBvh(skinV, skinF), rest, edges);
    // A round part: radii from its centre within 15 % (an eyeball).
    const Eigen::RowVector3d centre = rest.colwise().mean();
    const Eigen::ArrayXd radius0 = (rest.rowwise() - centre).rowwise().norm().array();
    const bool round =
        !cavity.empty() && radius0.minCoeff() > 0 && radius0.maxCoeff() < 1.15 * radius0.minCoeff();
    th::MatX3d placed = rest;
    const auto clear = [&](const th::MatX3i& targetF, bool retreat) {
      const TriangleBvh target(skinV, targetF);
      const Placement p = clearOf(target, placed, edges, forward, options, retreat);
      placed = p.placed;
      seat.retreat += p.retreat;
      seat.scale *= p.scale;
    };
    const auto anchor = std::find_if(anchors.begin(), anchors.end(),
                                     [&](const PartAnchor& a) { return a.label == part; });
    if (anchor != anchors.end() && anchor->from.rows() >= 3) {
      const Eigen::Matrix4d T =
          Eigen::umeyama(anchor->from.transpose(), anchor->to.transpose(), true);
      for (size_t i = 0; i < vs.size(); ++i)
        placed.row(static_cast<Eigen::Index>(i)) =
            (T.topLeftCorner<3, 3>() * modelled.row(vs[i]).transpose() + T.topRightCorner<3, 1>())
                .transpose();
      seat.anchored = true;
    } else if (round) {
      centreInSocket(placed, V, label, cavity, options.socketGap, seat);
    }
    // A round part clears the skin a viewer sees by retreat and shrink, then its hidden walls
    // by pushing them out and shrinking: retreating it into its walls would sink it through
    // the socket's floor, out of sight.
    clear(round ? seenF : skinF, true);
    if (round && edgesCrossing(TriangleBvh(skinV, skinF), placed, edges) > 0) {
      seat.wallsPushed = pushWallsOut(V, F, modelled, label, cavity, placed, options.socketGap);
      // Walls that could not be pushed without turning a triangle over: the eyeball shrinks
      // about its centre to clear them (a retreat would sink it into the socket's floor).
      skinV = V;
      clear(skinF, false);
    }
    for (size_t i = 0; i < vs.size(); ++i) V.row(vs[i]) = placed.row(static_cast<Eigen::Index>(i));
    const th::MatX3d after = V;
    const TriangleBvh all(after, skinF);
    seat.crossingAfter = edgesCrossing(all, placed, edges);
    out.push_back(seat);
  }
  return out;
}

}  // namespace calibrate
