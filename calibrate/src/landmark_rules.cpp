#include "calibrate/landmark_rules.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <unordered_map>
#include <unordered_set>

#include "calibrate/lid_rim.h"
#include "calibrate/triangle_bvh.h"

namespace calibrate {
namespace {

unsigned long long directedKey(int a, int b) {
  return (static_cast<unsigned long long>(static_cast<unsigned>(a)) << 32) |
         static_cast<unsigned>(b);
}

// Open boundary loops (vertex cycles along directed edges without their opposite). A vertex
// where two loops touch is followed along its first open edge; a chain that does not close is
// dropped.
std::vector<std::vector<int>> boundaryLoops(const th::MatX3i& F, int vertexCount) {
  std::unordered_set<unsigned long long> directed;
  directed.reserve(static_cast<size_t>(F.rows()) * 3);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) directed.insert(directedKey(F(f, k), F(f, (k + 1) % 3)));
  std::vector<int> next(static_cast<size_t>(vertexCount), -1);
  for (const unsigned long long e : directed) {
    const int a = static_cast<int>(e >> 32), b = static_cast<int>(e & 0xffffffffULL);
    if (!directed.count(directedKey(b, a)) && next[static_cast<size_t>(a)] < 0)
      next[static_cast<size_t>(a)] = b;
  }
  std::vector<std::vector<int>> loops;
  std::vector<char> seen(static_cast<size_t>(vertexCount), 0);
  for (int s = 0; s < vertexCount; ++s) {
    if (next[static_cast<size_t>(s)] < 0 || seen[static_cast<size_t>(s)]) continue;
    std::vector<int> loop;
    int v = s;
    while (v >= 0 && !seen[static_cast<size_t>(v)]) {
      seen[static_cast<size_t>(v)] = 1;
      loop.push_back(v);
      v = next[static_cast<size_t>(v)];
    }
    if (v == s && loop.size() >= 6) loops.push_back(std::move(loop));
  }
  return loops;
}

// The front profile: the head's most forward point (largest z) per height bin of the cut at
// x = x0, bins of `step` from yLo; NaN where the cut has no point.
struct Profile {
  double yLo = 0, step = 1, x0 = 0;
  std::vector<double> z;
  double y(int b) const { return yLo + (b + 0.5) * step; }
  int bin(double yy) const { return static_cast<int>(std::floor((yy - yLo) / step)); }
  bool ok(int b) const { return b >= 0 && b < static_cast<int>(z.size()) && !std::isnan(z[b]); }
};

Profile frontProfile(const th::MatX3d& Vg, const th::MatX3i& F, double x0, double yLo, double yHi,
                     double step) {
  Profile p;
  p.yLo = yLo;
  p.step = step;
  p.x0 = x0;
  p.z.assign(static_cast<size_t>(std::max(1.0, std::ceil((yHi - yLo) / step))),
             std::numeric_limits<double>::quiet_NaN());
  for (int f = 0; f < F.rows(); ++f) {
    Eigen::Vector2d q[2];
    int n = 0;
    for (int k = 0; k < 3 && n < 2; ++k) {
      const Eigen::Vector3d a = Vg.row(F(f, k)), b = Vg.row(F(f, (k + 1) % 3));
      if ((a.x() - x0) * (b.x() - x0) > 0 || a.x() == b.x()) continue;
      const double t = (x0 - a.x()) / (b.x() - a.x());
      if (t < 0 || t > 1) continue;
      const Eigen::Vector3d m = a + t * (b - a);
      q[n++] = Eigen::Vector2d(m.y(), m.z());
    }
    if (n < 2) continue;
    const int steps = 1 + static_cast<int>((q[1] - q[0]).norm() / (0.5 * step));
    for (int k = 0; k <= steps; ++k) {
      const Eigen::Vector2d m = q[0] + (q[1] - q[0]) * (static_cast<double>(k) / steps);
      const int b = p.bin(m.x());
      if (b < 0 || b >= static_cast<int>(p.z.size())) continue;
      double& z = p.z[static_cast<size_t>(b)];
      if (std::isnan(z) || m.y() > z) z = m.y();
    }
  }
  return p;
}

// argmax (sign +1) or argmin (−1) of z over the bins with y in [y0, y1]; −1 when none.
int extremeBin(const Profile& p, double y0, double y1, double sign) {
  int best = -1;
  for (int b = std::max(0, p.bin(y0)); b <= std::min<int>(p.bin(y1), p.z.size() - 1); ++b)
    if (p.ok(b) && (best < 0 || sign * p.z[b] > sign * p.z[best])) best = b;
  return best;
}

// The bin between a and b deepest below (behind) their chord; −1 when none.
int deepestBelowChord(const Profile& p, int a, int b) {
  if (a < 0 || b < 0) return -1;
  if (a > b) std::swap(a, b);
  int best = -1;
  double depth = 0;
  for (int k = a + 1; k < b; ++k) {
    if (!p.ok(k)) continue;
    const double t = static_cast<double>(k - a) / (b - a);
    const double d = p.z[a] + t * (p.z[b] - p.z[a]) - p.z[k];
    if (d > depth) depth = d, best = k;
  }
  return best;
}

template <class IndexOf, class Add>
void midlineRules(const th::MatX3d& Vg, const th::MatX3i& F, const std::vector<Eigen::Vector3d>& c,
                  double H, const IndexOf& indexOf, const Add& add) {
  const int i93 = indexOf("9.3"), i912 = indexOf("9.12"), i81 = indexOf("8.1"),
            i22 = indexOf("2.2"), i82 = indexOf("8.2"), i210 = indexOf("2.10"),
            i21 = indexOf("2.1"), i41 = indexOf("4.1"), i42 = indexOf("4.2");
  if (std::min({i93, i912, i81, i22, i82, i210, i21, i41, i42}) < 0) return;
  const auto C = [&](int i) { return c[static_cast<size_t>(i)]; };
  double x0 = 0;
  for (const int i : {i93, i912, i81, i22, i82, i210, i21}) x0 += C(i).x() / 7;
  const double step = 0.004 * H;
  const Profile p = frontProfile(Vg, F, x0, C(i21).y() - 0.1 * H, C(i41).y() + 0.15 * H, step);
  const int pron = extremeBin(p, C(i93).y() - 0.08 * H, C(i93).y() + 0.08 * H, 1);
  if (pron < 0) return;
  // Nasion: the deepest point behind the chord from the pronasale to the glabella (the most
  // forward point at brow height).
  const double browY = (C(i41).y() + C(i42).y()) / 2;
  const int glabella = extremeBin(p, browY - 0.03 * H, browY + 0.06 * H, 1);
  const int nasion = deepestBelowChord(p, pron, glabella);
  const auto snap = [&](int index, double y, const char* rule) {
    const int b = p.bin(y);
    if (!p.ok(b)) return;
    const Eigen::Vector3d q(x0, y, p.z[static_cast<size_t>(b)]);
    int v = 0;
    (Vg.rowwise() - q.transpose()).rowwise().squaredNorm().minCoeff(&v);
    if ((Vg.row(v).transpose() - q).norm() < 0.03 * H) add(index, v, rule, false);
  };
  const auto between = [&](int a, int b, double f) { return p.y(a) + f * (p.y(b) - p.y(a)); };
  snap(i93, p.y(pron), "midsagittal profile: pronasale (most forward)");
  if (nasion >= 0)
    snap(i912, between(nasion, pron, 0.53), "midsagittal profile: 53 % nasion → pronasale");
  // The lips' and chin's profile rules (stomion, 8.1, 8.2, pogonion, gnathion) were tried and
  // were worse than the fit on the shared heads (docs/landmarks.md): not used.
}

}  // namespace

