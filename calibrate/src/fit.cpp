#include "calibrate/fit.h"

#include <algorithm>

#include "calibrate/refined_fit.h"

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
                           const ProgressFn& progress, const std::string& genericName) {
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
      buildCage(generic, landmarks, topology, CageTarget::EncloseModel, options.cage, genericName);
  r.cageSeconds = th::secondsSince(t0);
  t0 = Clock::now();
  b.H = harmonicCoordinates(b.cage.V, b.cage.F, generic.V, options.harmonic, &r.harmonic, progress,
                            genericName);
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
                     const FitOptions& options, const std::string& inputName,
                     const std::vector<bool>& cavity, const std::vector<bool>& cap) {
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
  if (options.method == FitMethod::Refined)
    runRefinedFit(binding, generic, genericLandmarks, input, inputLandmarks, options, out, cavity,
                  cap);
  return out;
}

}  // namespace calibrate
