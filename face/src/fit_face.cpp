#include "face/fit_face.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <map>

#include <unistd.h>

#include "calibrate/measure.h"
#include "calibrate/neck_cut.h"
#include "calibrate/part_seating.h"
#include "calibrate/triangle_bvh.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/gltf_io.h"
#include "common/json_file.h"
#include "common/mesh_colour.h"
#include "common/obj_io.h"
#include "common/staged_folder.h"
#include "common/stopwatch.h"
#include "face/animation_containment.h"
#include "face/face.h"
#include "face/fit_report.h"
#include "face/texture_transfer.h"
#include "faps/face_fapu.h"
#include "faps/face_rig.h"

namespace face {
namespace fs = std::filesystem;
namespace {

// Triangles whose normal turned against the generic's own (calibrate::invertedTriangles).
int invertedTriangles(const th::Mesh& generic, const th::MatX3d& V) {
  const std::vector<bool> inv = calibrate::invertedTriangles(generic.V, generic.F, V);
  return static_cast<int>(std::count(inv.begin(), inv.end(), true));
}
using th::Clock;

// Per input landmark with a generic vertex: where the fit V put that vertex, against the landmark.
std::vector<LandmarkError> landmarkErrors(const th::MatX3d& V, const Face& generic,
                                          const calibrate::Landmarks& inputLandmarks) {
  std::vector<LandmarkError> out;
  for (const calibrate::Landmark& l : inputLandmarks.points) {
    const calibrate::Landmark* g = generic.landmarks.find(l.name);
    if (!g || g->vertex < 0) continue;
    std::string part = "skin";
    for (const FacePart& p : generic.manifest.parts.parts)
      if (g->vertex >= p.firstVertex && g->vertex < p.firstVertex + p.vertexCount) part = p.name;
    out.push_back({l.name, g->vertex, part, (V.row(g->vertex).transpose() - l.position).norm()});
  }
  return out;
}

// Where `at` (a sample on the outer-skin triangles of V, F) lies: its nearest outer-skin vertex,
// whether that vertex is on the outer skin's open border, and the nearest fitted landmark.
MaxSample maxSample(const th::MatX3d& V, const th::MatX3i& F, const std::vector<VertexKind>& kinds,
                    const Eigen::Vector3d& at, const calibrate::Landmarks& genericLandmarks) {
  MaxSample m;
  m.point = at;
  std::map<std::pair<int, int>, int> edgeUses;
  std::vector<char> used(static_cast<size_t>(V.rows()), 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    bool outer = true;
    for (int k = 0; k < 3; ++k)
      outer = outer && kinds[static_cast<size_t>(F(f, k))] == VertexKind::OuterSkin;
    if (!outer) continue;
    for (int k = 0; k < 3; ++k) {
      const int u = F(f, k), w = F(f, (k + 1) % 3);
      ++edgeUses[{std::min(u, w), std::max(u, w)}];
      used[static_cast<size_t>(u)] = 1;
    }
  }
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (!used[static_cast<size_t>(v)]) continue;
    const double d = (V.row(v).transpose() - at).squaredNorm();
    if (d < best) best = d, m.vertex = static_cast<int>(v);
  }
  for (const auto& [e, uses] : edgeUses)
    if (uses == 1 && (e.first == m.vertex || e.second == m.vertex)) m.onBorder = true;
  best = std::numeric_limits<double>::infinity();
  for (const calibrate::Landmark& l : genericLandmarks.points) {
    if (l.vertex < 0) continue;
    const double d = (V.row(l.vertex).transpose() - at).norm();
    if (d < best) best = d, m.nearestLandmark = l.name, m.landmarkDistance = d;
  }
  return m;
}

// Peak memory of a grid solve, from the measured 4.75 GB at resolution 128 on the seed's
// generic (issue 22), scaled as a 3-D grid's Cholesky factor grows (∝ unknowns^4/3 ∝ r⁴).
double estimatedGridBytes(int resolution) {
  const double r = resolution / 128.0;
  return 4.75e9 * r * r * r * r;
}

double physicalMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 0.0;
}

std::string hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}
}  // namespace

fs::path defaultCacheDir() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return fs::path(x) / "talkinghead";
  if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".cache" / "talkinghead";
  return {};
}

