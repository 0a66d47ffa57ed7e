// bench_calibrate: figures for the calibration (not a test; run on a quiet machine).
//   bench_calibrate precompute METHOD [R] [block]  harmonic coordinates of the seed's generic:
//                                        time, peak RSS, linear-precision error / bbox diagonal
//   bench_calibrate refine METHOD R1 R2 [BAND]  weight change between two refinements (grid:
//                                        cells along the longest side; boundary: flux
//                                        subdivisions): mean, 99th percentile and max, overall
//                                        and by distance to the cage; BAND: the grid's
//                                        near-cage correction band in cells (0 = off)
//   bench_calibrate fit METHOD [R] [HEAD]  fit with a warm cache: landmarks → written face folder
//   bench_calibrate accuracy             grid 32, grid 64 and boundary 0 against boundary 1 (the
//                                        finest affordable solution, second order), at the
//                                        model's vertices
// METHOD is grid or boundary; R is the grid resolution or the boundary's flux subdivisions.
// Each mode runs in its own process so the peak RSS is that mode's.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "calibrate/fit.h"
#include "calibrate/triangle_bvh.h"
#include "common/json_file.h"
#include "common/obj_io.h"
#include "common/stopwatch.h"
#include "face/fit_face.h"

namespace {
namespace fs = std::filesystem;
using th::Clock;
double peakMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}
// User + system CPU seconds of this process (with the wall time: the machine is shared).
double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}
const fs::path kShared = TH_SHARED_DIR;
const fs::path kSm = kShared / "data" / "standardizeme";

struct Generic {
  th::Mesh mesh;
  calibrate::Landmarks landmarks;
  calibrate::CageTopology topology;
};
Generic loadGeneric() {
  Generic g;
  g.mesh = th::readObj(kSm / "generic_model.obj");
  g.landmarks = calibrate::readLandmarks(kSm / "generic_landmarks.json", g.mesh);
  g.topology =
      calibrate::deriveCageTopology(calibrate::baseCagePoints(g.landmarks, g.mesh.V), "landmarks");
  return g;
}

double affineError(const calibrate::GenericBinding& b, const th::Mesh& m) {
  Eigen::Matrix3d A;
  A << 1.1, 0.2, -0.1, 0.05, 0.9, 0.3, -0.2, 0.1, 1.2;
  const Eigen::RowVector3d t(1, -2, 3);
  const th::MatX3d moved = b.H * ((b.cage.V * A.transpose()).rowwise() + t);
  const th::MatX3d expected = (m.V * A.transpose()).rowwise() + t;
  return (moved - expected).rowwise().norm().maxCoeff() / th::boundingBox(m.V).extent().norm();
}

calibrate::HarmonicMethod parseMethod(const std::string& name) {
  if (name == "grid") return calibrate::HarmonicMethod::Grid;
  if (name == "boundary") return calibrate::HarmonicMethod::Boundary;
  throw std::invalid_argument("method must be grid or boundary, not " + name);
}

// The refinement parameter R: grid resolution or boundary flux subdivisions.
calibrate::HarmonicOptions harmonicOptions(calibrate::HarmonicMethod method, int r, int block) {
  calibrate::HarmonicOptions h;
  h.method = method;
  if (method == calibrate::HarmonicMethod::Grid)
    h.resolution = r;
  else
    h.fluxSubdivisions = r;
  if (block > 0)
    (method == calibrate::HarmonicMethod::Grid ? h.solveBlockSize : h.blockSize) = block;
  return h;
}

int precompute(calibrate::HarmonicMethod method, int resolution, int block) {
  const Generic g = loadGeneric();
  calibrate::FitOptions o;
  o.harmonic = harmonicOptions(method, resolution, block);
  calibrate::BindReport r;
  const auto t0 = Clock::now();
  const double cpu0 = cpuSeconds();
  const calibrate::GenericBinding b =
      calibrate::bindGeneric(g.mesh, g.landmarks, g.topology, o, {}, &r);
  const double total = th::secondsSince(t0), cpu = cpuSeconds() - cpu0;
  const auto& h = r.harmonic;
  std::printf(
      "precompute %s R=%d block=%d: cage %.3f s, harmonic %.3f s (assemble %.3f, factor %.3f, "
      "solve %.3f), total %.3f s wall, %.3f s CPU\n"
      "  CPU s (all threads): assemble %.3f, factor %.3f, solve %.3f\n",
      calibrate::harmonicMethodName(method), resolution,
      method == calibrate::HarmonicMethod::Grid ? o.harmonic.solveBlockSize : o.harmonic.blockSize,
      r.cageSeconds, r.harmonicSeconds, h.assembleSeconds, h.factorSeconds, h.solveSeconds, total,
      cpu, h.assembleCpuSeconds, h.factorCpuSeconds, h.solveCpuSeconds);
  if (method == calibrate::HarmonicMethod::Grid)
    std::printf(
        "  grid %dx%dx%d h=%.4f, unknowns %d, cut links %d (fallbacks %d), MVC corners %d, "
        "near-cage points %d, nnz(L) %lld\n",
        h.nx, h.ny, h.nz, h.cellSize, h.unknowns, h.cutLinks, h.cutFallbacks, h.mvcCorners,
        h.nearCagePoints, h.factorNonzeros);
  else
    std::printf("  flux faces %d, collocation points %d, min winding number %.12f\n",
                h.fluxUnknowns, h.collocationPoints, h.minWinding);
  std::printf(
      "  H %lldx%lld, min %.3g, partition-of-unity error %.3g, linear-precision error %.3g of the "
      "bbox diagonal\n",
      static_cast<long long>(b.H.rows()), static_cast<long long>(b.H.cols()), b.H.minCoeff(),
      (b.H.rowwise().sum().array() - 1).abs().maxCoeff(), affineError(b, g.mesh));
  std::printf("  cage: %lld vertices, scale %.2f, offset %.4f, ray misses %d, ear vertices %d\n",
              static_cast<long long>(b.cage.V.rows()), b.cage.scale, b.cage.offset,
              b.cage.rayMisses, b.cage.earVertices);
  std::printf("  peak RSS %.0f MiB\n", peakMiB());
  return 0;
}

