// bench_fem_refinement: the refinement change of finite elements on a tetrahedral mesh that
// conforms to the seed's generic cage, the discretisation calibrate/README.md compares with the
// grid (not a test; a measurement tool). TetGen (AGPL-3+) makes the mesh; only this bench links
// it, and it is built only where TetGen is installed (libtet1.5-dev).
//   bench_fem_refinement [ORDER] [SWITCHES] [insert|plain] [REFINEMENTS]
//     ORDER     1 (P1, default) or 2 (P2: quadratic elements, one extra node per edge)
//     SWITCHES  TetGen's switches (default pq1.5Q: the cage as a PLC, radius-edge ratio ≤ 1.5)
//     insert    the model's vertices become mesh nodes (TetGen's -i), so their weights are
//               nodal values (plain: they are located in the mesh's tets)
//     REFINEMENTS  red refinements, each compared with the one before (default 1)
// It solves the cage's hat functions on the mesh and on its red refinements (every tet split
// into eight at its edge midpoints, h → h/2) and prints how much the weights at the model's
// vertices change, the same figure `bench_calibrate refine grid 32 64` prints for the grid,
// plus the distance of the most-changed vertices to the cage and to its nearest reentrant
// (concave) edge, where the hat functions are singular.
#define TETLIBRARY
#include <tetgen.h>

#include <Eigen/CholmodSupport>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <string>
#include <unordered_map>
#include <vector>

#include "calibrate/fit.h"
#include "calibrate/triangle_bvh.h"
#include "common/obj_io.h"
#include "common/stopwatch.h"

namespace {
namespace fs = std::filesystem;
using th::Clock;
const fs::path kSm = fs::path(TH_SHARED_DIR) / "data" / "standardizeme";

struct TetMesh {
  std::vector<Eigen::Vector3d> P;
  std::vector<std::array<int, 4>> T;
};

// The cage as a piecewise-linear complex, one facet per triangle; `extra` (may be empty) are
// points TetGen inserts as nodes.
TetMesh tetrahedralizeCage(const th::MatX3d& cageV, const th::MatX3i& cageF,
                           const th::MatX3d& extra, const std::string& switches) {
  tetgenio in, add, out;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(cageV.rows());
  in.pointlist = new REAL[3 * cageV.rows()];
  for (Eigen::Index i = 0; i < cageV.rows(); ++i)
    for (int c = 0; c < 3; ++c) in.pointlist[3 * i + c] = cageV(i, c);
  in.numberoffacets = static_cast<int>(cageF.rows());
  in.facetlist = new tetgenio::facet[cageF.rows()];
  for (Eigen::Index f = 0; f < cageF.rows(); ++f) {
    tetgenio::facet& facet = in.facetlist[f];
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    facet.numberofholes = 0;
    facet.holelist = nullptr;
    facet.polygonlist[0].numberofvertices = 3;
    facet.polygonlist[0].vertexlist = new int[3];
    for (int c = 0; c < 3; ++c) facet.polygonlist[0].vertexlist[c] = cageF(f, c);
  }
  add.firstnumber = 0;
  add.numberofpoints = static_cast<int>(extra.rows());
  add.pointlist = new REAL[std::max<Eigen::Index>(1, 3 * extra.rows())];
  for (Eigen::Index i = 0; i < extra.rows(); ++i)
    for (int c = 0; c < 3; ++c) add.pointlist[3 * i + c] = extra(i, c);
  std::string sw = switches + (extra.rows() > 0 ? "i" : "");
  tetrahedralize(sw.data(), &in, &out, extra.rows() > 0 ? &add : nullptr);
  TetMesh mesh;
  for (int i = 0; i < out.numberofpoints; ++i)
    mesh.P.emplace_back(out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]);
  for (int t = 0; t < out.numberoftetrahedra; ++t) {
    const int* v = out.tetrahedronlist + 4 * t;
    mesh.T.push_back({v[0], v[1], v[2], v[3]});
  }
  return mesh;
}

