#include "calibrate/cage.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>

#include "calibrate/hole_caps.h"
#include "calibrate/triangle_bvh.h"
#include "calibrate/winding_number.h"
#include "common/error.h"
#include "common/json_file.h"

namespace calibrate {
namespace {
using th::InputError;

constexpr std::array<std::string_view, 8> kAuxNames = {"12.1", "12.2", "12.5", "12.3",
                                                       "12.4", "12.6", "12.7", "12.8"};

std::array<std::string_view, kBaseCageVertexCount> makeNames() {
  std::array<std::string_view, kBaseCageVertexCount> names{};
  const auto lm = requiredLandmarkNames();
  for (int i = 0; i < kLandmarkCount; ++i)
    names[static_cast<size_t>(i)] = lm[static_cast<size_t>(i)];
  for (int i = 0; i < 8; ++i)
    names[static_cast<size_t>(kLandmarkCount + i)] = kAuxNames[static_cast<size_t>(i)];
  return names;
}
const std::array<std::string_view, kBaseCageVertexCount> kBaseNames = makeNames();

int baseIndex(std::string_view name) {
  for (int i = 0; i < kBaseCageVertexCount; ++i)
    if (kBaseNames[static_cast<size_t>(i)] == name) return i;
  throw std::logic_error("unknown base cage name");
}

double tetVolume(const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& c) {
  return (a - o).dot((b - o).cross(c - o)) / 6.0;
}

// Incremental convex hull of points in general position (a tiny deterministic radial
// perturbation breaks the co-circular quadruples that mirror-symmetric landmarks produce).
std::vector<std::array<int, 3>> convexHull(const std::vector<Eigen::Vector3d>& P,
                                           const std::string& source) {
  const int n = static_cast<int>(P.size());
  if (n < 4)
    throw InputError(
        source, 0,
        "cannot derive the cage topology: a convex hull needs at least 4 points, not " +
            std::to_string(n));
  // Initial tetrahedron: 0, the farthest from 0, the farthest from that line, the farthest from
  // that plane.
  int i0 = 0, i1 = -1, i2 = -1, i3 = -1;
  double best = -1;
  for (int i = 1; i < n; ++i)
    if ((P[i] - P[i0]).norm() > best) best = (P[i] - P[i0]).norm(), i1 = i;
  best = -1;
  for (int i = 0; i < n; ++i) {
    const double d = (P[i] - P[i0]).cross(P[i1] - P[i0]).norm();
    if (d > best) best = d, i2 = i;
  }
  best = -1;
  for (int i = 0; i < n; ++i) {
    const double d = std::abs(tetVolume(P[i0], P[i1], P[i2], P[i]));
    if (d > best) best = d, i3 = i;
  }
  if (best <= 0)
    throw InputError(source, 0, "cannot derive the cage topology: the base points are coplanar");
  const Eigen::Vector3d inner = (P[i0] + P[i1] + P[i2] + P[i3]) / 4.0;
  std::vector<std::array<int, 3>> faces;
  auto addFace = [&](int a, int b, int c) {
    if (tetVolume(inner, P[a], P[b], P[c]) < 0) std::swap(b, c);
    faces.push_back({a, b, c});
  };
  addFace(i0, i1, i2);
  addFace(i0, i1, i3);
  addFace(i0, i2, i3);
  addFace(i1, i2, i3);
  const double eps = 1e-12;
  for (int p = 0; p < n; ++p) {
    if (p == i0 || p == i1 || p == i2 || p == i3) continue;
    std::vector<char> visible(faces.size(), 0);
    bool any = false;
    for (size_t f = 0; f < faces.size(); ++f) {
      const auto& t = faces[f];
      if (tetVolume(P[p], P[t[0]], P[t[1]], P[t[2]]) < -eps) visible[f] = 1, any = true;
    }
    if (!any) continue;
    std::set<std::pair<int, int>> visibleEdges;
    for (size_t f = 0; f < faces.size(); ++f)
      if (visible[f])
        for (int k = 0; k < 3; ++k) visibleEdges.insert({faces[f][k], faces[f][(k + 1) % 3]});
    std::vector<std::array<int, 3>> kept;
    std::vector<std::pair<int, int>> horizon;
    for (size_t f = 0; f < faces.size(); ++f) {
      if (!visible[f]) {
        kept.push_back(faces[f]);
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const int a = faces[f][k], b = faces[f][(k + 1) % 3];
        if (!visibleEdges.count({b, a})) horizon.push_back({a, b});
      }
    }
    std::sort(horizon.begin(), horizon.end());  // deterministic face order
    for (const auto& [a, b] : horizon) kept.push_back({a, b, p});
    faces = std::move(kept);
  }
  return faces;
}
}  // namespace

std::span<const std::string_view> baseCageNames() {
  return kBaseNames;
}

th::MatX3d baseCagePoints(const Landmarks& landmarks, const th::MatX3d& meshV) {
  th::MatX3d B(kBaseCageVertexCount, 3);
  B.topRows(kLandmarkCount) = landmarks.positions();
  const th::Aabb box = th::boundingBox(meshV);
  auto p = [&](std::string_view name) -> Eigen::Vector3d {
    return B.row(baseIndex(name)).transpose();
  };
  auto set = [&](std::string_view name, double x, double y, double z) {
    B.row(baseIndex(name)) << x, y, z;
  };
  set("12.1", p("11.2").x(), box.max.y(), p("11.2").z());
  set("12.2", p("11.3").x(), box.max.y(), p("11.3").z());
  set("12.3", p("5.1").x(), box.min.y(), p("5.1").z());
  set("12.4", p("5.2").x(), box.min.y(), p("5.2").z());
  set("12.5", p("10.1").x(), box.max.y(), box.min.z());
  set("12.6", p("10.2").x(), box.max.y(), box.min.z());
  set("12.7", p("10.1").x(), box.min.y(), box.min.z());
  set("12.8", p("10.2").x(), box.min.y(), box.min.z());
  return B;
}

void validateClosedSurface(const th::MatX3i& F, int vertexCount, const std::string& source,
                           const std::string& field) {
  const auto fail = [&](const std::string& why) { throw InputError(source, 0, why, field); };
  std::map<std::pair<int, int>, int> directed;
  std::set<int> used;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a < 0 || a >= vertexCount) fail("face " + std::to_string(f) + ": index out of range");
      if (a == b) fail("face " + std::to_string(f) + " is degenerate");
      if (++directed[{a, b}] > 1)
        fail("edge " + std::to_string(a) + "-" + std::to_string(b) +
             " is used twice in one direction (non-manifold or inconsistently wound)");
      used.insert(a);
    }
  for (const auto& [e, count] : directed)
    if (!directed.count({e.second, e.first}))
      fail("edge " + std::to_string(e.first) + "-" + std::to_string(e.second) +
           " has no opposite half-edge (the surface is open)");
  const long long V = static_cast<long long>(used.size()),
                  E = static_cast<long long>(directed.size()) / 2;
  if (V != vertexCount) fail("not every vertex is used by a face");
  if (V - E + F.rows() != 2) fail("the surface is not genus 0 (Euler characteristic ≠ 2)");
}

