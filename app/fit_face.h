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
#include "common/image_file.h"
#include "face_folder.h"

namespace app {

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

// The one writer of a fitted face folder (everything but report.json): mesh.obj with
// `fittedV` (#generic V × 3) on the generic's topology and UVs, face.fdp with the FAPU measured
// on it, landmarks.json, generic_cage.obj, input_cage.obj, the texture and face.json; `input`
// names the head (folder name, headers). Used by `fit` and `edit`, so both write the same
// bytes for the same positions. `texture` (optional): written as texture.png instead of a copy
// of the generic's (the input's own colour, texture_transfer.h). Returns the folder read back
// (it must load as a face).
struct FittedFaceFolder {
  Face face;
  faps::Fapu fapu;
  nlohmann::json fapuNotes;
};
FittedFaceFolder writeFittedFaceFolder(const std::filesystem::path& out, const Face& generic,
                                       const th::MatX3d& fittedV,
                                       const calibrate::Cage& genericCage,
                                       const calibrate::Cage& inputCage,
                                       const std::filesystem::path& input,
                                       const th::Rgba8Image* texture = nullptr);

// Geometry of an input head that fitFace leaves out (issue 22): vertices no triangle uses, and
// connected components none of whose vertices lies within half the landmarks' bounding-box
// diagonal of that box (and that hold under half the triangles): their triangles are removed
// and the unused vertices moved onto a surface vertex, so every vertex index stays valid.
// th::InputError when a landmark sits on such a vertex.
struct StrayGeometry {
  int unreferencedVertices = 0;  // after the far components' triangles are removed
  int farComponents = 0, farTriangles = 0;
};
StrayGeometry ignoreStrayGeometry(th::Mesh& mesh, const calibrate::Landmarks& landmarks,
                                  const std::string& landmarksFile);

// Returns the report (also written to out/report.json). Throws th::InputError on bad input.
// The folder is written transactionally (th::StagedFolder): `out` must be absent, empty or a
// face folder (face.json), its writability is checked before any work, and it is replaced only
// by a complete new folder. A binding cache that cannot be written is a warning.
nlohmann::json fitFace(const FitRequest& request);

// Default cache folder: $XDG_CACHE_HOME/talkinghead or ~/.cache/talkinghead (empty if neither).
std::filesystem::path defaultCacheDir();

}  // namespace app
