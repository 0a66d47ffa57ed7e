#include "calibrate/fit.h"

#include <algorithm>
#include <chrono>

#include "common/error.h"
#include "common/stopwatch.h"

namespace calibrate {
namespace {
using th::Clock;
}  // namespace

double headHeight(const th::MatX3d& V, const Landmarks& landmarks) {
  const Landmark* chin = landmarks.find("2.1");
  return th::boundingBox(V).max.y() - (chin ? chin->position.y() : th::boundingBox(V).min.y());
}

GenericBinding bindGeneric(const th::Mesh& generic, const Landmarks& landmarks,
                           const CageTopology& topology, const FitOptions& options,
                           const std::filesystem::path& cacheFile, BindReport* report,
                           const ProgressFn& progress) {
  BindReport local;
  BindReport& r = report ? *report : local;
  const std::uint64_t key =
      bindingKey(generic, landmarks, topology, options.cage, options.harmonic);
  if (!cacheFile.empty()) {
    std::string why;
    if (auto cached = readBindingCache(cacheFile, key, &why)) {
      if (cached->H.rows() == generic.V.rows()) {
        r.fromCache = true;
        r.cacheNote = "loaded " + cacheFile.string();
        return std::move(*cached);
      }
      why = "cache rows do not match the generic's vertex count";
    }
    r.cacheNote = "rebuilt (" + why + ")";
  } else {
    r.cacheNote = "no cache";
  }
  GenericBinding b;
  auto t0 = Clock::now();
  b.cage =
      buildCage(generic, landmarks, topology, CageTarget::EncloseModel, options.cage, "generic");
  r.cageSeconds = th::secondsSince(t0);
  t0 = Clock::now();
  b.H = harmonicCoordinates(b.cage.V, b.cage.F, generic.V, options.harmonic, &r.harmonic, progress);
  r.harmonicSeconds = th::secondsSince(t0);
  if (!cacheFile.empty()) {
    // The cache is an optimisation: a read-only folder, a file in its place or a full disk
    // costs the next fit its time, not this fit its result.
    try {
      writeBindingCache(cacheFile, key, b);
    } catch (const std::exception& e) {
      r.cacheWarning = std::string("binding cache not saved: ") + e.what();
      r.cacheNote += "; not saved";
    }
  }
  return b;
}

FitResult fitGeneric(const GenericBinding& binding, const th::Mesh& generic,
                     const Landmarks& genericLandmarks, const th::Mesh& input,
                     const Landmarks& inputLandmarks, const CageTopology& topology,
                     const FitOptions& options, const std::string& inputName) {
  FitResult out;
  auto t0 = Clock::now();
  CageOptions co = options.cage;
  if (options.matchOffset)
    co.surfaceOffset = binding.cage.offset * headHeight(input.V, inputLandmarks) /
                       headHeight(generic.V, genericLandmarks);
  out.inputCage = buildCage(input, inputLandmarks, topology, CageTarget::OnSurface, co, inputName);
  out.cageSeconds = th::secondsSince(t0);
  if (out.inputCage.V.rows() != binding.H.cols())
    throw th::InputError(inputName, 0,
                         "the input cage has " + std::to_string(out.inputCage.V.rows()) +
                             " vertices but the binding expects " +
                             std::to_string(binding.H.cols()));
  t0 = Clock::now();
  out.deformed = binding.H * out.inputCage.V;  // p' = H·C'
  out.V = out.deformed;
  if (options.rescale != Rescale::None) {
    const th::Aabb from = th::boundingBox(out.deformed), to = th::boundingBox(input.V);
    Eigen::Vector3d s = to.extent().cwiseQuotient(from.extent());
    if (options.rescale == Rescale::Uniform) s.setConstant(s.mean());
    if (!s.allFinite() || (s.array() <= 0).any())
      throw th::InputError(inputName, 0, "degenerate bounding box in the rescale");
    out.rescaleFactor = s;
    for (Eigen::Index i = 0; i < out.V.rows(); ++i)
      out.V.row(i) =
          ((out.deformed.row(i).transpose() - from.center()).cwiseProduct(s) + to.center())
              .transpose();
  }
  out.deformSeconds = th::secondsSince(t0);
  if (options.method == FitMethod::Refined) {
    t0 = Clock::now();
    out.paperV = out.V;
    const SparseWeights Hs =
        truncateWeights(binding.H, options.refineWeightsPerVertex, 0.0, &out.truncatedMass);
    // The skin hugs the input; separate parts (eyeballs, teeth, tongue) follow the cage.
    int components = 0;
    const std::vector<int> label =
        th::connectedComponents(generic.vertexCount(), generic.F, &components);
    std::vector<bool> skin(label.size());
    for (size_t i = 0; i < label.size(); ++i) skin[i] = label[i] == 0;
    std::vector<LandmarkConstraint> held;
    for (const Landmark& g : genericLandmarks.points) {
      const Landmark* target = inputLandmarks.find(g.name);
      if (g.vertex >= 0 && target) held.push_back({g.vertex, target->position});
    }
    const TriangleBvh bvh(input.V, input.F);
    const th::MatX3d inputNormals = th::vertexNormals(input.V, input.F);
    RefineResult refined = refineCage(out.deformed, Hs, out.inputCage.V, out.inputCage.F, generic.F,
                                      skin, bvh, inputNormals, held, options.refine);
    Clock::time_point lap = t0;
    const auto stage = [&](const char* name) {
      const Clock::time_point now = Clock::now();
      out.refineStages.emplace_back(name, std::chrono::duration<double>(now - lap).count());
      lap = now;
    };
    stage("cage");
    out.refineIterations = refined.iterations;
    out.inputCage.V = refined.cage;
    out.V = refined.V;
    out.rigidParts = followCageRigidly(out.V, generic.V, label);
    const th::MatX3d cageV = out.V;
    // Landmarks on parts (the pupils on eyeballs) moved their part through the cage; the
    // projection moves skin only.
    std::vector<LandmarkConstraint> heldSkin;
    for (const LandmarkConstraint& l : held)
      if (skin[static_cast<size_t>(l.vertex)]) heldSkin.push_back(l);
    if (options.projectToSurface)
      out.V = projectToSurface(out.V, generic.F, skin, bvh, inputNormals, heldSkin, options.project,
                               &generic.V);
    stage("project");
    if (options.untangleFolds)
      out.untangle = untangleFolds(out.V, generic.V, out.deformed, generic.F, skin);
    if (options.repairFolds) {
      const std::vector<bool>& movable = skin;
      // Two candidates, both folding nothing the paper's fit does not:
      //  A. toward the refined cage's face (nearer the input and the landmarks than the
      //     paper's), with the feature points held or not; it may itself fold a few triangles
      //     that untangling leaves, which then go toward the paper's fit, first with the
      //     feature points held, else without;
      //  B. toward the paper's fit.
      // The one with fewer inversions wins, then the one nearer the landmarks.
      const auto landmarkMax = [&](const th::MatX3d& X) {
        double worst = 0;
        for (const LandmarkConstraint& l : held)
          worst = std::max(worst, (X.row(l.vertex).transpose() - l.target).norm());
        return worst;
      };
      const auto towardPaper = [&](const th::MatX3d& X, const std::vector<bool>& mask) {
        return repairFolds(X, out.deformed, generic.V, generic.F, mask);
      };
      const th::MatX3d projected = out.V;
      out.foldRepair = towardPaper(projected, movable);
      out.V = out.foldRepair.V;
      if (options.repairTowardCage) {
        std::vector<bool> aroundLandmarks = movable;
        for (const LandmarkConstraint& l : heldSkin)
          aroundLandmarks[static_cast<size_t>(l.vertex)] = false;
        const std::initializer_list<const std::vector<bool>*> masks = {&aroundLandmarks, &movable};
        for (const std::vector<bool>* first : masks) {
          FoldRepairResult a = repairFolds(projected, cageV, generic.V, generic.F, *first);
          for (const std::vector<bool>* mask : masks) {
            if (a.inverted == 0) break;
            FoldRepairResult next = towardPaper(a.V, *mask);
            if (next.inverted >= a.inverted && mask == &aroundLandmarks) continue;
            next.newInversions = a.newInversions;
            next.verticesPulled += a.verticesPulled;
            next.rounds += a.rounds;
            next.untangleRounds += a.untangleRounds;
            a = std::move(next);
          }
          if (a.inverted < out.foldRepair.inverted ||
              (a.inverted == out.foldRepair.inverted && landmarkMax(a.V) < landmarkMax(out.V))) {
            out.foldRepair = std::move(a);
            out.V = out.foldRepair.V;
            out.repairedTowardCage = true;
          }
        }
      }
      out.foldRepair.V.resize(0, 3);
    }
    stage("repair");
    // Tightening rounds on the skin (surface_tightening.h); rounds = 0: none.
    const auto tighten = [&](const TightenOptions& o, TightenResult* result, const char* name) {
      if (o.rounds > 0)
        out.V = tightenToSurface(out.V, generic.F, generic.V, skin, bvh, inputNormals, heldSkin, o,
                                 result);
      stage(name);
    };
    tighten(options.tighten, &out.tighten, "tighten");
    if (options.slideToLandmarks) {
      out.slide = slideToLandmarks(out.V, generic.F, generic.V, skin, heldSkin, bvh, options.slide);
      out.V = out.slide.V;
      out.slide.V.resize(0, 3);
      stage("slide");
      // The slide leaves the skin where its faded re-projection could put it: tighten it
      // again, the feature points now held firmly on their landmarks.
      tighten(options.slideTighten, &out.slideTighten, "slide_tighten");
    }
    tighten(options.sampleTighten, &out.sampleTighten, "sample_tighten");
    if (options.slideToLandmarks) out.partsPlaced = placePartsOnLandmarks(out.V, label, held);
    out.deformed = out.V;
    out.rescaleFactor = Eigen::Vector3d::Ones();
    out.refineSeconds = th::secondsSince(t0);
  }
  return out;
}

}  // namespace calibrate
