#include "fit_face.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include <unistd.h>

#include "calibrate/measure.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/gltf_io.h"
#include "common/json_file.h"
#include "common/mesh_colour.h"
#include "common/obj_io.h"
#include "common/staged_folder.h"
#include "common/stopwatch.h"
#include "face_folder.h"
#include "faps/face_rig.h"
#include "measure_json.h"
#include "texture_transfer.h"

namespace app {
namespace fs = std::filesystem;
namespace {

// Triangles whose normal turned against the generic's own (calibrate::invertedTriangles).
int invertedTriangles(const th::Mesh& generic, const th::MatX3d& V) {
  const std::vector<bool> inv = calibrate::invertedTriangles(generic.V, generic.F, V);
  return static_cast<int>(std::count(inv.begin(), inv.end(), true));
}
using th::Clock;

nlohmann::json cageJson(const calibrate::Cage& c) {
  nlohmann::json j = {{"vertices", c.V.rows()},
                      {"triangles", c.F.rows()},
                      {"scale", c.scale},
                      {"offset", c.offset},
                      {"ray_misses", c.rayMisses},
                      {"misses_recovered_in_cone", c.missesRecovered},
                      {"ear_vertices", c.earVertices},
                      {"folded_triangles", c.foldedTriangles},
                      {"folds_remaining", c.foldsRemaining},
                      {"base_triangles_facing_centroid", c.baseFoldedTriangles}};
  j["notes"] = c.notes;
  return j;
}

void writeCage(const fs::path& path, const calibrate::Cage& c, const std::string& header) {
  th::Mesh m;
  m.V = c.V;
  m.F = c.F;
  th::writeObj(path, m, nullptr, header);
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
    try {
      topology = calibrate::deriveCageTopology(
          calibrate::baseCagePoints(generic.landmarks, generic.mesh.V));
    } catch (const std::invalid_argument& e) {
      throw th::InputError(generic.manifest.landmarks.string(), 0,
                           std::string("cannot derive the cage topology: ") + e.what());
    }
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
  try {
    out.binding = calibrate::bindGeneric(generic.mesh, generic.landmarks, topology, options,
                                         cacheFile, &out.report, progress);
  } catch (const std::invalid_argument& e) {
    throw th::InputError(generic.manifest.mesh.string(), 0,
                         std::string("cannot bind the generic: ") + e.what());
  }
  // The cache keeps H in float32; rounding a fresh H the same way makes the fit the same to the
  // last bit whether its binding was just built, loaded from the cache or never cached.
  if (!out.report.fromCache) out.binding.H = out.binding.H.cast<float>().cast<double>();
  if (!out.report.cacheWarning.empty())
    std::cerr << "warning: " << out.report.cacheWarning << " (the fit goes on)\n";
  return out;
}

FittedFaceFolder writeFittedFaceFolder(const fs::path& out, const Face& generic,
                                       const th::MatX3d& fittedV,
                                       const calibrate::Cage& genericCage,
                                       const calibrate::Cage& inputCage, const fs::path& input,
                                       const th::Rgba8Image* texture) {
  // The fitted face: the generic's topology and UVs, new positions.
  th::Mesh fitted = generic.mesh;
  fitted.V = fittedV;
  fitted.materialLibrary
      .clear();  // the .mtl stays with the generic; the manifest names the texture
  fitted.materialName.clear();

  calibrate::Landmarks landmarks = generic.landmarks;
  faps::FeaturePoints points;
  for (calibrate::Landmark& l : landmarks.points) {
    if (l.vertex >= 0)
      l.position = fitted.V.row(l.vertex).transpose();
    else
      l.position = fittedV.row(0).transpose();  // unreachable for loadFace'd generics with vertices
    points[l.name] = l.position;
  }
  for (const auto& [name, p] : faps::featurePointsFromFdp(generic.fdp, fitted.V)) points[name] = p;
  nlohmann::json fapuNotes = nlohmann::json::array();
  if (!points.count("9.15")) {
    Eigen::Vector3d sn;
    if (faps::estimateSubnasale(fitted.V, points, &sn)) {
      points["9.15"] = sn;
      fapuNotes.push_back("9.15 (subnasale) estimated from the mid-sagittal profile");
    }
  }
  faps::FapuReport fapuReport;
  faps::Fapu fapu;
  try {
    fapu = faps::measureFapu(points, &fapuReport);
  } catch (const std::invalid_argument& e) {
    throw th::InputError(input.string(), 0,
                         std::string("cannot measure FAPU on the fitted face: ") + e.what());
  }
  for (const std::string& n : fapuReport.notes) fapuNotes.push_back(n);
  faps::Fdp fdp = generic.fdp;
  fdp.headerFapu = faps::FdpHeaderFapu{fapu.ES0, fapu.IRISD0, fapu.ENS0, fapu.MNS0, fapu.MW0};

  fs::create_directories(out);
  const std::string stem = input.stem().string();
  th::writeObj(
      out / "mesh.obj", fitted, nullptr,
      "talkinghead fit: " + generic.manifest.name + " fitted to " + input.filename().string());
  faps::writeFdp(out / "face.fdp", fdp);
  calibrate::writeLandmarks(out / "landmarks.json", landmarks, "mesh.obj");
  writeCage(out / "generic_cage.obj", genericCage, "talkinghead fit: the generic's cage");
  writeCage(out / "input_cage.obj", inputCage,
            "talkinghead fit: the input's cage (same vertex order)");
  FaceManifest m;
  m.name = stem;
  m.mesh = out / "mesh.obj";
  m.fdp = out / "face.fdp";
  m.landmarks = out / "landmarks.json";
  if (texture) {
    th::writePngFile(out / "texture.png", *texture);
    m.texture = out / "texture.png";
  } else if (generic.manifest.texture) {
    const fs::path tex = out / ("texture" + generic.manifest.texture->extension().string());
    th::copyFileAtomically(*generic.manifest.texture, tex);
    m.texture = tex;
  }
  writeFaceManifest(out, m);

  // Read back what was written: the folder must load as a face.
  return {loadFace(out), fapu, fapuNotes};
}

StrayGeometry ignoreStrayGeometry(th::Mesh& mesh, const calibrate::Landmarks& landmarks,
                                  const std::string& landmarksFile) {
  StrayGeometry out;
  const Eigen::Index nv = mesh.V.rows(), nf = mesh.F.rows();
  if (nv == 0 || nf == 0) return out;
  // Components of the triangles (vertices joined through shared faces), union-find.
  std::vector<int> parent(static_cast<size_t>(nv));
  for (Eigen::Index i = 0; i < nv; ++i) parent[static_cast<size_t>(i)] = static_cast<int>(i);
  const auto root = [&](int v) {
    while (parent[static_cast<size_t>(v)] != v)
      v = parent[static_cast<size_t>(v)] =
          parent[static_cast<size_t>(parent[static_cast<size_t>(v)])];
    return v;
  };
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 1; k < 3; ++k) {
      const int a = root(mesh.F(f, 0)), b = root(mesh.F(f, k));
      if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
    }
  // The landmarks' box, widened by half its diagonal: a component with no vertex in it is far
  // from the landmarked surface (a stray triangle, a prop, a second object).
  const th::Aabb box = th::boundingBox(landmarks.positions());
  const double margin = 0.5 * box.extent().norm();
  const Eigen::Vector3d lo = (box.min.array() - margin).matrix(),
                        hi = (box.max.array() + margin).matrix();
  std::vector<char> compNear(static_cast<size_t>(nv), 0);
  std::vector<int> compFaces(static_cast<size_t>(nv), 0);
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Eigen::Vector3d p = mesh.V.row(i).transpose();
    if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all())
      compNear[static_cast<size_t>(root(static_cast<int>(i)))] = 1;
  }
  for (Eigen::Index f = 0; f < nf; ++f) ++compFaces[static_cast<size_t>(root(mesh.F(f, 0)))];
  std::vector<char> dropComp(static_cast<size_t>(nv), 0);
  for (Eigen::Index c = 0; c < nv; ++c)
    if (compFaces[static_cast<size_t>(c)] > 0 && !compNear[static_cast<size_t>(c)] &&
        2 * compFaces[static_cast<size_t>(c)] < nf) {
      dropComp[static_cast<size_t>(c)] = 1;
      ++out.farComponents;
      out.farTriangles += compFaces[static_cast<size_t>(c)];
    }
  if (out.farComponents > 0) {
    th::MatX3i F(nf - out.farTriangles, 3), FUV;
    const bool uv = mesh.hasUV();
    if (uv) FUV.resize(F.rows(), 3);
    Eigen::Index k = 0;
    for (Eigen::Index f = 0; f < nf; ++f) {
      if (dropComp[static_cast<size_t>(root(mesh.F(f, 0)))]) continue;
      F.row(k) = mesh.F.row(f);
      if (uv) FUV.row(k) = mesh.FUV.row(f);
      ++k;
    }
    mesh.F = F;
    if (uv) mesh.FUV = FUV;
  }
  // Vertices no (kept) triangle uses: moved onto a vertex of the surface, so bounding boxes and
  // vertex samples see only the surface while every index (landmarks, FDP) stays valid.
  std::vector<char> used(static_cast<size_t>(nv), 0);
  for (Eigen::Index i = 0; i < mesh.F.size(); ++i) used[static_cast<size_t>(mesh.F.data()[i])] = 1;
  for (const calibrate::Landmark& l : landmarks.points)
    if (l.vertex >= 0 && !used[static_cast<size_t>(l.vertex)])
      throw th::InputError(landmarksFile, 0,
                           "'" + l.name + "' is on vertex " + std::to_string(l.vertex) +
                               ", which no triangle of the head uses (stray geometry)");
  const Eigen::RowVector3d anchor = mesh.V.row(mesh.F(0, 0));
  for (Eigen::Index i = 0; i < nv; ++i)
    if (!used[static_cast<size_t>(i)]) {
      mesh.V.row(i) = anchor;
      ++out.unreferencedVertices;
    }
  return out;
}