int refine(calibrate::HarmonicMethod method, int r1, int r2, double band) {
  const Generic g = loadGeneric();
  calibrate::FitOptions o;
  o.harmonic = harmonicOptions(method, r1, 0);
  if (band >= 0) o.harmonic.boundaryBand = band;
  const calibrate::GenericBinding a =
      calibrate::bindGeneric(g.mesh, g.landmarks, g.topology, o, {});
  o.harmonic = harmonicOptions(method, r2, 0);
  if (band >= 0) o.harmonic.boundaryBand = band;
  std::printf("refine %s R=%d → R=%d, grid near-cage band %g mean cage edges\n",
              calibrate::harmonicMethodName(method), r1, r2, o.harmonic.boundaryBand);
  const calibrate::GenericBinding b =
      calibrate::bindGeneric(g.mesh, g.landmarks, g.topology, o, {});
  const calibrate::RowMatrix d = a.H - b.H;
  // The change per model vertex (largest |ΔH| in its row), overall and by distance to the cage,
  // in cage edges (mean edge length) and in cells of the coarser grid.
  {
    const calibrate::TriangleBvh bvh(a.cage.V, a.cage.F);
    const double edge = th::meanEdgeLength(a.cage.V, a.cage.F);
    const double cell = th::boundingBox(a.cage.V).extent().maxCoeff() / std::max(r1, 1);
    const Eigen::Index nv = g.mesh.V.rows();
    std::vector<double> change(static_cast<size_t>(nv)), dist(static_cast<size_t>(nv));
    for (Eigen::Index i = 0; i < nv; ++i) {
      change[static_cast<size_t>(i)] = d.row(i).cwiseAbs().maxCoeff();
      dist[static_cast<size_t>(i)] =
          (bvh.closest(g.mesh.V.row(i).transpose()).point - g.mesh.V.row(i).transpose()).norm();
    }
    auto summary = [&](const std::vector<double>& v) {
      if (v.empty()) return std::string("-");
      std::vector<double> s = v;
      std::sort(s.begin(), s.end());
      double sum = 0;
      for (double x : s) sum += x;
      const size_t p99 = std::min(s.size() - 1, static_cast<size_t>(0.99 * s.size()));
      char buf[160];
      std::snprintf(buf, sizeof buf, "%zu v: mean %.3g, p99 %.3g, max %.3g", s.size(),
                    sum / static_cast<double>(s.size()), s[p99], s.back());
      return std::string(buf);
    };
    std::printf("  per vertex max_j |ΔH_ij|: %s\n", summary(change).c_str());
    auto bands = [&](const char* unit, double length, const std::vector<double>& bounds) {
      std::printf("  by distance to the cage in %s (%.3f):\n", unit, length);
      double lo = 0;
      for (double hi : bounds) {
        std::vector<double> in;
        for (size_t i = 0; i < change.size(); ++i)
          if (dist[i] / length >= lo && dist[i] / length < hi) in.push_back(change[i]);
        std::printf("    [%g, %g): %s\n", lo, hi, summary(in).c_str());
        lo = hi;
      }
    };
    bands("mean cage edges", edge, {0.03, 0.1, 0.3, 1, 3, 1e30});
    if (method == calibrate::HarmonicMethod::Grid)
      bands("coarse grid cells", cell, {0.1, 0.25, 0.5, 1, 2, 4, 1e30});
    std::printf("  min weight %.3g → %.3g\n", a.H.minCoeff(), b.H.minCoeff());
  }
  // Also the effect on a real fit: the generic deformed by both onto one head's cage.
  const fs::path heads = kShared / "data" / "heads";
  const th::Mesh in = th::readObj(heads / "ict_neutral.obj");
  const calibrate::Landmarks il =
      calibrate::readLandmarks(heads / "ict_neutral.landmarks.json", in);
  const calibrate::FitResult fa =
      calibrate::fitGeneric(a, g.mesh, g.landmarks, in, il, g.topology, o);
  const calibrate::FitResult fb =
      calibrate::fitGeneric(b, g.mesh, g.landmarks, in, il, g.topology, o);
  const double height = calibrate::headHeight(in.V, il);
  std::printf(
      "refine %s R=%d → R=%d: max |ΔH| %.3g, max row L1 %.3g, mean |ΔH| %.3g; fitted ict_neutral "
      "moves by max %.3g, mean %.3g (%% of head height)\n",
      calibrate::harmonicMethodName(method), r1, r2, d.cwiseAbs().maxCoeff(),
      d.cwiseAbs().rowwise().sum().maxCoeff(), d.cwiseAbs().mean(),
      100 * (fa.V - fb.V).rowwise().norm().maxCoeff() / height,
      100 * (fa.V - fb.V).rowwise().norm().mean() / height);
  return 0;
}