// Red refinement: corners and the octahedron split along its m02–m13 diagonal.
TetMesh redRefine(const TetMesh& coarse) {
  TetMesh fine;
  fine.P = coarse.P;
  std::map<std::pair<int, int>, int> midpoint;
  auto mid = [&](int a, int b) {
    if (a > b) std::swap(a, b);
    auto [it, inserted] = midpoint.try_emplace({a, b}, static_cast<int>(fine.P.size()));
    if (inserted) fine.P.push_back(0.5 * (coarse.P[a] + coarse.P[b]));
    return it->second;
  };
  for (const auto& t : coarse.T) {
    const int v0 = t[0], v1 = t[1], v2 = t[2], v3 = t[3];
    const int m01 = mid(v0, v1), m02 = mid(v0, v2), m03 = mid(v0, v3), m12 = mid(v1, v2),
              m13 = mid(v1, v3), m23 = mid(v2, v3);
    fine.T.insert(fine.T.end(), {{v0, m01, m02, m03},
                                 {m01, v1, m12, m13},
                                 {m02, m12, v2, m23},
                                 {m03, m13, m23, v3},
                                 {m02, m13, m01, m03},
                                 {m02, m13, m03, m23},
                                 {m02, m13, m23, m12},
                                 {m02, m13, m12, m01}});
  }
  return fine;
}

