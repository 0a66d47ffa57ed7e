// Zones of influence by rule (see zone_builder.h).
#include "faps/zone_builder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <set>

#include "common/error.h"
#include "common/json_file.h"
#include "faps/fap_table.h"
#include "faps/fapu.h"

namespace faps {
namespace {

using th::InputError;
constexpr double kInf = std::numeric_limits<double>::infinity();

enum class Scale { MW, IRISD, ES };
enum class Mask {
  None, UpperLip, LowerLip, Jaw, UpperLidL, UpperLidR, LowerLidL, LowerLidR, BrowL, BrowR, Nose,
  CheekL, CheekR, TongueTip, TongueAll, TongueLeft, TongueRight, IrisL, IrisR
};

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
      {"2.2", 0.65, Scale::MW, Mask::UpperLip, {4, 17}},
      {"2.3", 0.65, Scale::MW, Mask::LowerLip, {5, 16}},
      {"2.4", 0.55, Scale::MW, Mask::None, {6, 12}},
      {"2.5", 0.55, Scale::MW, Mask::None, {7, 13}},
      {"2.6", 0.55, Scale::MW, Mask::UpperLip, {8}},
      {"2.7", 0.55, Scale::MW, Mask::UpperLip, {9}},
      {"2.8", 0.55, Scale::MW, Mask::LowerLip, {10}},
      {"2.9", 0.55, Scale::MW, Mask::LowerLip, {11}},
      {"2.10", 0.6, Scale::MW, Mask::LowerLip, {18}},
      {"3.1", 1.8, Scale::IRISD, Mask::UpperLidL, {19}},
      {"3.2", 1.8, Scale::IRISD, Mask::UpperLidR, {20}},
      {"3.3", 1.5, Scale::IRISD, Mask::LowerLidL, {21}},
      {"3.4", 1.5, Scale::IRISD, Mask::LowerLidR, {22}},
      {"3.5", 0.6, Scale::IRISD, Mask::IrisL, {29}},
      {"3.6", 0.6, Scale::IRISD, Mask::IrisR, {30}},
      {"4.1", 0.38, Scale::ES, Mask::BrowL, {31, 37}},
      {"4.2", 0.38, Scale::ES, Mask::BrowR, {32, 38}},
      {"4.3", 0.38, Scale::ES, Mask::BrowL, {33}},
      {"4.4", 0.38, Scale::ES, Mask::BrowR, {34}},
      {"4.5", 0.38, Scale::ES, Mask::BrowL, {35}},
      {"4.6", 0.38, Scale::ES, Mask::BrowR, {36}},
      {"5.1", 0.4, Scale::ES, Mask::CheekL, {39}},
      {"5.2", 0.4, Scale::ES, Mask::CheekR, {40}},
      {"5.3", 0.4, Scale::ES, Mask::CheekL, {41}},
      {"5.4", 0.4, Scale::ES, Mask::CheekR, {42}},
      {"6.1", 0.5, Scale::MW, Mask::TongueTip, {43, 44, 45}},
      {"6.2", 10.0, Scale::MW, Mask::TongueAll, {46}},
      {"6.3", 10.0, Scale::MW, Mask::TongueLeft, {47}},
      {"6.4", 10.0, Scale::MW, Mask::TongueRight, {47}},
      {"8.1", 0.65, Scale::MW, Mask::UpperLip, {51}},
      {"8.2", 0.65, Scale::MW, Mask::LowerLip, {52}},
      {"8.3", 0.55, Scale::MW, Mask::None, {53, 59}},
      {"8.4", 0.55, Scale::MW, Mask::None, {54, 60}},
      {"8.5", 0.55, Scale::MW, Mask::UpperLip, {55}},
      {"8.6", 0.55, Scale::MW, Mask::UpperLip, {56}},
      {"8.7", 0.55, Scale::MW, Mask::LowerLip, {57}},
      {"8.8", 0.55, Scale::MW, Mask::LowerLip, {58}},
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

const std::vector<std::string> kUpperLip = {"2.2", "2.6", "2.7", "8.1", "8.5", "8.6", "8.9", "8.10"};
const std::vector<std::string> kLowerLip = {"2.3", "2.8", "2.9", "8.2", "8.7", "8.8", "2.10", "2.1"};
const std::vector<std::string> kUpperLidL = {"3.1", "3.13", "3.96", "3.97"}, kUpperLidR = {"3.2", "3.14", "3.93", "3.92"};
const std::vector<std::string> kLowerLidL = {"3.3", "3.9", "3.98", "3.99"}, kLowerLidR = {"3.4", "3.10", "3.95", "3.94"};
const std::vector<std::string> kBrowL = {"4.1", "4.3", "4.5"}, kBrowR = {"4.2", "4.4", "4.6"};
const std::vector<std::string> kInnerLip = {"2.2", "2.3", "2.4", "2.5", "2.6", "2.7", "2.8", "2.9"};
const std::vector<std::string> kOuterLip = {"8.1", "8.2", "8.3", "8.4", "8.5", "8.6", "8.7", "8.8"};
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
                       "non-manifold mesh: edge " + std::to_string(e.first) + "-" + std::to_string(e.second) +
                           " is shared by " + std::to_string(n) + " faces (zones need a manifold surface)",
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

// Closest distance from q to triangle abc (Ericson, Real-Time Collision Detection §5.1.5).
double pointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

Fdp buildFdpFrom(const th::Mesh& mesh, const FeaturePointVertices& points, const std::string& meshName,
                 const std::string& source, ZoneBuildReport* report);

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
      throw InputError(source, 0, "'" + name + "' is not an MPEG-4 feature point name (2.1 … 11.6, or 3.92 … 3.99)", name);
    if (v < 0 || v >= n)
      throw InputError(source, 0,
                       "feature point " + name + " is on vertex " + std::to_string(v) + ", outside the mesh's " +
                           std::to_string(n) + " vertices",
                       name);
  }
  FeaturePointVertices withEstimates = points;
  if (!withEstimates.count("9.15")) {
    // Heads marked with only the 56 cage landmarks lack the subnasale; estimate it from the
    // mid-sagittal profile (fapu.h) and say so.
    FeaturePoints known;
    for (const auto& [name, v] : points) known[name] = mesh.V.row(v).transpose();
    Eigen::Vector3d sn;
    if (estimateSubnasale(mesh.V, known, &sn)) {
      int best = 0;
      double bestD = kInf;
      for (int v = 0; v < n; ++v) {
        const double dv = (mesh.V.row(v).transpose() - sn).squaredNorm();
        if (dv < bestD) {
          bestD = dv;
          best = v;
        }
      }
      withEstimates["9.15"] = best;
      note("FP 9.15 absent: estimated at vertex " + std::to_string(best) + " from the mid-line profile");
    }
  }
  return buildFdpFrom(mesh, withEstimates, meshName, source, report);
}

