// bench_calibrate: figures for the calibration (not a test; run on a quiet machine).
//   bench_calibrate precompute [R] [block]  harmonic coordinates of the seed's generic: time,
//                                           peak RSS, linear-precision error / bbox diagonal
//   bench_calibrate refine R1 R2            weight change between grid resolutions R1 and R2
//   bench_calibrate fit [R] [HEAD]          fit with a warm cache: landmarks → written face folder
// Each mode runs in its own process so the peak RSS is that mode's.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "calibrate/fit.h"
#include "common/json_file.h"
#include "common/obj_io.h"
#include "common/stopwatch.h"
#include "fit_face.h"

namespace {
namespace fs = std::filesystem;
using th::Clock;
double peakMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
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
  g.topology = calibrate::deriveCageTopology(calibrate::baseCagePoints(g.landmarks, g.mesh.V));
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

int precompute(int resolution, int block) {
  const Generic g = loadGeneric();
  calibrate::FitOptions o;
  o.harmonic.resolution = resolution;
  o.harmonic.blockSize = block;
  calibrate::BindReport r;
  const auto t0 = Clock::now();
  const calibrate::GenericBinding b =
      calibrate::bindGeneric(g.mesh, g.landmarks, g.topology, o, {}, &r);
  const double total = th::secondsSince(t0);
  const auto& h = r.harmonic;
  std::printf(
      "precompute R=%d block=%d: cage %.3f s, harmonic %.3f s (assemble %.3f, factor %.3f, solve "
      "%.3f), total %.3f s\n",
      resolution, block, r.cageSeconds, r.harmonicSeconds, h.assembleSeconds, h.factorSeconds,
      h.solveSeconds, total);
  std::printf(
      "  grid %dx%dx%d h=%.4f, unknowns %d, cut links %d (fallbacks %d), MVC corners %d, nnz(L) "
      "%lld\n",
      h.nx, h.ny, h.nz, h.cellSize, h.unknowns, h.cutLinks, h.cutFallbacks, h.mvcCorners,
      h.factorNonzeros);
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

int refine(int r1, int r2) {
  const Generic g = loadGeneric();
  calibrate::FitOptions o;
  o.harmonic.resolution = r1;
  const calibrate::GenericBinding a =
      calibrate::bindGeneric(g.mesh, g.landmarks, g.topology, o, {});
  o.harmonic.resolution = r2;
  const calibrate::GenericBinding b =
      calibrate::bindGeneric(g.mesh, g.landmarks, g.topology, o, {});
  const calibrate::RowMatrix d = a.H - b.H;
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
      "refine R=%d → R=%d: max |ΔH| %.3g, max row L1 %.3g, mean |ΔH| %.3g; fitted ict_neutral "
      "moves by max %.3g, mean %.3g (%% of head height)\n",
      r1, r2, d.cwiseAbs().maxCoeff(), d.cwiseAbs().rowwise().sum().maxCoeff(), d.cwiseAbs().mean(),
      100 * (fa.V - fb.V).rowwise().norm().maxCoeff() / height,
      100 * (fa.V - fb.V).rowwise().norm().mean() / height);
  return 0;
}

int fit(int resolution, const std::string& head) {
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
  app::FitRequest r;
  r.generic = tmp / "generic";
  r.input = kShared / "data" / "heads" / (head + ".obj");
  r.landmarks = kShared / "data" / "heads" / (head + ".landmarks.json");
  r.out = tmp / "out";
  r.cacheDir = tmp / "cache";
  r.options.harmonic.resolution = resolution;
  r.measure = false;
  app::fitFace(r);  // warms the cache
  const double before = peakMiB();
  double best = 1e9;
  nlohmann::json last;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    last = app::fitFace(r);
    best = std::min(best, th::secondsSince(t0));
  }
  std::printf("fit %s R=%d with warm cache: best of 5 %.3f s (stages:", head.c_str(), resolution,
              best);
  for (const auto& [k, v] : last["timings_s"].items())
    std::printf(" %s %.3f", k.c_str(), v.get<double>());
  std::printf("); peak RSS %.0f MiB (incl. the cold run: %.0f MiB)\n", peakMiB(), before);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "precompute";
  try {
    if (mode == "precompute")
      return precompute(argc > 2 ? std::atoi(argv[2]) : calibrate::HarmonicOptions{}.resolution,
                        argc > 3 ? std::atoi(argv[3]) : calibrate::HarmonicOptions{}.blockSize);
    if (mode == "refine")
      return refine(argc > 2 ? std::atoi(argv[2]) : 32, argc > 3 ? std::atoi(argv[3]) : 64);
    if (mode == "fit")
      return fit(argc > 2 ? std::atoi(argv[2]) : calibrate::HarmonicOptions{}.resolution,
                 argc > 3 ? argv[3] : "ict_neutral");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr,
               "usage: bench_calibrate precompute [R] [block] | refine R1 R2 | fit [R] [HEAD]\n");
  return 2;
}