CageTopology deriveCageTopology(const th::MatX3d& basePoints, const std::string& source) {
  const Eigen::Vector3d c = basePoints.colwise().mean().transpose();
  std::vector<Eigen::Vector3d> P;
  for (Eigen::Index i = 0; i < basePoints.rows(); ++i) {
    const Eigen::Vector3d d = basePoints.row(i).transpose() - c;
    if (!(d.norm() > 0))
      throw InputError(source, 0,
                       "cannot derive the cage topology: base cage point " + std::to_string(i) +
                           " coincides with the centroid");
    P.push_back(d.normalized() * (1.0 + 1e-7 * static_cast<double>((i * 37) % 64) / 64.0));
  }
  const auto faces = convexHull(P, source);
  CageTopology t;
  t.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f)
    t.F.row(static_cast<Eigen::Index>(f)) << faces[f][0], faces[f][1], faces[f][2];
  validateClosedSurface(t.F, static_cast<int>(basePoints.rows()), source, "derived cage topology");
  t.origin = "derived: convex hull of the base points projected on a sphere about their centroid";
  return t;
}

CageTopology readCageTopology(const std::filesystem::path& path) {
  const std::string file = path.string();
  const nlohmann::json doc = th::readJsonFile(path);
  const nlohmann::json& faces = th::requireField(doc, "faces", file, "");
  if (!faces.is_array() || faces.size() != kBaseCageFaceCount)
    throw InputError(file, 0,
                     "expected an array of " + std::to_string(kBaseCageFaceCount) + " triangles",
                     "faces");
  CageTopology t;
  t.F.resize(kBaseCageFaceCount, 3);
  for (size_t f = 0; f < faces.size(); ++f) {
    const std::string fp = "faces[" + std::to_string(f) + "]";
    if (!faces[f].is_array() || faces[f].size() != 3)
      throw InputError(file, 0, "expected 3 indices", fp);
    for (size_t k = 0; k < 3; ++k) {
      const long long v = th::requireInteger(faces[f][k], file, fp);
      if (v < 0 || v >= kBaseCageVertexCount)
        throw InputError(file, 0, "index out of range 0..63", fp);
      t.F(static_cast<Eigen::Index>(f), static_cast<Eigen::Index>(k)) = static_cast<int>(v);
    }
  }
  validateClosedSurface(t.F, kBaseCageVertexCount, file, "faces");
  t.origin = file;
  return t;
}