std::vector<RuleAnchor> findRuleAnchors(const th::Mesh& head, const Similarity& toHead,
                                        const std::vector<Eigen::Vector3d>& carried,
                                        const std::vector<std::string>& names,
                                        const th::MatX3d& genericPoints, double height,
                                        bool lidRule) {
  std::vector<RuleAnchor> out;
  const int nv = static_cast<int>(head.V.rows());
  if (nv == 0 || carried.size() != names.size()) return out;
  const double H = height / toHead.scale;  // generic units
  th::MatX3d Vg(nv, 3);
  for (int i = 0; i < nv; ++i) Vg.row(i) = toHead.inverse(head.V.row(i).transpose()).transpose();
  std::vector<Eigen::Vector3d> c(carried.size());
  for (size_t i = 0; i < carried.size(); ++i) c[i] = toHead.inverse(carried[i]);
  const auto indexOf = [&](const std::string& n) {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return static_cast<int>(i);
    return -1;
  };
  const auto add = [&](int index, int vertex, const std::string& rule, bool eyeRing) {
    RuleAnchor a;
    a.eyeRing = eyeRing;
    a.index = index;
    a.vertex = vertex;
    a.position = head.V.row(vertex).transpose();
    a.rule = rule;
    out.push_back(a);
  };

  int componentCount = 0;
  const std::vector<int> label = th::connectedComponents(nv, head.F, &componentCount);
  // Skin edges per vertex (the lid rule walks them; the ear rule's flaps are grown along them).
  std::vector<int> skinFaces;
  for (int f = 0; f < head.F.rows(); ++f)
    if (label[static_cast<size_t>(head.F(f, 0))] == 0) skinFaces.push_back(f);
  th::MatX3i skinF(static_cast<Eigen::Index>(skinFaces.size()), 3);
  for (size_t k = 0; k < skinFaces.size(); ++k)
    skinF.row(static_cast<Eigen::Index>(k)) = head.F.row(skinFaces[k]);
  std::vector<std::vector<int>> adjacency(static_cast<size_t>(nv));
  for (int f = 0; f < skinF.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      adjacency[static_cast<size_t>(skinF(f, k))].push_back(skinF(f, (k + 1) % 3)),
          adjacency[static_cast<size_t>(skinF(f, (k + 1) % 3))].push_back(skinF(f, k));

  // Eye rings: from the eye-opening loops of the skin (an eyeball shell's rim is not a lid);
  // where the skin has no opening, from the lids seen from the front (lid_rim.h).
  std::vector<char> pupilPlaced(names.size(), 0);
  std::unique_ptr<TriangleBvh> wholeBvh;  // skin and parts: the lid rule's view from the front
  const std::vector<std::vector<int>> loops = boundaryLoops(head.F, nv);
  for (const int side : {1, -1}) {
    std::vector<int> ring;
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i].rfind("3.", 0) == 0 && names[i] != "3.5" && names[i] != "3.6" &&
          side * genericPoints(static_cast<Eigen::Index>(i), 0) > 0)
        ring.push_back(static_cast<int>(i));
    if (ring.size() < 4) continue;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const int i : ring) {
      centre += c[static_cast<size_t>(i)];
      lo = std::min(lo, c[static_cast<size_t>(i)].x());
      hi = std::max(hi, c[static_cast<size_t>(i)].x());
    }
    centre /= static_cast<double>(ring.size());
    const double span = hi - lo;
    // The generic's ring: corners at its x-extremes, the rest split by the corner line into the
    // upper and the lower lid, each in x order; the r-th of n sits at (r + 1)/(n + 1) of the span.
    int gMin = ring[0], gMax = ring[0];
    for (const int i : ring) {
      if (genericPoints(i, 0) < genericPoints(gMin, 0)) gMin = i;
      if (genericPoints(i, 0) > genericPoints(gMax, 0)) gMax = i;
    }
    std::vector<int> lids[2];  // [0] upper, [1] lower
    {
      const Eigen::Vector3d g0 = genericPoints.row(gMin).transpose(),
                            g1 = genericPoints.row(gMax).transpose();
      for (const int i : ring) {
        if (i == gMin || i == gMax) continue;
        const double f = (genericPoints(i, 0) - g0.x()) / (g1.x() - g0.x());
        const double yLine = g0.y() + f * (g1.y() - g0.y());
        lids[genericPoints(i, 1) > yLine ? 0 : 1].push_back(i);
      }
      for (std::vector<int>& lid : lids)
        std::sort(lid.begin(), lid.end(),
                  [&](int a, int b) { return genericPoints(a, 0) < genericPoints(b, 0); });
    }
    const auto share = [](size_t r, size_t n) { return static_cast<double>(r + 1) / (n + 1); };
    const std::vector<int>* best = nullptr;
    double bestD = 0.1 * H;
    for (const std::vector<int>& L : loops) {
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      double a = std::numeric_limits<double>::infinity(), b = -a;
      for (const int v : L) {
        m += Vg.row(v).transpose();
        a = std::min(a, Vg(v, 0));
        b = std::max(b, Vg(v, 0));
      }
      m /= static_cast<double>(L.size());
      const double d = (m - centre).norm();
      if (label[static_cast<size_t>(L[0])] == 0 && L.size() >= 8 && b - a > 0.5 * span &&
          b - a < 1.8 * span && d < bestD)
        bestD = d, best = &L;
    }
    if (!best && !lidRule) continue;
    if (!best) {
      if (!wholeBvh) wholeBvh = std::make_unique<TriangleBvh>(Vg, head.F);
      LidRimInput in;
      in.V = &Vg;
      in.F = &head.F;
      in.label = &label;
      in.bvh = wholeBvh.get();
      in.skinNeighbours = &adjacency;
      in.centre = centre;
      in.xLo = lo;
      in.xHi = hi;
      in.height = H;
      for (int k = 0; k < 2; ++k)
        for (size_t r = 0; r < lids[k].size(); ++r)
          (k == 0 ? in.upperShares : in.lowerShares).push_back(share(r, lids[k].size()));
      const LidRim rim = findLidRim(in);
      if (!rim.found) continue;
      const std::string what = rim.closed ? "lid closure line: " : "front-view lid rim: ";
      add(gMin, rim.cornerLo, what + "corner (x-extreme)", true);
      add(gMax, rim.cornerHi, what + "corner (x-extreme)", true);
      for (int k = 0; k < 2; ++k)
        for (size_t r = 0; r < lids[k].size(); ++r)
          add(lids[k][r], (k == 0 ? rim.upper : rim.lower)[r],
              what + (rim.closed ? (k == 0 ? "upper lid, one row above the line"
                                           : "lower lid, just below the line")
                                 : "lid at its share of the x span"),
              true);
      if (rim.pupil >= 0) {
        const int i = indexOf(side > 0 ? "3.5" : "3.6");
        if (i >= 0 && side * genericPoints(i, 0) > 0) {
          add(i, rim.pupil, "lid closure line: pupil on the line at mid-eye", false);
          pupilPlaced[static_cast<size_t>(i)] = 1;
        }
      }
      continue;
    }
    const std::vector<int>& L = *best;
    const int n = static_cast<int>(L.size());
    int iMin = 0, iMax = 0;
    for (int k = 1; k < n; ++k) {
      if (Vg(L[static_cast<size_t>(k)], 0) < Vg(L[static_cast<size_t>(iMin)], 0)) iMin = k;
      if (Vg(L[static_cast<size_t>(k)], 0) > Vg(L[static_cast<size_t>(iMax)], 0)) iMax = k;
    }
    const double x0 = Vg(L[static_cast<size_t>(iMin)], 0), x1 = Vg(L[static_cast<size_t>(iMax)], 0);
    std::vector<int> chainA, chainB;  // iMin → iMax forward, and back
    for (int k = iMin; k != iMax; k = (k + 1) % n) chainA.push_back(L[static_cast<size_t>(k)]);
    for (int k = iMax; k != iMin; k = (k + 1) % n) chainB.push_back(L[static_cast<size_t>(k)]);
    const auto meanY = [&](const std::vector<int>& ch) {
      double s = 0;
      for (const int v : ch) s += Vg(v, 1);
      return s / std::max<size_t>(ch.size(), 1);
    };
    const std::vector<int>& upper = meanY(chainA) > meanY(chainB) ? chainA : chainB;
    const std::vector<int>& lower = &upper == &chainA ? chainB : chainA;
    add(gMin, L[static_cast<size_t>(iMin)], "eye-opening loop: corner (x-extreme)", true);
    add(gMax, L[static_cast<size_t>(iMax)], "eye-opening loop: corner (x-extreme)", true);
    for (int k = 0; k < 2; ++k) {
      const std::vector<int>& lid = lids[k];
      const std::vector<int>& chain = k == 0 ? upper : lower;
      if (chain.size() < 2) continue;
      for (size_t r = 0; r < lid.size(); ++r) {
        const double target = x0 + (x1 - x0) * share(r, lid.size());
        int bestV = -1;
        double dx = std::numeric_limits<double>::infinity();
        for (size_t j = 1; j < chain.size(); ++j) {
          const double d = std::abs(Vg(chain[j], 0) - target);
          if (d < dx) dx = d, bestV = chain[j];
        }
        if (bestV >= 0)
          add(lid[r], bestV, "eye-opening loop: lid at its share of the x span", true);
      }
    }
  }

  // Pupils: the frontmost vertex of the small components near the carried pupil.
  if (componentCount > 1) {
    std::vector<Eigen::Vector3d> lo(static_cast<size_t>(componentCount),
                                    Eigen::Vector3d::Constant(1e300)),
        hi(static_cast<size_t>(componentCount), Eigen::Vector3d::Constant(-1e300));
    for (int v = 0; v < nv; ++v) {
      const size_t l = static_cast<size_t>(label[static_cast<size_t>(v)]);
      lo[l] = lo[l].cwiseMin(Vg.row(v).transpose());
      hi[l] = hi[l].cwiseMax(Vg.row(v).transpose());
    }
    for (const char* pupil : {"3.5", "3.6"}) {
      const int i = indexOf(pupil);
      if (i < 0 || pupilPlaced[static_cast<size_t>(i)]) continue;
      const Eigen::Vector3d p = c[static_cast<size_t>(i)];
      std::vector<char> near(static_cast<size_t>(componentCount), 0);
      for (int l = 1; l < componentCount; ++l)
        near[static_cast<size_t>(l)] =
            (hi[static_cast<size_t>(l)] - lo[static_cast<size_t>(l)]).norm() < 0.3 * H &&
            ((hi[static_cast<size_t>(l)] + lo[static_cast<size_t>(l)]) / 2 - p).norm() < 0.1 * H;
      int bestV = -1;
      for (int v = 0; v < nv; ++v)
        if (near[static_cast<size_t>(label[static_cast<size_t>(v)])] &&
            (bestV < 0 || Vg(v, 2) > Vg(bestV, 2)))
          bestV = v;
      if (bestV >= 0) add(i, bestV, "frontmost vertex of the eyeball", false);
    }
  }

  // Ears: the pinna is what a ray toward the midline leaves and meets again (the skin alone:
  // eyeballs or teeth behind the face must not count). Of the flaps found, the largest
  // connected one is the ear.
  const TriangleBvh bvh(Vg, skinF);
  const th::MatX3d normals = th::vertexNormals(Vg, skinF);
  double orient = 0;  // +1 when the normals point outward
  {
    const Eigen::Vector3d m = Vg.colwise().mean().transpose();
    for (int v = 0; v < nv; ++v) orient += normals.row(v).dot(Vg.row(v) - m.transpose());
    orient = orient < 0 ? -1 : 1;
  }
  for (const auto& [topName, lobeName] : {std::pair<const char*, const char*>{"10.1", "10.5"},
                                          std::pair<const char*, const char*>{"10.2", "10.6"}}) {
    const int iTop = indexOf(topName), iLobe = indexOf(lobeName);
    if (iTop < 0 || iLobe < 0) continue;
    const Eigen::Vector3d m = (c[static_cast<size_t>(iTop)] + c[static_cast<size_t>(iLobe)]) / 2;
    const double side = m.x() > 0 ? 1 : -1;
    std::vector<char> pinna(static_cast<size_t>(nv), 0);
    for (int v = 0; v < nv; ++v) {
      if (label[static_cast<size_t>(v)] != 0 || side * Vg(v, 0) <= 0) continue;
      if (std::abs(Vg(v, 1) - m.y()) > 0.25 * H || std::abs(Vg(v, 2) - m.z()) > 0.15 * H) continue;
      const Eigen::Vector3d o = Vg.row(v).transpose();
      pinna[static_cast<size_t>(v)] =
          !bvh.intersect(o, Eigen::Vector3d(-side, 0, 0), 1e-3 * H, 0.2 * H).empty();
    }
    std::vector<int> biggest, cluster, stack;
    std::vector<char> seen(static_cast<size_t>(nv), 0);
    for (int s = 0; s < nv; ++s) {
      if (!pinna[static_cast<size_t>(s)] || seen[static_cast<size_t>(s)]) continue;
      cluster.clear();
      stack = {s};
      seen[static_cast<size_t>(s)] = 1;
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        cluster.push_back(v);
        for (const int w : adjacency[static_cast<size_t>(v)])
          if (pinna[static_cast<size_t>(w)] && !seen[static_cast<size_t>(w)])
            seen[static_cast<size_t>(w)] = 1, stack.push_back(w);
      }
      if (cluster.size() > biggest.size()) biggest = cluster;
    }
    if (biggest.size() < 5) continue;
    // Near the carried points only (they are within ~0.14 of the height on the shared heads).
    int top = -1, lobe = -1;
    const Eigen::Vector3d cTop = c[static_cast<size_t>(iTop)],
                          cLobe = c[static_cast<size_t>(iLobe)];
    for (const int v : biggest) {
      const double ny = orient * normals(v, 1);
      const Eigen::Vector3d p = Vg.row(v).transpose();
      if (ny > 0 && (p - cTop).norm() < 0.15 * H && (top < 0 || p.y() > Vg(top, 1))) top = v;
      if (ny < 0 && (p - cLobe).norm() < 0.15 * H && (lobe < 0 || p.y() < Vg(lobe, 1))) lobe = v;
    }
    if (top >= 0) add(iTop, top, "ear rule: highest up-facing vertex of the pinna", false);
    if (lobe >= 0) add(iLobe, lobe, "ear rule: lowest down-facing vertex of the pinna", false);
  }

  // Midline points from the front profile, cut at the midline the carried points give.
  midlineRules(Vg, skinF, c, H, indexOf, add);
  return out;
}

}  // namespace calibrate
