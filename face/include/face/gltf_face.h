#pragma once
// A GLB/.gltf written by `talkinghead export` read back as a face (`--model face.glb`), so FAP
// streams play on an exported head: the face's mesh in its own vertex order (from each
// primitive's _TH_VERTEX), its UVs, and the FDP and landmarks the exporter embeds in
// scenes[0].extras.mpeg4 (fdpXml, landmarks; app/gltf_export.h). The texture is not read back.
// Only float32 POSITION is accepted (a --quantize export is refused with a clear error).
#include <filesystem>
#include <string>

#include "face/face.h"

namespace face {

// True for a path ending in .glb or .gltf (case-insensitive).
bool isGltfFacePath(const std::filesystem::path& path);
// Throws th::InputError naming the file and the glTF field.
Face loadGltfFace(const std::filesystem::path& path);
// The same from GLB bytes in memory; `name` is used in errors and as the manifest path.
Face parseGltfFace(const std::string& bytes, const std::string& name);

}  // namespace face