namespace {
Fdp buildFdpFrom(const th::Mesh& mesh, const FeaturePointVertices& points, const std::string& meshName,
                 const std::string& source, ZoneBuildReport* report) {
  auto note = [&](const std::string& s) {
    if (report) report->notes.push_back(s);
  };
  const int n = mesh.vertexCount();
  for (const char* needed : {"3.1", "3.3", "3.5", "3.6", "9.15", "2.2", "8.3", "8.4"})
    if (!points.count(needed))
      throw InputError(source, 0,
                       std::string("feature point ") + needed + " is missing; it is needed to measure the FAPU",
                       needed);
  const Graph graph = buildGraph(mesh, meshName);
  FeaturePoints positions;
  for (const auto& [name, v] : points) positions[name] = mesh.V.row(v).transpose();
  Fapu fapu;
  try {
    fapu = measureFapu(positions);
  } catch (const std::invalid_argument& e) {
    throw InputError(source, 0, std::string("cannot measure the FAPU: ") + e.what());
  }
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
      note(std::string("FP ") + rule.point + " absent: FAPs" + fapList + " have no zone on this mesh");
      continue;
    }
    const int c = it->second;
    const Eigen::Vector3d cp = mesh.V.row(c).transpose();
    const double unit = rule.scale == Scale::MW ? fapu.MW0 : rule.scale == Scale::IRISD ? fapu.IRISD0 : fapu.ES0;
    const double radius = rule.radius * unit;
    const std::vector<double> d = geodesic(graph, {c}, radius);
    auto nearer = [&](size_t v, const std::vector<std::string>& own, const std::vector<std::string>& other) {
      return setDistance(own)[v] <= setDistance(other)[v];
    };
    // The corner line of an eye (3.7–3.11 or 3.8–3.12): lids stay on their side of it.
    auto cornerLineY = [&](bool left, double x) {
      auto a = points.find(left ? "3.7" : "3.12"), b = points.find(left ? "3.11" : "3.8");
      if (a == points.end() || b == points.end()) return cp.y() + (rule.mask == Mask::UpperLidL || rule.mask == Mask::UpperLidR ? -kInf : kInf);
      const Eigen::Vector3d pa = mesh.V.row(a->second), pb = mesh.V.row(b->second);
      const double t = std::clamp((x - pa.x()) / (pb.x() - pa.x()), 0.0, 1.0);
      return pa.y() + t * (pb.y() - pa.y());
    };
    const std::string pointName = rule.point;
    const bool innerLip = std::find(kInnerLip.begin(), kInnerLip.end(), pointName) != kInnerLip.end();
    const bool outerLip = std::find(kOuterLip.begin(), kOuterLip.end(), pointName) != kOuterLip.end();
    std::vector<int> zone;
    for (int v = 0; v < n; ++v) {
      const size_t vs = static_cast<size_t>(v);
      const Eigen::Vector3d p = mesh.V.row(v).transpose();
      bool keep = d[vs] <= radius;
      switch (rule.mask) {
        case Mask::None: break;
        case Mask::UpperLip: keep = keep && nearer(vs, kUpperLip, kLowerLip); break;
        case Mask::LowerLip:
        case Mask::Jaw: keep = keep && nearer(vs, kLowerLip, kUpperLip); break;
        case Mask::UpperLidL:
        case Mask::UpperLidR: {
          const bool left = rule.mask == Mask::UpperLidL;
          keep = keep && p.y() >= cornerLineY(left, p.x()) - 0.02 * fapu.IRISD0 &&
                 nearer(vs, left ? kUpperLidL : kUpperLidR, left ? kLowerLidL : kLowerLidR) &&
                 nearer(vs, left ? kUpperLidL : kUpperLidR, left ? kBrowL : kBrowR);
          break;
        }
        case Mask::LowerLidL:
        case Mask::LowerLidR: {
          const bool left = rule.mask == Mask::LowerLidL;
          keep = keep && p.y() <= cornerLineY(left, p.x()) + 0.02 * fapu.IRISD0 &&
                 nearer(vs, left ? kLowerLidL : kLowerLidR, left ? kUpperLidL : kUpperLidR) &&
                 nearer(vs, left ? kLowerLidL : kLowerLidR, left ? kCheekL : kCheekR);
          break;
        }
        // Brows and cheeks fade out over the lids instead of stopping at a mask edge: a hard
        // edge under a lowered brow or a lifted cheek folds the skin (the raised cosine is not
        // zero there); a little lid motion is what a real brow or cheek does too.
        case Mask::BrowL:
        case Mask::BrowR: keep = keep && component[vs] == component[static_cast<size_t>(c)]; break;
        case Mask::Nose: keep = keep && nearer(vs, kNose, kUpperLip); break;
        case Mask::CheekL:
        case Mask::CheekR: {
          const auto& own = rule.mask == Mask::CheekL ? kCheekL : kCheekR;
          keep = keep && nearer(vs, own, kUpperLip) && nearer(vs, own, kLowerLip);
          break;
        }
        case Mask::TongueTip:
        case Mask::TongueAll: break;  // every tongue vertex the geodesic reaches
        case Mask::TongueLeft: keep = keep && nearer(vs, {"6.3"}, {"6.4"}); break;
        case Mask::TongueRight: keep = keep && nearer(vs, {"6.4"}, {"6.3"}); break;
        case Mask::IrisL:
        case Mask::IrisR:
          // Pupil dilation: the iris region in front of a separate eyeball (Euclidean: the
          // eyeball's surface around the pupil).
          keep = component[vs] == component[static_cast<size_t>(c)] && component[vs] != 0 &&
                 (p - cp).norm() <= radius;
          break;
      }
      // Inner (2.2–2.9) and outer (8.1–8.8) lip items split the lips between them, so a stream
      // that sends both contours (or lip coupling that copies one to the other) moves each
      // point once, not twice.
      if (keep && innerLip) keep = nearer(vs, kInnerLip, kOuterLip);
      if (keep && outerLip) keep = nearer(vs, kOuterLip, kInnerLip);
      if (keep) zone.push_back(v);
    }
    if (rule.mask == Mask::Jaw) {
      // The lower teeth and the tongue ride on the jaw.
      std::set<int> riders;
      for (const char* name : {"9.9", "9.11", "6.1", "6.2"}) {
        const int comp = componentOf(name);
        if (comp >= 0 && comp != component[static_cast<size_t>(c)]) riders.insert(comp);
      }
      for (int v = 0; v < n; ++v)
        if (riders.count(component[static_cast<size_t>(v)])) zone.push_back(v);
      std::sort(zone.begin(), zone.end());
      if (!riders.empty()) note("FP 2.1: the jaw zone carries " + std::to_string(riders.size()) + " separate part(s) (lower teeth, tongue)");
    }
    if ((rule.mask == Mask::IrisL || rule.mask == Mask::IrisR) && component[static_cast<size_t>(c)] == 0) {
      note(std::string("FP ") + rule.point + ": the eye is part of the skin; pupil dilation has no zone");
      continue;
    }
    FdpItem item;
    item.name = rule.point;
    item.controlVertex = c;
    item.affects = meshName;
    item.indices = zone;
    for (int f : rule.faps) item.influences.push_back({f, InfluenceType::Sph, 0.5});
    note(std::string("FP ") + rule.point + ": zone of " + std::to_string(zone.size()) + " vertices (radius " +
         std::to_string(radius) + ")");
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

FeaturePointVertices readFeaturePointVertices(const std::string& path, const th::Mesh& mesh, double maxOffSurface) {
  const nlohmann::json doc = th::readJsonFile(path);
  const char* key = doc.is_object() && doc.contains("feature_points") ? "feature_points" : "landmarks";
  const nlohmann::json& list = th::requireField(doc, key, path, "");
  if (!list.is_array()) throw InputError(path, 0, "expected an array", key);
  const double diag = mesh.vertexCount() > 0 ? th::boundingBox(mesh.V).extent().norm() : 1.0;
  FeaturePointVertices out;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = std::string(key) + "[" + std::to_string(i) + "]";
    const nlohmann::json& item = list[i];
    const std::string name = th::requireString(th::requireField(item, "name", path, where), path, where + ".name");
    if (name.rfind("12.", 0) == 0) continue;  // Standardize Me's bounding-box helpers
    if (!isKnownName(name))
      throw InputError(path, 0, "'" + name + "' is not an MPEG-4 feature point name", where + ".name");
    if (out.count(name)) throw InputError(path, 0, "feature point " + name + " is given twice", where + ".name");
    const bool hasVertex = item.contains("vertex") && !item["vertex"].is_null();
    const bool hasPosition = item.contains("position") && !item["position"].is_null();
    if (!hasVertex && !hasPosition)
      throw InputError(path, 0, "feature point " + name + " has neither a vertex nor a position", where);
    int vertex = -1;
    if (hasVertex) {
      const long long v = th::requireInteger(item["vertex"], path, where + ".vertex");
      if (v < 0 || v >= mesh.vertexCount())
        throw InputError(path, 0,
                         "feature point " + name + ": vertex " + std::to_string(v) + " is outside the mesh's " +
                             std::to_string(mesh.vertexCount()) + " vertices",
                         where + ".vertex");
      vertex = static_cast<int>(v);
    }
    if (hasPosition) {
      const nlohmann::json& p = item["position"];
      if (!p.is_array() || p.size() != 3) throw InputError(path, 0, "position must be [x, y, z]", where + ".position");
      Eigen::Vector3d q;
      for (int k = 0; k < 3; ++k) q[k] = th::requireNumber(p[static_cast<size_t>(k)], path, where + ".position");
      if (vertex >= 0) {
        const double off = (mesh.V.row(vertex).transpose() - q).norm();
        if (off > maxOffSurface * diag)
          throw InputError(path, 0,
                           "feature point " + name + ": position is " + std::to_string(off) + " away from its vertex " +
                               std::to_string(vertex),
                           where + ".position");
      } else {
        double best = kInf;
        for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
          best = std::min(best, pointTriangleDistance(q, mesh.V.row(mesh.F(f, 0)), mesh.V.row(mesh.F(f, 1)),
                                                      mesh.V.row(mesh.F(f, 2))));
        if (best > maxOffSurface * diag)
          throw InputError(path, 0,
                           "feature point " + name + " is not on the surface: it lies " + std::to_string(best) +
                               " from the mesh (limit " + std::to_string(maxOffSurface * diag) + ")",
                           where + ".position");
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
    out[name] = vertex;
  }
  return out;
}

}  // namespace faps
