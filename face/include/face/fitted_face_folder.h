#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>

#include "calibrate/cage.h"
#include "common/mesh.h"
#include "face/face.h"

namespace face {

// The one writer of a fitted face folder (everything but report.json): mesh.obj with
// `fittedV` (#generic V × 3) on the generic's topology and UVs, face.fdp with the FAPU measured
// on it, landmarks.json, generic_cage.obj, input_cage.obj, the texture and face.json; `input`
// names the head (folder name, headers). Used by `fit` and `edit`, so both write the same
// bytes for the same positions. Returns the folder read back (it must load as a face).
struct FittedFaceFolder {
  Face face;
  faps::Fapu fapu;
  nlohmann::json fapuNotes;
};
FittedFaceFolder writeFittedFaceFolder(const std::filesystem::path& out, const Face& generic,
                                       const th::MatX3d& fittedV,
                                       const calibrate::Cage& genericCage,
                                       const calibrate::Cage& inputCage,
                                       const std::filesystem::path& input);

}  // namespace face
