#pragma once
// `talkinghead fit` as a function (also used by tests): fits a generic face to an input head
// (calibrate/fit.h) and writes a face folder:
//   face.json, mesh.obj (the generic's faces, vertex order and UVs, fitted positions),
//   face.fdp (the generic's items unchanged, the <fapu> header measured on the fitted face),
//   landmarks.json (the generic's landmark vertices at their fitted positions),
//   generic_cage.obj, input_cage.obj, texture (copied when the generic has one) and
//   report.json (per-stage timings, cage statistics, fit quality from calibrate/measure.h).
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "calibrate/fit.h"
#include "face/face.h"
#include "face/fit_report.h"
#include "face/fitted_face_folder.h"
#include "face/stray_geometry.h"

namespace face {

struct FitRequest {
  std::filesystem::path generic;                      // face folder or face.json
  std::filesystem::path input;                        // head OBJ
  std::filesystem::path landmarks;                    // the head's landmarks JSON
  std::filesystem::path out;                          // output folder (created)
  std::optional<std::filesystem::path> cageTopology;  // seed's cage_topology.json; default: derived
  std::filesystem::path cacheDir;                     // empty: no cache
  calibrate::FitOptions options;
  bool measure = true;    // fit quality in the report
  bool compare = false;   // refined: also measure the paper's result (report "quality_paper")
  bool progress = false;  // progress bar on stderr during the harmonic solve
  // Called between the stages (load, bind, fit, write, measure); it may throw to stop the fit
  // (the CLI's SIGINT/SIGTERM check), and the staging folder is then removed on unwinding.
  std::function<void()> checkpoint;
  // The input's colour (its texture or vertex colours) baked into the fitted face's texture;
  // off: the generic's texture, as before.
  bool textureTransfer = true;
  int textureSize = 2048;  // the baked texture's side, texels
  // `fit --landmarks auto`: the proposal the landmarks came from (face/auto_landmarks.h):
  // `file` is written into the folder as proposed_landmarks.json, `summary` into report.json
  // as "landmarks_proposal".
  struct Proposal {
    nlohmann::json file, summary;
  };
  std::optional<Proposal> landmarkProposal;
};

// The generic's cage topology (read from `cageTopology` or derived) and its binding (cage +
// harmonic coordinates, from the cache in cacheDir when valid; a fresh H is rounded to float32
// as the cache stores it, so every fit is the same bits whatever the cache holds; a cache that
// cannot be written is a warning on stderr). th::InputError on bad input.
struct BoundGeneric {
  calibrate::CageTopology topology;
  calibrate::GenericBinding binding;
  calibrate::BindReport report;
  std::filesystem::path cacheFile;  // empty: no cache
  double topologySeconds = 0;
};
BoundGeneric bindGenericFace(const Face& generic,
                             const std::optional<std::filesystem::path>& cageTopology,
                             const std::filesystem::path& cacheDir,
                             const calibrate::FitOptions& options, bool showProgress);

// The refined fit's last stage where the generic declares parts: the fitted face's own rig
// (its FAPU measured on it, as the written folder has it) poses it in seatingPoses()
// (animation_containment.h), and calibrate::seatForPoses keeps every inner part clear of the
// skin in all of them; fit.V (and fit.deformed) updated, fit.poseSeats its record. Used by
// `fit` and `edit`, so both write the same face. Nothing for the paper method, seatParts or
// seatForAnimation off (the default; `fit --seat-animation`) or a generic without parts. inputName
// names the head in FAPU errors.
void seatPartsForAnimation(calibrate::FitResult& fit, const Face& generic,
                           const calibrate::Landmarks& inputLandmarks,
                           const calibrate::FitOptions& options, const std::string& inputName);

// Returns the report (also written to out/report.json). Throws th::InputError on bad input.
// The folder is written transactionally (th::StagedFolder): `out` must be absent, empty or a
// face folder (face.json), its writability is checked before any work, and it is replaced only
// by a complete new folder. A binding cache that cannot be written is a warning.
FitReport fitFace(const FitRequest& request);

// Default cache folder: $XDG_CACHE_HOME/talkinghead or ~/.cache/talkinghead (empty if neither).
std::filesystem::path defaultCacheDir();

}  // namespace face