int countSharedTriangles(const th::MatX3i& a, const th::MatX3i& b) {
  auto key = [](int x, int y, int z) {
    // Rotate so the smallest index comes first (keeps orientation).
    if (y < x && y < z) return std::array<int, 3>{y, z, x};
    if (z < x && z < y) return std::array<int, 3>{z, x, y};
    return std::array<int, 3>{x, y, z};
  };
  std::set<std::array<int, 3>> sb;
  for (Eigen::Index f = 0; f < b.rows(); ++f) sb.insert(key(b(f, 0), b(f, 1), b(f, 2)));
  int n = 0;
  for (Eigen::Index f = 0; f < a.rows(); ++f) n += sb.count(key(a(f, 0), a(f, 1), a(f, 2))) ? 1 : 0;
  return n;
}

Subdivision subdivideMidpoint(const th::MatX3i& F, int vertexCount, int levels) {
  Subdivision s;
  s.F = F;
  s.S = Eigen::MatrixXd::Identity(vertexCount, vertexCount);
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    std::vector<std::pair<int, int>> parents;
    int next = static_cast<int>(s.S.rows());
    auto mid = [&](int a, int b) {
      const std::pair<int, int> key{std::min(a, b), std::max(a, b)};
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      midpoint[key] = next;
      parents.push_back(key);
      return next++;
    };
    th::MatX3i nf(4 * s.F.rows(), 3);
    for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
      const int a = s.F(f, 0), b = s.F(f, 1), c = s.F(f, 2);
      const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      nf.row(4 * f + 0) << a, ab, ca;
      nf.row(4 * f + 1) << ab, b, bc;
      nf.row(4 * f + 2) << ca, bc, c;
      nf.row(4 * f + 3) << ab, bc, ca;
    }
    Eigen::MatrixXd S(next, vertexCount);
    S.topRows(s.S.rows()) = s.S;
    for (size_t i = 0; i < parents.size(); ++i)
      S.row(s.S.rows() + static_cast<Eigen::Index>(i)) =
          0.5 * (s.S.row(parents[i].first) + s.S.row(parents[i].second));
    s.S = std::move(S);
    s.F = std::move(nf);
  }
  return s;
}

int countFacingTriangles(const th::MatX3d& V, const th::MatX3i& F, const Eigen::Vector3d& center) {
  int n = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    if (!(tetVolume(center, V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2))) > 0)) ++n;
  return n;
}