constexpr int kEdge[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
constexpr int kFace[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};

struct FemStats {
  int nodes = 0, interior = 0, boundary = 0, offCage = 0;
  double maxOffCage = 0, seconds = 0;
  long long factorNonzeros = 0;
};

// Weights of `points` for the cage's hat functions: P1 or P2 Lagrange elements, Dirichlet data
// on the mesh's boundary nodes (those on faces of one tet only) from the closest cage point's
// barycentric weights (TetGen's facet Steiner points can sit up to ~1e-4 off a nearly flat
// facet pair, so nodes are classified by the mesh's topology, not by distance).
Eigen::MatrixXd femHarmonic(const TetMesh& mesh, int order, const th::MatX3d& cageV,
                            const th::MatX3i& cageF, const calibrate::TriangleBvh& bvh,
                            const th::MatX3d& points, FemStats& stats) {
  const auto t0 = Clock::now();
  const int nv = static_cast<int>(mesh.P.size()), local = order == 2 ? 10 : 4;
  std::vector<Eigen::Vector3d> X = mesh.P;
  std::vector<std::array<int, 10>> dof(mesh.T.size());
  std::unordered_map<long long, int> edgeNode;
  for (size_t t = 0; t < mesh.T.size(); ++t) {
    for (int i = 0; i < 4; ++i) dof[t][i] = mesh.T[t][i];
    if (order != 2) continue;
    for (int e = 0; e < 6; ++e) {
      int a = mesh.T[t][kEdge[e][0]], b = mesh.T[t][kEdge[e][1]];
      if (a > b) std::swap(a, b);
      auto [it, inserted] =
          edgeNode.try_emplace(static_cast<long long>(a) * nv + b, static_cast<int>(X.size()));
      if (inserted) X.push_back(0.5 * (mesh.P[a] + mesh.P[b]));
      dof[t][4 + e] = it->second;
    }
  }
  const int n = static_cast<int>(X.size());
  std::vector<char> onBoundary(static_cast<size_t>(n), 0);
  {
    std::map<std::array<int, 3>, std::pair<int, int>> faces;  // sorted corners → (tets, last tet)
    for (size_t t = 0; t < mesh.T.size(); ++t)
      for (const auto& f : kFace) {
        std::array<int, 3> key = {mesh.T[t][f[0]], mesh.T[t][f[1]], mesh.T[t][f[2]]};
        std::sort(key.begin(), key.end());
        auto& entry = faces[key];
        ++entry.first;
        entry.second = static_cast<int>(t);
      }
    for (const auto& [key, entry] : faces) {
      if (entry.first != 1) continue;
      for (int v : key) onBoundary[static_cast<size_t>(v)] = 1;
      if (order != 2) continue;
      const auto& T = mesh.T[static_cast<size_t>(entry.second)];
      for (int e = 0; e < 6; ++e)
        if (std::count(key.begin(), key.end(), T[kEdge[e][0]]) &&
            std::count(key.begin(), key.end(), T[kEdge[e][1]]))
          onBoundary[static_cast<size_t>(dof[static_cast<size_t>(entry.second)][4 + e])] = 1;
    }
  }
  const int m = static_cast<int>(cageV.rows());
  std::vector<int> index(static_cast<size_t>(n));
  std::vector<Eigen::Triplet<double>> gt;
  int nI = 0, nB = 0;
  for (int i = 0; i < n; ++i) {
    if (!onBoundary[static_cast<size_t>(i)]) {
      index[static_cast<size_t>(i)] = nI++;
      continue;
    }
    const calibrate::SurfacePoint q = bvh.closest(X[static_cast<size_t>(i)]);
    if (q.distance > 1e-9) ++stats.offCage;
    stats.maxOffCage = std::max(stats.maxOffCage, q.distance);
    for (int c = 0; c < 3; ++c) gt.emplace_back(nB, cageF(q.face, c), q.barycentric[c]);
    index[static_cast<size_t>(i)] = nB++;
  }
  // Element stiffness ∫∇φa·∇φb: exact for P1; for P2 the gradients are linear, so the
  // 4-point degree-2 rule is exact.
  std::vector<Eigen::Triplet<double>> kt, bt;
  const double qa = 0.5854101966249685, qb = 0.1381966011250105;
  for (size_t t = 0; t < mesh.T.size(); ++t) {
    const auto& T = mesh.T[t];
    Eigen::Matrix3d D;
    for (int c = 0; c < 3; ++c) D.col(c) = mesh.P[T[c + 1]] - mesh.P[T[0]];
    const double volume = std::abs(D.determinant()) / 6;
    const Eigen::Matrix3d Di = D.inverse();  // rows: gradients of λ1..λ3
    Eigen::Matrix<double, 4, 3> g;
    g.row(0) = -(Di.row(0) + Di.row(1) + Di.row(2));
    g.bottomRows<3>() = Di;
    Eigen::Matrix<double, 10, 10> K = Eigen::Matrix<double, 10, 10>::Zero();
    if (order == 1) {
      K.topLeftCorner<4, 4>() = volume * g * g.transpose();
    } else {
      for (int q = 0; q < 4; ++q) {
        Eigen::Vector4d l = Eigen::Vector4d::Constant(qb);
        l[q] = qa;
        Eigen::Matrix<double, 10, 3> G;
        for (int i = 0; i < 4; ++i) G.row(i) = (4 * l[i] - 1) * g.row(i);
        for (int e = 0; e < 6; ++e) {
          const int a = kEdge[e][0], b = kEdge[e][1];
          G.row(4 + e) = 4 * (l[b] * g.row(a) + l[a] * g.row(b));
        }
        K += (volume / 4) * G * G.transpose();
      }
    }
    for (int a = 0; a < local; ++a) {
      const int da = dof[t][a];
      if (onBoundary[static_cast<size_t>(da)]) continue;
      for (int b = 0; b < local; ++b) {
        const int db = dof[t][b];
        (onBoundary[static_cast<size_t>(db)] ? bt : kt)
            .emplace_back(index[static_cast<size_t>(da)], index[static_cast<size_t>(db)], K(a, b));
      }
    }
  }
  Eigen::SparseMatrix<double> K(nI, nI), KB(nI, nB), G(nB, m);
  K.setFromTriplets(kt.begin(), kt.end());
  KB.setFromTriplets(bt.begin(), bt.end());
  G.setFromTriplets(gt.begin(), gt.end());

  // The points' containing tets, through a bucket grid of tet boxes; the largest smallest
  // barycentric coordinate wins (a point on a shared face takes either tet).
  Eigen::Vector3d lo = mesh.P[0], hi = mesh.P[0];
  for (const auto& p : mesh.P) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  constexpr int kCells = 48;
  const Eigen::Vector3d cell = (hi - lo) / kCells;
  auto bucketOf = [&](const Eigen::Vector3d& p, int axis) {
    return std::clamp(static_cast<int>((p[axis] - lo[axis]) / cell[axis]), 0, kCells - 1);
  };
  std::vector<std::vector<int>> buckets(kCells * kCells * kCells);
  for (size_t t = 0; t < mesh.T.size(); ++t) {
    Eigen::Vector3d a = mesh.P[mesh.T[t][0]], b = a;
    for (int i = 1; i < 4; ++i)
      a = a.cwiseMin(mesh.P[mesh.T[t][i]]), b = b.cwiseMax(mesh.P[mesh.T[t][i]]);
    for (int z = bucketOf(a, 2); z <= bucketOf(b, 2); ++z)
      for (int y = bucketOf(a, 1); y <= bucketOf(b, 1); ++y)
        for (int x = bucketOf(a, 0); x <= bucketOf(b, 0); ++x)
          buckets[static_cast<size_t>((z * kCells + y) * kCells + x)].push_back(
              static_cast<int>(t));
  }
  std::vector<Eigen::Triplet<double>> et, ebt;
  for (Eigen::Index r = 0; r < points.rows(); ++r) {
    const Eigen::Vector3d p = points.row(r).transpose();
    int best = -1;
    double bestMin = -1e300;
    Eigen::Vector4d bestL;
    for (int t : buckets[static_cast<size_t>((bucketOf(p, 2) * kCells + bucketOf(p, 1)) * kCells +
                                             bucketOf(p, 0))]) {
      const auto& T = mesh.T[static_cast<size_t>(t)];
      Eigen::Matrix3d D;
      for (int c = 0; c < 3; ++c) D.col(c) = mesh.P[T[c + 1]] - mesh.P[T[0]];
      const Eigen::Vector3d l3 = D.inverse() * (p - mesh.P[T[0]]);
      const Eigen::Vector4d l(1 - l3.sum(), l3[0], l3[1], l3[2]);
      if (l.minCoeff() > bestMin) bestMin = l.minCoeff(), best = t, bestL = l;
    }
    if (best < 0 || bestMin < -1e-9)
      throw std::runtime_error("point " + std::to_string(r) + " lies in no tet");
    double value[10];
    for (int i = 0; i < 4; ++i) value[i] = order == 2 ? bestL[i] * (2 * bestL[i] - 1) : bestL[i];
    for (int e = 0; e < 6 && order == 2; ++e)
      value[4 + e] = 4 * bestL[kEdge[e][0]] * bestL[kEdge[e][1]];
    for (int a = 0; a < local; ++a) {
      const int d = dof[static_cast<size_t>(best)][a];
      (onBoundary[static_cast<size_t>(d)] ? ebt : et)
          .emplace_back(static_cast<int>(r), index[static_cast<size_t>(d)], value[a]);
    }
  }
  Eigen::SparseMatrix<double> E(points.rows(), nI), EB(points.rows(), nB);
  E.setFromTriplets(et.begin(), et.end());
  EB.setFromTriplets(ebt.begin(), ebt.end());

  // H = EB·G + E·K⁻¹·(−KB·G), solved in blocks of 64 hat functions.
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> llt(K);
  if (llt.info() != Eigen::Success) throw std::runtime_error("the stiffness matrix is not SPD");
  const Eigen::SparseMatrix<double> rhsAll = -(KB * G);
  Eigen::MatrixXd H = Eigen::MatrixXd(EB * G);
  for (int c0 = 0; c0 < m; c0 += 64) {
    const int cn = std::min(64, m - c0);
    const Eigen::MatrixXd rhs = rhsAll.middleCols(c0, cn);
    H.middleCols(c0, cn) += E * llt.solve(rhs);
  }
  stats.nodes = n, stats.interior = nI, stats.boundary = nB;
  stats.factorNonzeros = static_cast<long long>(llt.cholmod().lnz);
  stats.seconds = th::secondsSince(t0);
  return H;
}

// Reentrant cage edges (interior dihedral angle > π) as segments with their angle in degrees.
struct ReentrantEdge {
  Eigen::Vector3d a, b;
  double degrees;
};
std::vector<ReentrantEdge> reentrantEdges(const th::MatX3d& V, const th::MatX3i& F) {
  std::map<std::pair<int, int>, std::vector<int>> faces;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      faces[std::minmax(F(f, c), F(f, (c + 1) % 3))].push_back(static_cast<int>(f));
  auto normal = [&](int f) {
    const Eigen::Vector3d p = V.row(F(f, 0)), q = V.row(F(f, 1)), r = V.row(F(f, 2));
    return Eigen::Vector3d((q - p).cross(r - p).normalized());
  };
  std::vector<ReentrantEdge> out;
  for (const auto& [edge, fs2] : faces) {
    if (fs2.size() != 2) continue;
    const Eigen::Vector3d a = V.row(edge.first), b = V.row(edge.second);
    int opposite = -1;  // the corner of the second face off the edge
    for (int c = 0; c < 3; ++c)
      if (F(fs2[1], c) != edge.first && F(fs2[1], c) != edge.second) opposite = F(fs2[1], c);
    const Eigen::Vector3d n0 = normal(fs2[0]);
    if ((V.row(opposite).transpose() - a).dot(n0) <= 1e-12) continue;  // convex or flat
    const double bend = std::acos(std::clamp(n0.dot(normal(fs2[1])), -1.0, 1.0));
    out.push_back({a, b, 180.0 + bend * 180.0 / M_PI});
  }
  return out;
}

double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

}  // namespace

