// Zones of influence by rule (see zone_builder.h).
#include "faps/zone_builder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <set>

#include "common/error.h"
#include "common/json_file.h"
#include "common/landmarks_json.h"
#include "common/point_triangle.h"
#include "faps/face_fapu.h"
#include "faps/fap_table.h"
#include "faps/fapu.h"

namespace faps {
namespace {

using th::InputError;
constexpr double kInf = std::numeric_limits<double>::infinity();

enum class Scale { MW, IRISD, ES };
enum class Mask {
  None,
  UpperLip,
  LowerLip,
  Jaw,
  UpperLidL,
  UpperLidR,
  LowerLidL,
  LowerLidR,
  BrowL,
  BrowR,
  Nose,
  CheekL,
  CheekR,
  TongueTip,
  TongueAll,
  TongueLeft,
  TongueRight,
  IrisL,
  IrisR
};

// Widths of the smooth masks' blends (fractions of the FAPU distance named).
constexpr double kLipSplitBand = 0.2;   // MW0: upper vs lower lip, cheek and nose vs lips
constexpr double kLidSplitBand = 0.15;  // IRISD0: upper vs lower lid, and across the corner line
constexpr double kLidBrowBand = 1.0;    // IRISD0: lid vs brow, lower lid vs cheek
constexpr int kLipSmoothingSteps = 4;   // edge-averaging steps on the mid-lip weights

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

struct Rule {
  const char* point;
  double radius;
  Scale scale;
  Mask mask;
  std::vector<int> faps;
};

// The table: which FAPs each point drives (fap_table.h) and how far its zone reaches.
const std::vector<Rule>& rules() {
  static const std::vector<Rule> kRules = {
      {"2.1", 1.7, Scale::MW, Mask::Jaw, {3, 14, 15}},
      {"2.2", 0.8, Scale::MW, Mask::UpperLip, {4, 17}},
      {"2.3", 0.8, Scale::MW, Mask::LowerLip, {5, 16}},
      {"2.4", 0.75, Scale::MW, Mask::None, {6, 12}},
      {"2.5", 0.75, Scale::MW, Mask::None, {7, 13}},
      {"2.6", 0.8, Scale::MW, Mask::UpperLip, {8}},
      {"2.7", 0.8, Scale::MW, Mask::UpperLip, {9}},
      {"2.8", 0.8, Scale::MW, Mask::LowerLip, {10}},
      {"2.9", 0.8, Scale::MW, Mask::LowerLip, {11}},
      {"2.10", 0.6, Scale::MW, Mask::LowerLip, {18}},
      {"3.1", 1.8, Scale::IRISD, Mask::UpperLidL, {19}},
      {"3.2", 1.8, Scale::IRISD, Mask::UpperLidR, {20}},
      {"3.3", 1.5, Scale::IRISD, Mask::LowerLidL, {21}},
      {"3.4", 1.5, Scale::IRISD, Mask::LowerLidR, {22}},
      {"3.5", 0.6, Scale::IRISD, Mask::IrisL, {29}},
      {"3.6", 0.6, Scale::IRISD, Mask::IrisR, {30}},
      {"4.1", 0.42, Scale::ES, Mask::BrowL, {31, 37}},
      {"4.2", 0.42, Scale::ES, Mask::BrowR, {32, 38}},
      {"4.3", 0.38, Scale::ES, Mask::BrowL, {33}},
      {"4.4", 0.38, Scale::ES, Mask::BrowR, {34}},
      {"4.5", 0.38, Scale::ES, Mask::BrowL, {35}},
      {"4.6", 0.38, Scale::ES, Mask::BrowR, {36}},
      {"5.1", 0.55, Scale::ES, Mask::CheekL, {39}},
      {"5.2", 0.55, Scale::ES, Mask::CheekR, {40}},
      {"5.3", 0.55, Scale::ES, Mask::CheekL, {41}},
      {"5.4", 0.55, Scale::ES, Mask::CheekR, {42}},
      {"6.1", 0.5, Scale::MW, Mask::TongueTip, {43, 44, 45}},
      {"6.2", 10.0, Scale::MW, Mask::TongueAll, {46}},
      {"6.3", 10.0, Scale::MW, Mask::TongueLeft, {47}},
      {"6.4", 10.0, Scale::MW, Mask::TongueRight, {47}},
      {"8.1", 0.8, Scale::MW, Mask::UpperLip, {51}},
      {"8.2", 0.8, Scale::MW, Mask::LowerLip, {52}},
      {"8.3", 0.75, Scale::MW, Mask::None, {53, 59}},
      {"8.4", 0.75, Scale::MW, Mask::None, {54, 60}},
      {"8.5", 0.8, Scale::MW, Mask::UpperLip, {55}},
      {"8.6", 0.8, Scale::MW, Mask::UpperLip, {56}},
      {"8.7", 0.8, Scale::MW, Mask::LowerLip, {57}},
      {"8.8", 0.8, Scale::MW, Mask::LowerLip, {58}},
      {"9.1", 0.15, Scale::ES, Mask::Nose, {61}},
      {"9.2", 0.15, Scale::ES, Mask::Nose, {62}},
      {"9.3", 0.3, Scale::ES, Mask::Nose, {63, 64}},
      {"10.1", 0.6, Scale::ES, Mask::None, {65}},
      {"10.2", 0.6, Scale::ES, Mask::None, {66}},
      {"10.3", 0.6, Scale::ES, Mask::None, {67}},
      {"10.4", 0.6, Scale::ES, Mask::None, {68}},
  };
  return kRules;
}

const std::vector<std::string> kUpperLip = {"2.2", "2.6", "2.7", "8.1",
                                            "8.5", "8.6", "8.9", "8.10"};
const std::vector<std::string> kLowerLip = {"2.3", "2.8", "2.9",  "8.2",
                                            "8.7", "8.8", "2.10", "2.1"};
const std::vector<std::string> kUpperLidL = {"3.1", "3.13", "3.96", "3.97"},
                               kUpperLidR = {"3.2", "3.14", "3.93", "3.92"};
const std::vector<std::string> kLowerLidL = {"3.3", "3.9", "3.98", "3.99"},
                               kLowerLidR = {"3.4", "3.10", "3.95", "3.94"};
const std::vector<std::string> kBrowL = {"4.1", "4.3", "4.5"}, kBrowR = {"4.2", "4.4", "4.6"};
const std::vector<std::string> kInnerLip = {"2.2", "2.3", "2.4", "2.5", "2.6", "2.7", "2.8", "2.9"};
const std::vector<std::string> kOuterLip = {"8.1", "8.2", "8.3", "8.4", "8.5", "8.6", "8.7", "8.8"};
// The four lip contours, corner to corner, and the two corners (inner and outer point).
const std::vector<std::string> kInnerUpperContour = {"2.4", "2.6", "2.2", "2.7", "2.5"};
const std::vector<std::string> kInnerLowerContour = {"2.4", "2.8", "2.3", "2.9", "2.5"};
const std::vector<std::string> kOuterUpperContour = {"8.3", "8.5", "8.1", "8.6", "8.4"};
const std::vector<std::string> kOuterLowerContour = {"8.3", "8.7", "8.2", "8.8", "8.4"};
const std::vector<std::string> kLeftCorners = {"2.4", "8.3"}, kRightCorners = {"2.5", "8.4"};
const std::vector<std::string> kAllLip = {"2.2", "2.3", "2.4", "2.5", "2.6", "2.7", "2.8", "2.9",
                                          "8.1", "8.2", "8.3", "8.4", "8.5", "8.6", "8.7", "8.8"};
const std::vector<std::string> kNose = {"9.1", "9.2", "9.3", "9.4", "9.5", "9.15"};
const std::vector<std::string> kCheekL = {"5.1", "5.3"}, kCheekR = {"5.2", "5.4"};

struct Graph {
  std::vector<std::vector<std::pair<int, double>>> adj;
};

Graph buildGraph(const th::Mesh& mesh, const std::string& meshName) {
  std::map<std::pair<int, int>, int> faceCount;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      int a = mesh.F(f, c), b = mesh.F(f, (c + 1) % 3);
      if (a > b) std::swap(a, b);
      faceCount[{a, b}]++;
    }
  Graph g;
  g.adj.resize(static_cast<size_t>(mesh.vertexCount()));
  for (const auto& [e, n] : faceCount) {
    if (n > 2)
      throw InputError(meshName, 0,
                       "non-manifold mesh: edge " + std::to_string(e.first) + "-" +
                           std::to_string(e.second) + " is shared by " + std::to_string(n) +
                           " faces (zones need a manifold surface)",
                       "faces");
    const double len = (mesh.V.row(e.first) - mesh.V.row(e.second)).norm();
    g.adj[static_cast<size_t>(e.first)].push_back({e.second, len});
    g.adj[static_cast<size_t>(e.second)].push_back({e.first, len});
  }
  return g;
}

std::vector<double> geodesic(const Graph& g, const std::vector<int>& sources, double cutoff) {
  std::vector<double> dist(g.adj.size(), kInf);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (int s : sources) {
    dist[static_cast<size_t>(s)] = 0;
    heap.push({0.0, s});
  }
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > dist[static_cast<size_t>(v)] || d > cutoff) continue;
    for (const auto& [w, len] : g.adj[static_cast<size_t>(v)]) {
      const double nd = d + len;
      if (nd < dist[static_cast<size_t>(w)] && nd <= cutoff) {
        dist[static_cast<size_t>(w)] = nd;
        heap.push({nd, w});
      }
    }
  }
  return dist;
}