double signedVolume(const th::MatX3d& V, const th::MatX3i& F) {
  double v = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    v += tetVolume(Eigen::Vector3d::Zero(), V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2)));
  return v;
}

Cage buildCage(const th::Mesh& mesh, const Landmarks& landmarks, const CageTopology& topology,
               CageTarget target, const CageOptions& options, const std::string& meshName) {
  if (mesh.V.rows() == 0 || mesh.F.rows() == 0) throw InputError(meshName, 0, "the mesh is empty");
  Cage cage;
  cage.base = baseCagePoints(landmarks, mesh.V);
  cage.centroid = cage.base.colwise().mean().transpose();
  const Eigen::Vector3d c = cage.centroid;
  const th::Aabb box = th::boundingBox(mesh.V);
  const double diag = box.extent().norm();
  if (!(diag > 0)) throw InputError(meshName, 0, "the mesh has zero extent");

  // Base-cage sanity: a positive enclosed volume (landmarks in a sensible arrangement) and no
  // triangle turned toward the centroid (star-shaped: the rays of step 4 are well defined).
  const double vol = signedVolume(cage.base, topology.F);
  if (!(vol > 0))
    throw InputError(meshName, 0,
                     "the base cage built from the landmarks is inside out (signed volume " +
                         std::to_string(vol) + "): landmarks are misplaced or mirrored");
  cage.baseFoldedTriangles = countFacingTriangles(cage.base, topology.F, c);
  if (cage.baseFoldedTriangles > 0) {
    std::string which;
    int shown = 0;
    for (Eigen::Index f = 0; f < topology.F.rows() && shown < 4; ++f)
      if (!(tetVolume(c, cage.base.row(topology.F(f, 0)), cage.base.row(topology.F(f, 1)),
                      cage.base.row(topology.F(f, 2))) > 0)) {
        which += std::string(shown ? "; " : "") +
                 std::string(kBaseNames[static_cast<size_t>(topology.F(f, 0))]) + " " +
                 std::string(kBaseNames[static_cast<size_t>(topology.F(f, 1))]) + " " +
                 std::string(kBaseNames[static_cast<size_t>(topology.F(f, 2))]);
        ++shown;
      }
    cage.notes.push_back(std::to_string(cage.baseFoldedTriangles) +
                         " base cage triangles face the centroid (e.g. " + which + ")");
  }

  // Step 2: scale until the mesh is strictly inside.
  double scale = options.firstScale;
  th::MatX3d scaled;
  bool inside = false;
  for (int step = 0; step < options.maxScaleSteps; ++step, scale += options.scaleStep) {
    scaled = (cage.base.rowwise() - c.transpose()) * scale;
    scaled.rowwise() += c.transpose();
    // The crossing count is exact for the closed cage; the winding number confirms the result.
    const TriangleBvh scaledBvh(scaled, topology.F);
    const std::vector<char> in = insideClosed(scaledBvh, mesh.V);
    if (std::all_of(in.begin(), in.end(), [](char x) { return x != 0; }) &&
        windingNumbers(scaled, topology.F, mesh.V).minCoeff() > 0.5) {
      inside = true;
      break;
    }
  }
  if (!inside)
    throw InputError(meshName, 0,
                     "the cage does not enclose the mesh even scaled by " + std::to_string(scale) +
                         " (landmarks far from the head, or a mesh with parts far away)");
  cage.scale = scale;

  // Step 3.
  const Subdivision sub =
      subdivideMidpoint(topology.F, kBaseCageVertexCount, options.subdivisionLevels);
  cage.F = sub.F;
  const th::MatX3d V0 = sub.S * scaled;
  const Eigen::Index n = V0.rows();

  // Step 4: the outermost hit along each ray from the centroid.
  const CappedMesh capped = capHoles(mesh.V, mesh.F);
  const TriangleBvh bvh(capped.V, capped.F);
  if (capped.loops > 0)
    cage.notes.push_back("rays cast against the mesh with " + std::to_string(capped.loops) +
                         " holes capped");
  std::vector<Eigen::Vector3d> dir(static_cast<size_t>(n));
  Eigen::VectorXd r0(n), r(n);
  auto boxExit = [&](const Eigen::Vector3d& u) {
    double t = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      if (u[k] > 0) t = std::min(t, (box.max[k] - c[k]) / u[k]);
      if (u[k] < 0) t = std::min(t, (box.min[k] - c[k]) / u[k]);
    }
    return t;
  };
  auto outermost = [&](const Eigen::Vector3d& u, double tMax) {
    // Rays through landmark vertices must not slip between their triangles.
    const auto hits = bvh.intersect(c, u, 1e-12 * diag, tMax, 1e-9);
    return hits.empty() ? -1.0 : hits.back().t;
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d d = V0.row(i).transpose() - c;
    r0[i] = d.norm();
    dir[static_cast<size_t>(i)] = d / r0[i];
    const Eigen::Vector3d& u = dir[static_cast<size_t>(i)];
    double t = outermost(u, r0[i]);
    if (t < 0) {
      ++cage.rayMisses;
      // Narrow holes (mouth slits, eye openings): look around the ray in widening cones.
      const Eigen::Vector3d a = u.unitOrthogonal(), b = u.cross(a);
      for (double deg : {1.0, 2.0, 4.0, 8.0}) {
        const double ang = deg * std::numbers::pi / 180.0;
        for (int k = 0; k < 8; ++k) {
          const double phi = 2 * std::numbers::pi * k / 8.0;
          const Eigen::Vector3d v =
              std::cos(ang) * u + std::sin(ang) * (std::cos(phi) * a + std::sin(phi) * b);
          t = std::max(t, outermost(v, r0[i]));
        }
        if (t >= 0) break;
      }
      if (t >= 0)
        ++cage.missesRecovered;
      else
        t = std::min(r0[i], boxExit(u));  // open ends (the neck cut): the bounding box
    }
    r[i] = t;
  }

  // Neighbours for fold repair.
  std::vector<std::set<int>> ring(static_cast<size_t>(n));
  for (Eigen::Index f = 0; f < cage.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      ring[static_cast<size_t>(cage.F(f, k))].insert(cage.F(f, (k + 1) % 3));
      ring[static_cast<size_t>(cage.F(f, k))].insert(cage.F(f, (k + 2) % 3));
    }
  // A triangle folds when it faced away from the centroid in V0 but faces it after reduction.
  std::vector<char> facedOut(static_cast<size_t>(cage.F.rows()));
  for (Eigen::Index f = 0; f < cage.F.rows(); ++f)
    facedOut[static_cast<size_t>(f)] =
        tetVolume(c, V0.row(cage.F(f, 0)), V0.row(cage.F(f, 1)), V0.row(cage.F(f, 2))) > 0;
  auto radial = [&](const Eigen::VectorXd& radius) {
    th::MatX3d P(n, 3);
    for (Eigen::Index i = 0; i < n; ++i)
      P.row(i) = (c + radius[i] * dir[static_cast<size_t>(i)]).transpose();
    return P;
  };
  auto foldedFaces = [&](const th::MatX3d& P) {
    std::vector<int> out;
    for (Eigen::Index f = 0; f < cage.F.rows(); ++f)
      if (facedOut[static_cast<size_t>(f)] &&
          !(tetVolume(c, P.row(cage.F(f, 0)), P.row(cage.F(f, 1)), P.row(cage.F(f, 2))) > 0))
        out.push_back(static_cast<int>(f));
    return out;
  };
  {
    std::vector<int> folded = foldedFaces(radial(r));
    cage.foldedTriangles = static_cast<int>(folded.size());
    for (int it = 0; it < options.foldRepairIterations && !folded.empty(); ++it) {
      // Raise the radius of each folded triangle's innermost vertices toward their neighbours'
      // mean: pulling a spike in or filling a pit, never past the scaled cage.
      std::set<int> verts;
      for (int f : folded)
        for (int k = 0; k < 3; ++k) verts.insert(cage.F(f, k));
      Eigen::VectorXd next = r;
      for (int v : verts) {
        double mean = 0;
        for (int q : ring[static_cast<size_t>(v)]) mean += r[q];
        mean /= static_cast<double>(ring[static_cast<size_t>(v)].size());
        next[v] = std::min(r0[v], 0.5 * (r[v] + mean));
      }
      r = next;
      folded = foldedFaces(radial(r));
    }
    cage.foldsRemaining = static_cast<int>(folded.size());
  }

  // Step 5 ingredients: which vertices follow the ear rule, and on which side.
  const int e1 = baseIndex("10.1"), e5 = baseIndex("10.5"), e2 = baseIndex("10.2"),
            e6 = baseIndex("10.6");
  const double leftX = 0.5 * (cage.base(e1, 0) + cage.base(e5, 0));
  std::vector<int> earSide(static_cast<size_t>(n), 0);  // +1: the 10.1 side, −1: the 10.2 side
  for (Eigen::Index i = 0; i < n; ++i) {
    if (sub.S(i, e1) + sub.S(i, e5) >= options.earWeight)
      earSide[static_cast<size_t>(i)] = 1;
    else if (sub.S(i, e2) + sub.S(i, e6) >= options.earWeight)
      earSide[static_cast<size_t>(i)] = -1;
    if (earSide[static_cast<size_t>(i)] != 0) ++cage.earVertices;
  }
  const bool leftIsMaxX = leftX >= c.x();
  auto place = [&](double delta) {
    th::MatX3d P(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Vector3d p = c + (r[i] + delta) * dir[static_cast<size_t>(i)];
      if (const int side = earSide[static_cast<size_t>(i)]; side != 0) {
        const bool atMax = (side > 0) == leftIsMaxX;
        p.x() = atMax ? box.max.x() + delta : box.min.x() - delta;
      }
      P.row(i) = p.transpose();
    }
    return P;
  };

  if (target == CageTarget::OnSurface) {
    cage.offset = std::max(0.0, options.surfaceOffset);
    cage.V = place(cage.offset);
  } else {
    // Bisection with the fast crossing-count test on the closed cage; the result is confirmed
    // with the generalized winding number below.
    auto encloses = [&](double delta) {
      const th::MatX3d P = place(delta);
      const TriangleBvh cageBvh(P, cage.F);
      const std::vector<char> in = insideClosed(cageBvh, mesh.V);
      return std::all_of(in.begin(), in.end(), [](char x) { return x != 0; });
    };
    double lo = options.minOffsetFraction * diag, hi = lo;
    if (encloses(lo)) {
      hi = lo;
    } else {
      int grow = 0;
      while (!encloses(hi)) {
        lo = hi;
        hi *= 2;
        if (++grow > 20) throw InputError(meshName, 0, "no common cage offset encloses the mesh");
      }
      for (int it = 0; it < options.offsetBisections; ++it) {
        const double mid = 0.5 * (lo + hi);
        (encloses(mid) ? hi : lo) = mid;
      }
    }
    cage.offset = hi;
    cage.V = place(hi);
    const double wmin = windingNumbers(cage.V, cage.F, mesh.V).minCoeff();
    if (!(wmin > 0.5))
      throw InputError(meshName, 0,
                       "the generic cage does not enclose the model (winding number " +
                           std::to_string(wmin) + ")");
  }
  if (cage.rayMisses > 0)
    cage.notes.push_back(std::to_string(cage.rayMisses) + " cage rays missed the surface (" +
                         std::to_string(cage.missesRecovered) +
                         " recovered in a cone, the rest clamped to the bounding box)");
  if (cage.foldedTriangles > 0)
    cage.notes.push_back(std::to_string(cage.foldedTriangles) +
                         " cage triangles folded after distance reduction; " +
                         std::to_string(cage.foldsRemaining) + " remain after radius smoothing");
  return cage;
}

}  // namespace calibrate