int accuracy() {
  const Generic g = loadGeneric();
  auto bind = [&](calibrate::HarmonicMethod m, int r) {
    calibrate::FitOptions o;
    o.harmonic = harmonicOptions(m, r, 0);
    const auto t0 = Clock::now();
    calibrate::GenericBinding b = calibrate::bindGeneric(g.mesh, g.landmarks, g.topology, o, {});
    std::printf("  %s R=%d bound in %.1f s\n", calibrate::harmonicMethodName(m), r,
                th::secondsSince(t0));
    return b;
  };
  const calibrate::RowMatrix ref = bind(calibrate::HarmonicMethod::Boundary, 1).H;
  const std::pair<calibrate::HarmonicMethod, int> candidates[] = {
      {calibrate::HarmonicMethod::Boundary, 0},
      {calibrate::HarmonicMethod::Grid, 32},
      {calibrate::HarmonicMethod::Grid, 64}};
  for (const auto& [m, r] : candidates) {
    const calibrate::RowMatrix d = bind(m, r).H - ref;
    std::printf(
        "accuracy %s R=%d vs boundary R=1: max |ΔH| %.3g, max row L1 %.3g, mean |ΔH| %.3g\n",
        calibrate::harmonicMethodName(m), r, d.cwiseAbs().maxCoeff(),
        d.cwiseAbs().rowwise().sum().maxCoeff(), d.cwiseAbs().mean());
  }
  return 0;
}

int fit(calibrate::HarmonicMethod method, int resolution, const std::string& head) {
  const fs::path tmp = fs::temp_directory_path() / "bench_calibrate";
  fs::create_directories(tmp);
  nlohmann::json face = {{"format", "talkinghead-face"},
                         {"version", 1},
                         {"name", "standardizeme-generic"},
                         {"mesh", (kSm / "generic_model.obj").string()},
                         {"fdp", (kSm / "generic_model.fdp").string()},
                         {"landmarks", (kSm / "generic_landmarks.json").string()},
                         {"texture", (kSm / "texture.png").string()}};
  th::writeJsonFile(tmp / "generic" / "face.json", face);
  face::FitRequest r;
  r.generic = tmp / "generic";
  r.input = kShared / "data" / "heads" / (head + ".obj");
  r.landmarks = kShared / "data" / "heads" / (head + ".landmarks.json");
  r.out = tmp / "out";
  r.cacheDir = tmp / "cache";
  r.options.harmonic = harmonicOptions(method, resolution, 0);
  r.measure = false;
  face::fitFace(r);  // warms the cache
  const double before = peakMiB();
  double best = 1e9;
  nlohmann::json last;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    last = face::fitFace(r).toJson();
    best = std::min(best, th::secondsSince(t0));
  }
  std::printf("fit %s %s R=%d with warm cache: best of 5 %.3f s (stages:",
              calibrate::harmonicMethodName(method), head.c_str(), resolution, best);
  for (const auto& [k, v] : last["timings_s"].items())
    std::printf(" %s %.3f", k.c_str(), v.get<double>());
  std::printf("); peak RSS %.0f MiB (incl. the cold run: %.0f MiB)\n", peakMiB(), before);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "precompute";
  try {
    if (mode == "accuracy") return accuracy();
    const calibrate::HarmonicMethod method = parseMethod(
        argc > 2 ? argv[2] : calibrate::harmonicMethodName(calibrate::HarmonicOptions{}.method));
    const bool grid = method == calibrate::HarmonicMethod::Grid;
    const int r = argc > 3 ? std::atoi(argv[3])
                           : (grid ? calibrate::HarmonicOptions{}.resolution
                                   : calibrate::HarmonicOptions{}.fluxSubdivisions);
    if (mode == "precompute") return precompute(method, r, argc > 4 ? std::atoi(argv[4]) : 0);
    if (mode == "refine")
      return refine(method, argc > 3 ? r : (grid ? 32 : 0),
                    argc > 4 ? std::atoi(argv[4]) : (grid ? 64 : 1),
                    argc > 5 ? std::atof(argv[5]) : -1);
    if (mode == "fit") return fit(method, r, argc > 4 ? argv[4] : "ict_neutral");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr,
               "usage: bench_calibrate precompute grid|boundary [R] [block] | refine grid|boundary "
               "R1 R2 [BAND] | fit grid|boundary [R] [HEAD] | accuracy\n");
  return 2;
}
