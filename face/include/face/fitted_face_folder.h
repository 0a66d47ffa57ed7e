#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>

#include "calibrate/cage.h"
#include "common/image_file.h"
#include "common/mesh.h"
#include "face/face.h"

namespace face {

// The one writer of a fitted face folder (everything but report.json): mesh.obj with
// `fittedV` (#generic V × 3) on the generic's topology and UVs, face.fdp with the FAPU measured
// on it, landmarks.json, generic_cage.obj, input_cage.obj, the texture and face.json; `input`
// names the head (folder name, headers). Used by `fit` and `edit`, so both write the same
// bytes for the same positions. `texture` (optional): written as texture.png instead of a copy
// of the generic's (the input's own colour, app/texture_transfer.h). Returns the folder read
// back (it must load as a face).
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

}  // namespace face