BoundGeneric bindGenericFace(const Face& generic, const std::optional<fs::path>& cageTopology,
                             const fs::path& cacheDir, const calibrate::FitOptions& options,
                             bool showProgress) {
  const auto t = Clock::now();
  BoundGeneric out;
  calibrate::CageTopology& topology = out.topology;
  if (cageTopology) {
    topology = calibrate::readCageTopology(*cageTopology);
  } else {
    topology =
        calibrate::deriveCageTopology(calibrate::baseCagePoints(generic.landmarks, generic.mesh.V),
                                      generic.manifest.landmarks.string());
  }
  out.topologySeconds = th::secondsSince(t);

  fs::path& cacheFile = out.cacheFile;
  if (!cacheDir.empty()) {
    const std::uint64_t key = calibrate::bindingKey(generic.mesh, generic.landmarks, topology,
                                                    options.cage, options.harmonic);
    cacheFile = cacheDir / ("binding-" + hex(key) + ".bin");
    // A cold fit killed while saving its cache leaves ".binding-….bin.tmp<pid>_…" (~50 MB).
    th::sweepStaleEntries(cacheDir, ".binding-", ".tmp");
  }
  std::error_code ec;
  if (options.harmonic.method == calibrate::HarmonicMethod::Grid &&
      (cacheFile.empty() || !fs::exists(cacheFile, ec))) {
    const double need = estimatedGridBytes(options.harmonic.resolution),
                 have = physicalMemoryBytes();
    if (have > 0 && need > 0.9 * have)
      throw th::EnvironmentError(
          "--resolution " + std::to_string(options.harmonic.resolution) + " needs about " +
          std::to_string(static_cast<long long>(need / 1e9 + 0.5)) +
          " GB for the harmonic solve; this machine has " +
          std::to_string(static_cast<long long>(have / 1e9 + 0.5)) + " GB (use a lower one)");
  }
  calibrate::ProgressFn progress;
  if (showProgress)
    progress = [](int done, int all) {
      const int width = 30, filled = width * done / std::max(all, 1);
      std::cerr << "\rharmonic coordinates [" << std::string(static_cast<size_t>(filled), '#')
                << std::string(static_cast<size_t>(width - filled), ' ') << "] " << done << "/"
                << all << (done == all ? "\n" : "") << std::flush;
    };
  out.binding =
      calibrate::bindGeneric(generic.mesh, generic.landmarks, topology, options, cacheFile,
                             &out.report, progress, generic.manifest.mesh.string());
  // The cache keeps H in float32; rounding a fresh H the same way makes the fit the same to the
  // last bit whether its binding was just built, loaded from the cache or never cached.
  if (!out.report.fromCache) out.binding.H = out.binding.H.cast<float>().cast<double>();
  if (!out.report.cacheWarning.empty())
    std::cerr << "warning: " << out.report.cacheWarning << " (the fit goes on)\n";
  return out;
}

void seatPartsForAnimation(calibrate::FitResult& fit, const Face& generic,
                           const calibrate::Landmarks& inputLandmarks,
                           const calibrate::FitOptions& options, const std::string& inputName) {
  if (options.method != calibrate::FitMethod::Refined || !options.seatParts ||
      !options.seatForAnimation || generic.manifest.parts.empty())
    return;
  // The fitted face as writeFittedFaceFolder writes it: the generic's FDP and parts, its
  // landmarks at the fitted vertices, the FAPU measured on it.
  faps::FeaturePoints marked;
  for (const calibrate::Landmark& l : generic.landmarks.points)
    if (l.vertex >= 0) marked[l.name] = fit.V.row(l.vertex).transpose();
  const faps::FaceFapu measured =
      faps::measureFaceFapu(fit.V, generic.fdp, std::move(marked), inputName);
  const faps::FaceRig rig = faps::buildFaceRig(fit.V, generic.mesh.F, generic.fdp, measured.points,
                                               measured.fapu, generic.manifest.fdp.string());
  std::vector<th::MatX3d> offsets;
  th::MatX3d posed;
  for (const FapValues& v : seatingPoses()) {
    rig.deform(v, posed);
    offsets.push_back(posed - rig.neutral);
  }
  // One label per inner part (markers included: nothing crosses them, so they stay).
  std::vector<int> label(static_cast<size_t>(fit.V.rows()), 0);
  int next = 0;
  for (const FacePart& p : generic.manifest.parts.parts) {
    if (p.kind == PartKind::Skin) continue;
    ++next;
    for (int v = p.firstVertex; v < p.firstVertex + p.vertexCount; ++v)
      label[static_cast<size_t>(v)] = next;
  }
  fit.poseSeats = calibrate::seatForPoses(
      fit.V, generic.mesh.F, generic.mesh.V, label, calibrate::faceForward(inputLandmarks),
      cavityMask(generic.manifest.parts, generic.mesh.vertexCount()), offsets, options.seat);
  fit.deformed = fit.V;
}