Fdp buildFdpFrom(const th::Mesh& mesh, const FeaturePointVertices& points,
                 const std::string& meshName, const std::string& source, ZoneBuildReport* report);

bool isKnownName(const std::string& name) {
  return findFeaturePoint(name) != nullptr ||
         (name.size() == 4 && name.rfind("3.9", 0) == 0 && name[3] >= '2' && name[3] <= '9');
}

}  // namespace

Fdp buildFdp(const th::Mesh& mesh, const FeaturePointVertices& points, const std::string& meshName,
             const std::string& source, ZoneBuildReport* report) {
  auto note = [&](const std::string& s) {
    if (report) report->notes.push_back(s);
  };
  const int n = mesh.vertexCount();
  for (const auto& [name, v] : points) {
    if (!isKnownName(name))
      throw InputError(
          source, 0,
          "'" + name + "' is not an MPEG-4 feature point name (2.1 … 11.6, or 3.92 … 3.99)", name);
    if (v < 0 || v >= n)
      throw InputError(source, 0,
                       "feature point " + name + " is on vertex " + std::to_string(v) +
                           ", outside the mesh's " + std::to_string(n) + " vertices",
                       name);
  }
  FeaturePointVertices withEstimates = points;
  // Heads marked with only the 56 cage landmarks lack the subnasale: the estimate every face
  // gets (face_fapu.h), put on its nearest vertex because an FDP item needs one.
  FeaturePoints known;
  for (const auto& [name, v] : points) known[name] = mesh.V.row(v).transpose();
  if (const auto sn = missingSubnasale(mesh.V, known)) {
    int best = 0;
    double bestD = kInf;
    for (int v = 0; v < n; ++v) {
      const double dv = (mesh.V.row(v).transpose() - *sn).squaredNorm();
      if (dv < bestD) {
        bestD = dv;
        best = v;
      }
    }
    withEstimates["9.15"] = best;
    note("FP 9.15 absent: estimated at vertex " + std::to_string(best) +
         " from the mid-line profile");
  }
  return buildFdpFrom(mesh, withEstimates, meshName, source, report);
}