nlohmann::json fitFace(const FitRequest& req) {
  // The output folder first: a read-only file system, /proc or a file in the way fail now, not
  // after the fit; everything is written into a staging folder swapped in at the end.
  th::StagedFolder staged(req.out, "face.json", "--out");
  nlohmann::json report;
  nlohmann::json& timings = report["timings_s"];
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
  timings["load_input"] = th::secondsSince(t);
  checkpoint();

  t = Clock::now();
  const BoundGeneric bound =
      bindGenericFace(generic, req.cageTopology, req.cacheDir, req.options, req.progress);
  const calibrate::CageTopology& topology = bound.topology;
  const calibrate::GenericBinding& binding = bound.binding;
  const calibrate::BindReport& bind = bound.report;
  const fs::path& cacheFile = bound.cacheFile;
  timings["topology"] = bound.topologySeconds;
  timings["bind"] = th::secondsSince(t) - bound.topologySeconds;
  checkpoint();

  t = Clock::now();
  calibrate::FitResult fit =
      calibrate::fitGeneric(binding, generic.mesh, generic.landmarks, input, inputLandmarks,
                            topology, req.options, req.input.string());
  timings["input_cage"] = fit.cageSeconds;
  timings["deform_and_rescale"] = fit.deformSeconds;
  if (req.options.method == calibrate::FitMethod::Refined) timings["refine"] = fit.refineSeconds;
  checkpoint();

  t = Clock::now();
  std::optional<TransferredTexture> baked;
  if (bake) {
    baked = transferTexture(generic, fit.V, input, colour,
                            calibrate::headHeight(input.V, inputLandmarks), req.textureSize);
    timings["texture"] = th::secondsSince(t);
    checkpoint();
    t = Clock::now();
  }
  const FittedFaceFolder written =
      writeFittedFaceFolder(staged.path(), generic, fit.V, binding.cage, fit.inputCage, req.input,
                            baked ? &baked->image : nullptr);
  timings["write"] = th::secondsSince(t);
  checkpoint();
  const faps::Fapu& fapu = written.fapu;
  const nlohmann::json& fapuNotes = written.fapuNotes;
  const Face& check = written.face;
  th::Mesh fitted = generic.mesh;  // exact positions (the written OBJ is rounded)
  fitted.V = fit.V;

  report["generic"] = generic.manifest.manifestPath.string();
  report["input"] = req.input.string();
  report["landmarks"] = req.landmarks.string();
  report["topology"] = topology.origin;
  report["input_ignored"] = {
      {"unreferenced_vertices", stray.unreferencedVertices},
      {"far_components", stray.farComponents},
      {"far_triangles", stray.farTriangles},
      {"note",
       "vertices no triangle uses, and components with no vertex within half the landmarks' "
       "diagonal of their box, are left out of the fit and of the measurement"}};
  report["cache"] = {
      {"file", cacheFile.string()}, {"used", bind.fromCache}, {"note", bind.cacheNote}};
  if (!bind.cacheWarning.empty()) report["cache"]["warning"] = bind.cacheWarning;
  if (!bind.fromCache && bind.harmonic.method == calibrate::HarmonicMethod::Boundary)
    report["harmonic"] = {{"method", "boundary"},
                          {"flux_faces", bind.harmonic.fluxUnknowns},
                          {"min_winding", bind.harmonic.minWinding},
                          {"cage_s", bind.cageSeconds},
                          {"solve_s", bind.harmonicSeconds}};
  else if (!bind.fromCache)
    report["harmonic"] = {{"method", "grid"},
                          {"grid", {bind.harmonic.nx, bind.harmonic.ny, bind.harmonic.nz}},
                          {"cell_size", bind.harmonic.cellSize},
                          {"unknowns", bind.harmonic.unknowns},
                          {"cut_links", bind.harmonic.cutLinks},
                          {"cut_fallbacks", bind.harmonic.cutFallbacks},
                          {"mvc_corners", bind.harmonic.mvcCorners},
                          {"factor_nonzeros", bind.harmonic.factorNonzeros},
                          {"cage_s", bind.cageSeconds},
                          {"solve_s", bind.harmonicSeconds}};
  report["options"] = {{"harmonic", calibrate::harmonicMethodName(req.options.harmonic.method)},
                       {"resolution", req.options.harmonic.resolution},
                       {"match_offset", req.options.matchOffset},
                       {"rescale", req.options.rescale == calibrate::Rescale::PerAxis   ? "per-axis"
                                   : req.options.rescale == calibrate::Rescale::Uniform ? "uniform"
                                                                                        : "none"}};
  report["generic_cage"] = cageJson(binding.cage);
  report["input_cage"] = cageJson(fit.inputCage);
  report["method"] = req.options.method == calibrate::FitMethod::Refined ? "refined" : "paper";
  if (baked)
    report["texture"] = baked->report;
  else
    report["texture"] = {
        {"source", "the generic's texture"},
        {"why", !req.textureTransfer ? "--no-texture-transfer" : "the input carries no colour"}};
  if (req.options.method == calibrate::FitMethod::Refined) {
    nlohmann::json its = nlohmann::json::array();
    for (const calibrate::RefineIteration& it : fit.refineIterations)
      its.push_back({{"pairs", it.pairs},
                     {"mean_distance", it.meanDistance},
                     {"cage_motion", it.cageMotion}});
    report["refine"] = {{"iterations", its},
                        {"weights_per_vertex", req.options.refineWeightsPerVertex},
                        {"truncated_mass_max", fit.truncatedMass},
                        {"rigid_parts", fit.rigidParts}};
    nlohmann::json stages = nlohmann::json::object();
    for (const auto& [name, seconds] : fit.refineStages) stages[name] = seconds;
    report["refine"]["stage_seconds"] = stages;
    report["refine"]["untangle"] = {{"inverted_before", fit.untangle.before},
                                    {"moves", fit.untangle.moves},
                                    {"inverted_after", fit.untangle.remaining}};
    const auto tightenJson = [](const calibrate::TightenResult& r) {
      return nlohmann::json{{"rounds", r.rounds},
                            {"untangle_moves", r.untangleMoves},
                            {"repair_vertices_pulled", r.repairPulled}};
    };
    report["refine"]["tighten"] = tightenJson(fit.tighten);
    report["refine"]["sample_tighten"] = tightenJson(fit.sampleTighten);
    if (req.options.repairFolds)
      report["refine"]["fold_repair"] = {
          {"new_inversions_before", fit.foldRepair.newInversions},
          {"rounds", fit.foldRepair.rounds},
          {"vertices_pulled", fit.foldRepair.verticesPulled},
          {"new_inversions_after", fit.foldRepair.remaining},
          {"untangle_rounds", fit.foldRepair.untangleRounds},
          {"inverted_after", fit.foldRepair.inverted},
          {"toward", fit.repairedTowardCage ? "refined cage" : "paper"}};
    if (req.options.slideToLandmarks) {
      const std::vector<double>& share = fit.slide.share;
      report["refine"]["landmark_slide"] = {
          {"attempts", fit.slide.attempts},
          {"untangle_rounds", fit.slide.untangleRounds},
          {"min_share", share.empty() ? 1.0 : *std::min_element(share.begin(), share.end())},
          {"max_landmark_error_before", fit.slide.maxErrorBefore},
          {"max_landmark_error_after", fit.slide.maxErrorAfter},
          {"parts_placed", fit.partsPlaced},
          {"seconds", fit.slide.seconds},
          {"tighten_rounds", fit.slideTighten.rounds},
          {"tighten_untangle_moves", fit.slideTighten.untangleMoves},
          {"tighten_repair_vertices_pulled", fit.slideTighten.repairPulled}};
    }
  }
  report["rescale_factor"] = {fit.rescaleFactor.x(), fit.rescaleFactor.y(), fit.rescaleFactor.z()};
  report["fapu"] = {{"IRISD0", fapu.IRISD0}, {"ES0", fapu.ES0}, {"ENS0", fapu.ENS0},
                    {"MNS0", fapu.MNS0},     {"MW0", fapu.MW0}, {"notes", fapuNotes}};
  timings["fit_total"] = th::secondsSince(total);
  checkpoint();
  if (req.measure) {
    t = Clock::now();
    const double h = calibrate::headHeight(input.V, inputLandmarks);
    // Input→fit once, split by where its closest fitted points lie (issue 7: how much of it is
    // input geometry the generic has no counterpart for); its whole is the usual b_to_a.
    const auto measureFit = [&](const th::Mesh& fittedMesh, const char* key) {
      const calibrate::ClosestPointSplit split =
          calibrate::oneSidedDistanceSplit(input, fittedMesh);
      calibrate::HausdorffDistance d;
      d.ab = calibrate::oneSidedDistance(fittedMesh, input);
      d.ba = split.all;
      d.hausdorff = std::max(d.ab.max, d.ba.max);
      report[key] = measureJson(d, h, "input head height, top of head to 2.1");
      report[key]["b_to_a_split"] = splitJson(split, h);
      report[key]["b_to_a_split"]["note"] =
          "input samples by their closest fitted point: beyond_border = on the fitted face's open "
          "border (neck cut, mouth and eye openings), input past where the generic ends; behind = "
          "on the fitted skin's inner side (mouth interiors, backs of eyeballs, inner shells, and "
          "skin the fit lies just outside of); in_front = the rest";
    };
    measureFit(check.mesh, "quality");
    report["quality"]["note"] = "a_to_b = fitted → input, b_to_a = input → fitted";
    if (req.compare && fit.paperV.rows() == fitted.V.rows()) {
      th::Mesh paper = fitted;
      paper.V = fit.paperV;
      measureFit(paper, "quality_paper");
      report["quality_paper"]["inverted_triangles"] = invertedTriangles(generic.mesh, paper.V);
    }
    report["quality"]["inverted_triangles"] = invertedTriangles(generic.mesh, fitted.V);
    const auto worstLandmark = [&](const th::MatX3d& V) {
      double worst = 0;
      for (const calibrate::Landmark& l : inputLandmarks.points) {
        const calibrate::Landmark* g = generic.landmarks.find(l.name);
        if (g && g->vertex >= 0)
          worst = std::max(worst, (V.row(g->vertex).transpose() - l.position).norm());
      }
      return 100 * worst / h;
    };
    report["quality"]["landmark_max_percent_of_height"] = worstLandmark(fitted.V);
    if (report.contains("quality_paper"))
      report["quality_paper"]["landmark_max_percent_of_height"] = worstLandmark(fit.paperV);
    timings["measure"] = th::secondsSince(t);
    checkpoint();
  }
  th::writeJsonFile(staged.path() / "report.json", report);
  staged.commit();
  return report;
}

}  // namespace app