int main(int argc, char** argv) {
  const int order = argc > 1 ? std::atoi(argv[1]) : 1;
  const std::string switches = argc > 2 ? argv[2] : "pq1.5Q";
  const bool insert = argc > 3 && std::string(argv[3]) == "insert";
  const int refinements = argc > 4 ? std::atoi(argv[4]) : 1;
  if ((order != 1 && order != 2) || refinements < 1) {
    std::fprintf(stderr,
                 "usage: bench_fem_refinement [1|2] [TETGEN_SWITCHES] [insert|plain] [N ≥ 1]\n");
    return 2;
  }
  const th::Mesh generic = th::readObj(kSm / "generic_model.obj");
  const calibrate::Landmarks landmarks =
      calibrate::readLandmarks(kSm / "generic_landmarks.json", generic);
  const calibrate::CageTopology topology =
      calibrate::deriveCageTopology(calibrate::baseCagePoints(landmarks, generic.V), "landmarks");
  const calibrate::FitOptions options;  // the default grid, for comparison
  const calibrate::GenericBinding grid =
      calibrate::bindGeneric(generic, landmarks, topology, options, {});
  const th::MatX3d& cageV = grid.cage.V;
  const th::MatX3i& cageF = grid.cage.F;
  const calibrate::TriangleBvh bvh(cageV, cageF);

  auto t0 = Clock::now();
  TetMesh mesh = tetrahedralizeCage(cageV, cageF, insert ? generic.V : th::MatX3d(), switches);
  std::printf("P%d, TetGen %s%s: %zu vertices, %zu tets, %.2f s\n", order, switches.c_str(),
              insert ? " + model vertices" : "", mesh.P.size(), mesh.T.size(),
              th::secondsSince(t0));
  auto report = [&](const char* name, const FemStats& s, const Eigen::MatrixXd& H) {
    const Eigen::MatrixXd moved = H * cageV;
    std::printf(
        "  %s: %d nodes (%d interior, %d boundary; %d boundary nodes off the cage, by ≤ %.2g), "
        "nnz(L) %lld, %.2f s; min weight %.3g, partition-of-unity error %.2g, "
        "linear-precision error %.2g of the diagonal\n",
        name, s.nodes, s.interior, s.boundary, s.offCage, s.maxOffCage, s.factorNonzeros, s.seconds,
        H.minCoeff(), (H.rowwise().sum().array() - 1).abs().maxCoeff(),
        (moved - generic.V).rowwise().norm().maxCoeff() /
            th::boundingBox(generic.V).extent().norm());
  };
  FemStats stats;
  Eigen::MatrixXd coarse = femHarmonic(mesh, order, cageV, cageF, bvh, generic.V, stats);
  report("mesh", stats, coarse);
  std::printf("  against the default grid (32): max |ΔH| %.3g, mean %.3g\n",
              (coarse - grid.H).cwiseAbs().maxCoeff(), (coarse - grid.H).cwiseAbs().mean());
  Eigen::VectorXd perVertex;
  for (int level = 1; level <= refinements; ++level) {
    mesh = redRefine(mesh);
    const Eigen::MatrixXd fine = femHarmonic(mesh, order, cageV, cageF, bvh, generic.V, stats);
    report(("refined " + std::to_string(level) + "×").c_str(), stats, fine);
    const Eigen::MatrixXd change = (fine - coarse).cwiseAbs();
    perVertex = change.rowwise().maxCoeff();
    std::vector<double> sorted(perVertex.data(), perVertex.data() + perVertex.size());
    std::sort(sorted.begin(), sorted.end());
    std::printf(
        "refinement change %d → %d: max |ΔH| %.3g, p99 of the per-vertex max %.3g, mean |ΔH| "
        "%.3g\n",
        level - 1, level, sorted.back(),
        sorted[static_cast<size_t>(0.99 * static_cast<double>(sorted.size()))], change.mean());
    coarse = fine;
  }

  // Where the largest changes sit: their distance to the cage and to its nearest reentrant
  // edge, in mean cage edge lengths.
  const double edge = th::meanEdgeLength(cageV, cageF);
  const std::vector<ReentrantEdge> reentrant = reentrantEdges(cageV, cageF);
  std::vector<int> order10(static_cast<size_t>(perVertex.size()));
  std::iota(order10.begin(), order10.end(), 0);
  std::partial_sort(order10.begin(), order10.begin() + 10, order10.end(),
                    [&](int a, int b) { return perVertex[a] > perVertex[b]; });
  std::printf(
      "  %zu reentrant cage edges; the ten vertices the last refinement changed most "
      "(distances in mean cage edges, %.3f):\n",
      reentrant.size(), edge);
  for (int k = 0; k < 10; ++k) {
    const int v = order10[static_cast<size_t>(k)];
    const Eigen::Vector3d p = generic.V.row(v).transpose();
    double nearest = 1e300, angle = 0;
    for (const ReentrantEdge& r : reentrant) {
      const double d = segmentDistance(p, r.a, r.b);
      if (d < nearest) nearest = d, angle = r.degrees;
    }
    std::printf("    v%d: |ΔH| %.3g, to the cage %.2f, to a reentrant edge %.2f (%.0f°)\n", v,
                perVertex[v], bvh.closest(p).distance / edge, nearest / edge, angle);
  }
  return 0;
}