namespace {
Fdp buildFdpFrom(const th::Mesh& mesh, const FeaturePointVertices& points,
                 const std::string& meshName, const std::string& source, ZoneBuildReport* report) {
  auto note = [&](const std::string& s) {
    if (report) report->notes.push_back(s);
  };
  const int n = mesh.vertexCount();
  for (const char* needed : {"3.1", "3.3", "3.5", "3.6", "9.15", "2.2", "8.3", "8.4"})
    if (!points.count(needed))
      throw InputError(
          source, 0,
          std::string("feature point ") + needed + " is missing; it is needed to measure the FAPU",
          needed);
  const Graph graph = buildGraph(mesh, meshName);
  FeaturePoints positions;
  for (const auto& [name, v] : points) positions[name] = mesh.V.row(v).transpose();
  const Fapu fapu = measureFaceFapu(mesh.V, Fdp{}, positions, source).fapu;
  int componentCount = 0;
  const std::vector<int> component = th::connectedComponents(n, mesh.F, &componentCount);
  const double maxRadius = 1.8 * std::max({fapu.MW0, fapu.ES0, 2.0 * fapu.IRISD0});
  std::map<std::string, std::vector<double>> setCache;
  auto setDistance = [&](const std::vector<std::string>& names) -> const std::vector<double>& {
    std::string key;
    for (const auto& s : names) key += s + ",";
    auto it = setCache.find(key);
    if (it != setCache.end()) return it->second;
    std::vector<int> src;
    for (const auto& s : names)
      if (auto p = points.find(s); p != points.end()) src.push_back(p->second);
    return setCache[key] = src.empty() ? std::vector<double>(static_cast<size_t>(n), kInf)
                                       : geodesic(graph, src, 2 * maxRadius);
  };
  auto componentOf = [&](const char* name) {
    auto it = points.find(name);
    return it == points.end() ? -1 : component[static_cast<size_t>(it->second)];
  };

  Fdp fdp;
  std::set<std::string> driven;
  for (const Rule& rule : rules()) {
    auto it = points.find(rule.point);
    if (it == points.end()) {
      std::string fapList;
      for (int f : rule.faps) fapList += " " + std::to_string(f);
      note(std::string("FP ") + rule.point + " absent: FAPs" + fapList +
           " have no zone on this mesh");
      continue;
    }
    const int c = it->second;
    const Eigen::Vector3d cp = mesh.V.row(c).transpose();
    const double unit = rule.scale == Scale::MW      ? fapu.MW0
                        : rule.scale == Scale::IRISD ? fapu.IRISD0
                                                     : fapu.ES0;
    const double radius = rule.radius * unit;
    const std::vector<double> d = geodesic(graph, {c}, radius);
    // A smooth Voronoi mask: 1 where the vertex is nearer `own` than `other` by at least `band`,
    // 0 where it is nearer `other` by that much, a linear ramp in between, so two zones split by
    // it blend (their masks sum to 1) instead of shearing along a seam. The band is capped at
    // the control point's own distance to `other`, so the point keeps its full weight and the
    // other set's points get none.
    auto nearer = [&](size_t v, const std::vector<std::string>& own,
                      const std::vector<std::string>& other, double band) {
      const double dOwn = setDistance(own)[v], dOther = setDistance(other)[v];
      if (dOwn == kInf && dOther == kInf) return 0.0;
      if (dOther == kInf) return 1.0;
      if (dOwn == kInf) return 0.0;
      const double cap = setDistance(other)[static_cast<size_t>(c)];
      const double b = std::min(band, 0.999 * cap);
      if (!(b > 0)) return dOwn <= dOther ? 1.0 : 0.0;
      // Linear: of all monotone blends over the band it has the least slope, and a slope times
      // the difference of the two zones' displacements is what folds a triangle.
      return std::clamp(0.5 + (dOther - dOwn) / (2.0 * b), 0.0, 1.0);
    };
    // The corner line of an eye (3.7–3.11 or 3.8–3.12): lids stay on their side of it.
    auto cornerLineY = [&](bool left, double x) {
      auto a = points.find(left ? "3.7" : "3.12"), b = points.find(left ? "3.11" : "3.8");
      if (a == points.end() || b == points.end())
        return cp.y() +
               (rule.mask == Mask::UpperLidL || rule.mask == Mask::UpperLidR ? -kInf : kInf);
      const Eigen::Vector3d pa = mesh.V.row(a->second), pb = mesh.V.row(b->second);
      const double t = std::clamp((x - pa.x()) / (pb.x() - pa.x()), 0.0, 1.0);
      return pa.y() + t * (pb.y() - pa.y());
    };
    const std::string pointName = rule.point;
    const bool innerLip =
        std::find(kInnerLip.begin(), kInnerLip.end(), pointName) != kInnerLip.end();
    const bool outerLip =
        std::find(kOuterLip.begin(), kOuterLip.end(), pointName) != kOuterLip.end();
    const double lipBand = kLipSplitBand * fapu.MW0, lidBand = kLidSplitBand * fapu.IRISD0;
    // A lip point's share of the mouth (before the inner/outer split). Mid-lip points: inverse
    // squared distance weights among the points of their own contour (corners included), so the
    // shares are 1 at the point, 0 at the contour's other points and sum to 1 along it; times
    // the upper/lower blend. Corners: the linear split d_other/(d_own + d_other) between the
    // two corners, over the whole mouth (upper and lower lip), so that the corners pulled in
    // or out compress or stretch the mouth evenly rather than folding it next to the corner.
    const bool lipPoint = innerLip || outerLip;
    const bool corner =
        pointName == "2.4" || pointName == "2.5" || pointName == "8.3" || pointName == "8.4";
    const bool leftCorner = pointName == "2.4" || pointName == "8.3";
    const std::vector<std::string>* contour = nullptr;
    bool upperContour = false;
    for (const auto* cset :
         {&kInnerUpperContour, &kInnerLowerContour, &kOuterUpperContour, &kOuterLowerContour})
      if (!corner && std::find(cset->begin(), cset->end(), pointName) != cset->end()) {
        contour = cset;
        upperContour = cset == &kInnerUpperContour || cset == &kOuterUpperContour;
      }
    auto lipShare = [&](size_t v) {
      if (corner) {
        const double own = setDistance(leftCorner ? kLeftCorners : kRightCorners)[v];
        const double other = setDistance(leftCorner ? kRightCorners : kLeftCorners)[v];
        if (own == kInf) return 0.0;
        if (other == kInf) return 1.0;
        return own + other > 0 ? other / (own + other) : 1.0;
      }
      double mine = 0, sum = 0;
      const double eps = 1e-9 * fapu.MW0;
      for (const std::string& q : *contour) {
        const double dq = setDistance({q})[v];
        const double phi = dq == kInf ? 0.0 : 1.0 / (dq * dq + eps * eps);
        sum += phi;
        if (q == pointName) mine = phi;
      }
      const double along = sum > 0 ? mine / sum : 0.0;
      return along * (upperContour ? nearer(v, kUpperLip, kLowerLip, lipBand)
                                   : nearer(v, kLowerLip, kUpperLip, lipBand));
    };
    std::vector<int> zone;
    std::vector<double> weights;
    std::vector<double> dense(static_cast<size_t>(n), 0.0);
    for (int v = 0; v < n; ++v) {
      const size_t vs = static_cast<size_t>(v);
      const Eigen::Vector3d p = mesh.V.row(v).transpose();
      double w = 0;
      if (lipPoint) {
        // Lips: weight = (share along the lip) × (fall-off away from the mouth). The fall-off
        // is one raised cosine of the distance to the nearest lip point, the same for every lip
        // item, so items whose shares sum to 1 move the mouth as one piece when a stream sends
        // them the same value instead of adding up where their zones overlap.
        const double dLips = setDistance(kAllLip)[vs];
        if (!(dLips <= radius)) continue;
        w = 0.5 * (1.0 + std::cos(std::numbers::pi * dLips / radius)) * lipShare(vs);
      } else {
        if (!(d[vs] <= radius)) continue;
        // The fall-off: a raised cosine of the geodesic distance, 1 at the point and flat (C¹)
        // at the radius, so the zone's edge does not shear.
        w = rule.mask == Mask::IrisL || rule.mask == Mask::IrisR
                ? 1.0
                : 0.5 * (1.0 + std::cos(std::numbers::pi * d[vs] / radius));
      }
      switch (lipPoint ? Mask::None : rule.mask) {
        case Mask::None:
          break;
        case Mask::UpperLip:
          w *= nearer(vs, kUpperLip, kLowerLip, lipBand);
          break;
        case Mask::LowerLip:
        case Mask::Jaw:
          w *= nearer(vs, kLowerLip, kUpperLip, lipBand);
          break;
        case Mask::UpperLidL:
        case Mask::UpperLidR: {
          const bool left = rule.mask == Mask::UpperLidL;
          w *= smoothstep(0.5 + (p.y() - cornerLineY(left, p.x())) / lidBand) *
               nearer(vs, left ? kUpperLidL : kUpperLidR, left ? kLowerLidL : kLowerLidR, lidBand) *
               nearer(vs, left ? kUpperLidL : kUpperLidR, left ? kBrowL : kBrowR,
                      kLidBrowBand * fapu.IRISD0);
          break;
        }
        case Mask::LowerLidL:
        case Mask::LowerLidR: {
          const bool left = rule.mask == Mask::LowerLidL;
          w *= smoothstep(0.5 + (cornerLineY(left, p.x()) - p.y()) / lidBand) *
               nearer(vs, left ? kLowerLidL : kLowerLidR, left ? kUpperLidL : kUpperLidR, lidBand) *
               nearer(vs, left ? kLowerLidL : kLowerLidR, left ? kCheekL : kCheekR,
                      kLidBrowBand * fapu.IRISD0);
          break;
        }
        // Brows and cheeks fade out over the lids (their fall-off reaches them) rather than
        // stopping at a mask edge; a little lid motion is what a real brow or cheek does too.
        case Mask::BrowL:
        case Mask::BrowR:
          w *= component[vs] == component[static_cast<size_t>(c)] ? 1.0 : 0.0;
          break;
        case Mask::Nose:
          w *= nearer(vs, kNose, kUpperLip, lipBand);
          break;
        case Mask::CheekL:
        case Mask::CheekR: {
          const auto& own = rule.mask == Mask::CheekL ? kCheekL : kCheekR;
          w *= nearer(vs, own, kUpperLip, lipBand) * nearer(vs, own, kLowerLip, lipBand);
          break;
        }
        case Mask::TongueTip:
        case Mask::TongueAll:
          break;  // every tongue vertex the geodesic reaches
        case Mask::TongueLeft:
          w *= nearer(vs, {"6.3"}, {"6.4"}, kInf);
          break;
        case Mask::TongueRight:
          w *= nearer(vs, {"6.4"}, {"6.3"}, kInf);
          break;
        case Mask::IrisL:
        case Mask::IrisR:
          // Pupil dilation: the iris region in front of a separate eyeball (Euclidean: the
          // eyeball's surface around the pupil), fading out at its rim.
          w = component[vs] == component[static_cast<size_t>(c)] && component[vs] != 0 &&
                      (p - cp).norm() <= radius
                  ? 0.5 * (1.0 + std::cos(std::numbers::pi * (p - cp).norm() / radius))
                  : 0.0;
          break;
      }
      // Inner (2.2–2.9) and outer (8.1–8.8) lip items share the lips across the red margin:
      // the inner item's mask falls from 1 on the inner contour to 0 on the outer contour and
      // the outer item's rises in step (the masks sum to 1 there), so a stream that sends both
      // contours (or lip coupling that copies one to the other) moves each point once, and
      // different inner and outer values bend the lip instead of tearing it.
      if (innerLip) w *= nearer(vs, kInnerLip, kOuterLip, kInf);
      if (outerLip) w *= nearer(vs, kOuterLip, kInnerLip, kInf);
      dense[vs] = w;
    }
    // Mid-lip weights multiply a share, two masks and the fall-off; a few Jacobi steps of edge
    // averaging take out the kinks where those meet on the lips' small triangles (a kink's slope
    // times a large value is a fold: Greta's inner lower lip at −362 with the outer at −120).
    // The weights stay in [0, 1] and the rig normalises by the control vertex's weight, so the
    // point still moves by value × FAPU. Corners keep their linear split unsmoothed.
    for (int step = 0; lipPoint && !corner && step < kLipSmoothingSteps; ++step) {
      std::vector<double> next = dense;
      for (size_t v = 0; v < dense.size(); ++v) {
        const auto& nb = graph.adj[v];
        if (nb.empty()) continue;
        double sum = 0;
        for (const auto& [u, len] : nb) sum += dense[static_cast<size_t>(u)];
        next[v] = 0.5 * dense[v] + 0.5 * sum / static_cast<double>(nb.size());
      }
      dense.swap(next);
    }
    if (!(dense[static_cast<size_t>(c)] >= 1e-6)) {
      // A mask took the control vertex out of its own zone (closed eyes: 3.1 on 3.3, so
      // "nearer the upper lid" is a tie). It moves by value × FAPU by definition: full weight.
      dense[static_cast<size_t>(c)] = 1.0;
      note(std::string("FP ") + rule.point +
           ": the control vertex was masked out of its zone; kept");
    }
    for (int v = 0; v < n; ++v) {
      const double w = std::round(dense[static_cast<size_t>(v)] * 1e6) *
                       1e-6;  // six decimals: small file, exact reread
      if (w > 0) {
        zone.push_back(v);
        weights.push_back(w);
      }
    }
    if (rule.mask == Mask::Jaw) {
      // The lower teeth and the tongue ride on the jaw.
      std::set<int> riders;
      for (const char* name : {"9.9", "9.11", "6.1", "6.2"}) {
        const int comp = componentOf(name);
        if (comp >= 0 && comp != component[static_cast<size_t>(c)]) riders.insert(comp);
      }
      // Rigid riders: full weight (the zone is in vertex order, so they append in order).
      std::vector<std::pair<int, double>> merged;
      for (size_t k = 0; k < zone.size(); ++k) merged.push_back({zone[k], weights[k]});
      for (int v = 0; v < n; ++v)
        if (riders.count(component[static_cast<size_t>(v)])) merged.push_back({v, 1.0});
      std::sort(merged.begin(), merged.end());
      zone.clear();
      weights.clear();
      for (auto [v, w] : merged) {
        zone.push_back(v);
        weights.push_back(w);
      }
      if (!riders.empty())
        note("FP 2.1: the jaw zone carries " + std::to_string(riders.size()) +
             " separate part(s) (lower teeth, tongue)");
    }
    if ((rule.mask == Mask::IrisL || rule.mask == Mask::IrisR) &&
        component[static_cast<size_t>(c)] == 0) {
      note(std::string("FP ") + rule.point +
           ": the eye is part of the skin; pupil dilation has no zone");
      continue;
    }
    FdpItem item;
    item.name = rule.point;
    item.controlVertex = c;
    item.affects = meshName;
    item.indices = zone;
    item.weights = weights;
    for (int f : rule.faps) item.influences.push_back({f, InfluenceType::Sph, 0.5});
    note(std::string("FP ") + rule.point + ": zone of " + std::to_string(zone.size()) +
         " vertices (radius " + std::to_string(radius) + ")");
    driven.insert(rule.point);
    fdp.items.push_back(std::move(item));
  }
  // Every other given point becomes an item without a zone, so the FDP carries them all.
  auto addStatic = [&](const std::string& name) {
    if (driven.count(name)) return;
    auto it = points.find(name);
    if (it == points.end()) return;
    FdpItem item;
    item.name = name;
    item.controlVertex = it->second;
    item.affects = meshName;
    fdp.items.push_back(std::move(item));
    driven.insert(name);
  };
  for (const FeaturePointInfo& info : featurePointTable()) addStatic(std::string(info.name));
  for (const auto& [name, v] : points) addStatic(name);
  // Ranges of motion, where a stream asks for more than the face has room for; each bound is a
  // fraction of a distance between two of its points (th_fold_probe measured them fold-free on
  // every shared stream, content/README.md "Folds"): the inner brows squeezed past each other
  // or dropped onto the lids, the lower lip and the corners pulled down onto the chin, the jaw
  // thrust through the neck.
  struct RangeRule {
    int fap;
    const char *a, *b;
    double lower, upper;  // fractions of |a − b|; 0: no bound on that side
  };
  static const RangeRule kRanges[] = {
      {14, "2.1", "2.3", 0.2, 0.2}, {18, "2.1", "2.3", 0.2, 0.2},  {37, "4.1", "4.2", 0, 0.25},
      {38, "4.1", "4.2", 0, 0.25},  {31, "4.1", "3.1", 0.3, 0.46}, {32, "4.2", "3.2", 0.3, 0.46},
      {5, "2.3", "2.1", 0.25, 0},   {10, "2.3", "2.1", 0.25, 0},   {11, "2.3", "2.1", 0.25, 0},
      {52, "2.3", "2.1", 0.25, 0},  {57, "2.3", "2.1", 0.25, 0},   {58, "2.3", "2.1", 0.25, 0},
      {16, "2.3", "2.1", 0.15, 0},  {12, "2.3", "2.1", 0.15, 0},   {13, "2.3", "2.1", 0.15, 0},
      {59, "2.3", "2.1", 0.15, 0},  {60, "2.3", "2.1", 0.15, 0},
  };
  for (const RangeRule& r : kRanges) {
    auto a = points.find(r.a), b = points.find(r.b);
    if (a == points.end() || b == points.end()) continue;
    const double length = (mesh.V.row(a->second) - mesh.V.row(b->second)).norm();
    const double unitLength = fapu.unitValue(fapInfo(r.fap).unit);
    const FapRange range{r.fap, r.lower > 0 ? -std::round(r.lower * length / unitLength) : -kInf,
                         r.upper > 0 ? std::round(r.upper * length / unitLength) : kInf};
    fdp.ranges.push_back(range);
    note("FAP " + std::to_string(r.fap) + " " + std::string(fapInfo(r.fap).name) +
         ": range of motion [" + std::to_string(range.min) + ", " + std::to_string(range.max) +
         "]");
  }
  FdpHeaderFapu header;
  header.ES0 = fapu.ES0;
  header.IRISD0 = fapu.IRISD0;
  header.ENS0 = fapu.ENS0;
  header.MNS0 = fapu.MNS0;
  header.MW0 = fapu.MW0;
  fdp.headerFapu = header;
  return fdp;
}
}  // namespace