FitReport fitFace(const FitRequest& req) {
  // The output folder first: a read-only file system, /proc or a file in the way fail now, not
  // after the fit; everything is written into a staging folder swapped in at the end.
  th::StagedFolder staged(req.out, "face.json", "--out");
  FitReport report;
  std::map<std::string, double>& timings = report.timings;
  const auto total = Clock::now();
  const auto checkpoint = [&req] {
    if (req.checkpoint) req.checkpoint();
  };

  auto t = Clock::now();
  const Face generic = loadFace(req.generic);
  timings["load_generic"] = th::secondsSince(t);
  checkpoint();

  t = Clock::now();
  th::MeshColour colour;  // the head's own colour, when it has one (texture or vertex colours)
  th::Mesh input = th::readMeshWithColour(req.input, &colour);  // OBJ, glTF or GLB
  const bool bake = req.textureTransfer && !colour.empty();
  if (bake) {
    // Checked before any work: a broken texture fails now, not after the fit.
    calibrate::checkColourSource(
        {&input, colour.texture.width > 0 ? &colour.texture : nullptr,
         colour.vertexColours.rows() > 0 ? &colour.vertexColours : nullptr},
        req.input.string());
    if (!generic.mesh.hasUV())
      throw th::InputError(generic.manifest.mesh.string(), 0,
                           "the generic has no texture coordinates to bake the input's colour "
                           "into (use --no-texture-transfer)");
  }
  const calibrate::Landmarks inputLandmarks = calibrate::readLandmarks(req.landmarks, input);
  const StrayGeometry stray = ignoreStrayGeometry(input, inputLandmarks, req.landmarks.string());
  if (stray.unreferencedVertices > 0 || stray.farComponents > 0)
    std::cerr << "warning: " << req.input.string() << ": ignoring " << stray.unreferencedVertices
              << " vertices no triangle uses and " << stray.farComponents
              << " components far from the landmarks (" << stray.farTriangles << " triangles)\n";
  const double headHeight = calibrate::headHeight(input.V, inputLandmarks);  // report units
  timings["load_input"] = th::secondsSince(t);
  checkpoint();

  t = Clock::now();
  BoundGeneric bound =
      bindGenericFace(generic, req.cageTopology, req.cacheDir, req.options, req.progress);
  timings["topology"] = bound.topologySeconds;
  timings["bind"] = th::secondsSince(t) - bound.topologySeconds;
  checkpoint();

  t = Clock::now();
  calibrate::FitResult fit =
      calibrate::fitGeneric(bound.binding, generic.mesh, generic.landmarks, input, inputLandmarks,
                            bound.topology, req.options, req.input.string(),
                            cavityMask(generic.manifest.parts, generic.mesh.vertexCount()),
                            capMask(generic.manifest.parts, generic.mesh.vertexCount()));
  timings["input_cage"] = fit.cageSeconds;
  timings["deform_and_rescale"] = fit.deformSeconds;
  if (req.options.method == calibrate::FitMethod::Refined) timings["refine"] = fit.refineSeconds;
  checkpoint();

  t = Clock::now();
  seatPartsForAnimation(fit, generic, inputLandmarks, req.options, req.input.string());
  if (!fit.poseSeats.empty()) timings["seat_poses"] = th::secondsSince(t);
  checkpoint();

  t = Clock::now();
  std::optional<TransferredTexture> baked;
  if (bake) {
    baked = transferTexture(generic, fit.V, input, colour, headHeight, req.textureSize);
    report.texture = baked->report;
    timings["texture"] = th::secondsSince(t);
    checkpoint();
    t = Clock::now();
  } else {
    report.texture.why =
        !req.textureTransfer ? "--no-texture-transfer" : "the input carries no colour";
  }
  const FittedFaceFolder written =
      writeFittedFaceFolder(staged.path(), generic, fit.V, bound.binding.cage, fit.inputCage,
                            req.input, baked ? &baked->image : nullptr);
  timings["write"] = th::secondsSince(t);
  checkpoint();
  th::Mesh fitted = generic.mesh;  // exact positions (the written OBJ is rounded)
  fitted.V = fit.V;

  report.generic = generic.manifest.manifestPath.string();
  report.input = req.input.string();
  report.landmarks = req.landmarks.string();
  report.topology = bound.topology.origin;
  report.ignored = stray;
  report.cacheFile = bound.cacheFile.string();
  report.bind = bound.report;
  report.options = req.options;
  report.genericCage = bound.binding.cage;
  report.fapu = written.fapu;
  report.fapuNotes = written.fapuNotes;
  timings["fit_total"] = th::secondsSince(total);
  checkpoint();
  if (req.measure) {
    t = Clock::now();
    // Input→fit once, split by where its closest fitted points lie (issue 7: how much of it is
    // input geometry the generic has no counterpart for); its whole is the usual b_to_a.
    const std::vector<bool> cap = capMask(generic.manifest.parts, generic.mesh.vertexCount());
    const calibrate::Landmark* chin = inputLandmarks.find("2.1");
    const calibrate::NeckCut cut =
        cap.empty() ? calibrate::NeckCut{}
                    : calibrate::findNeckCut(
                          input.V, input.F,
                          chin ? chin->position.y() : std::numeric_limits<double>::infinity());
    const calibrate::TriangleBvh inputBvh(input.V, input.F);
    const auto measureFit = [&](const th::Mesh& fittedMesh, const th::MatX3d& V) {
      FitQuality q;
      q.inputToFitted = calibrate::oneSidedDistanceSplit(input, fittedMesh);
      q.distance.ab = calibrate::oneSidedDistance(fittedMesh, input);
      q.distance.ba = q.inputToFitted.all;
      q.distance.hausdorff = std::max(q.distance.ab.max, q.distance.ba.max);
      q.headHeight = headHeight;
      const std::vector<VertexKind> kinds =
          vertexKinds(generic.manifest.parts, fittedMesh.vertexCount());
      if (generic.manifest.parts.empty()) {
        q.outerSkin = q.distance;
      } else {
        const th::Mesh outer = trianglesOfKind(fittedMesh, kinds, VertexKind::OuterSkin);
        q.outerSkin.ab = calibrate::oneSidedDistance(outer, input);
        q.outerSkin.ba = calibrate::oneSidedDistance(input, outer);
        q.outerSkin.hausdorff = std::max(q.outerSkin.ab.max, q.outerSkin.ba.max);
      }
      q.outerSkinMax = maxSample(V, fittedMesh.F, kinds, q.outerSkin.ab.maxAt, generic.landmarks);
      q.neck = calibrate::measureNeck(V, fittedMesh.F, cap, inputBvh, cut);
      q.crossings = partCrossings(V, fittedMesh.F, generic.manifest.parts);
      q.invertedTriangles = invertedTriangles(generic.mesh, V);
      q.landmarks = landmarkErrors(V, generic, inputLandmarks);
      double worst = 0;
      for (const LandmarkError& e : q.landmarks) worst = std::max(worst, e.distance);
      q.landmarkMaxPercentOfHeight = 100 * worst / headHeight;
      return q;
    };
    report.quality = measureFit(written.face.mesh, fitted.V);
    if (req.compare && fit.paperV.rows() == fitted.V.rows()) {
      th::Mesh paper = fitted;
      paper.V = fit.paperV;
      report.qualityPaper = measureFit(paper, paper.V);
    }
    timings["measure"] = th::secondsSince(t);
    checkpoint();
  }
  fit.V.resize(0, 3);  // the report keeps the fit's record, not its positions
  fit.deformed.resize(0, 3);
  fit.paperV.resize(0, 3);
  report.fit = std::move(fit);
  nlohmann::json reportJson = report.toJson();
  if (req.landmarkProposal) {
    th::writeJsonFile(staged.path() / "proposed_landmarks.json", req.landmarkProposal->file);
    reportJson["landmarks_proposal"] = req.landmarkProposal->summary;
  }
  th::writeJsonFile(staged.path() / "report.json", reportJson);
  staged.commit();
  return report;
}

}  // namespace face