FeaturePointVertices readFeaturePointVertices(const std::string& path, const th::Mesh& mesh,
                                              double maxOffSurface) {
  th::LandmarksFormat format;
  format.featurePointsKey = true;
  format.refuseName = [](const std::string& name) -> std::string {
    return isKnownName(name) ? "" : "is not an MPEG-4 feature point name";
  };
  const double diag = mesh.vertexCount() > 0 ? th::boundingBox(mesh.V).extent().norm() : 1.0;
  FeaturePointVertices out;
  for (const th::MarkedPoint& m : th::readLandmarksJson(path, mesh.vertexCount(), format)) {
    int vertex = m.vertex;
    if (m.position) {
      const Eigen::Vector3d& q = *m.position;
      if (vertex >= 0) {
        const double off = (mesh.V.row(vertex).transpose() - q).norm();
        if (off > maxOffSurface * diag)
          throw InputError(path, 0,
                           "feature point " + m.name + ": position is " + std::to_string(off) +
                               " away from its vertex " + std::to_string(vertex),
                           m.field + ".position");
      } else {
        const double best = th::distanceToMesh(mesh.V, mesh.F, q);
        if (best > maxOffSurface * diag)
          throw InputError(path, 0,
                           "feature point " + m.name + " is not on the surface: it lies " +
                               std::to_string(best) + " from the mesh (limit " +
                               std::to_string(maxOffSurface * diag) + ")",
                           m.field + ".position");
        double bestV = kInf;
        for (int v = 0; v < mesh.vertexCount(); ++v) {
          const double dv = (mesh.V.row(v).transpose() - q).squaredNorm();
          if (dv < bestV) {
            bestV = dv;
            vertex = v;
          }
        }
      }
    }
    out[m.name] = vertex;
  }
  return out;
}

}  // namespace faps
