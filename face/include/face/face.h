#pragma once
// A *face*: a folder with a JSON manifest `face.json` that names its parts, paths relative to
// the manifest:
//   {
//     "format": "talkinghead-face", "version": 1,
//     "name": "generic",                 (optional)
//     "mesh": "head.obj",                neutral mesh (OBJ, vertex order = FDP indices)
//     "fdp": "head.fdp",                 Xface xfdp
//     "landmarks": "head.landmarks.json" the 56 cage feature points
//     "texture": "skin.png",             (optional)
//     "proposal": "proposal.json",       (optional) where `landmarks` proposes points from
//                                        (calibrate/landmark_proposal.h carriedFrom): some of
//                                        the 56 as positions on this mesh's skin
//     "parts": [...], "regions": [...]   (optional) what each vertex is: face_parts.h
//   }
// `--model` accepts the folder or the manifest path itself.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "calibrate/landmark_proposal.h"
#include "calibrate/landmarks.h"
#include "common/mesh.h"
#include "face/face_parts.h"
#include "faps/face_rig.h"
#include "faps/fapu.h"
#include "faps/fdp.h"

namespace face {

struct FaceManifest {
  std::filesystem::path manifestPath;
  std::string name;
  std::filesystem::path mesh, fdp, landmarks;  // resolved (absolute or relative to cwd)
  std::optional<std::filesystem::path> texture, proposal;
  FaceParts parts;  // empty: every vertex is outer skin
};

struct Face {
  FaceManifest manifest;
  th::Mesh mesh;
  faps::Fdp fdp;
  calibrate::Landmarks landmarks;
  faps::FeaturePoints points;  // FDP control vertices, then landmarks, then estimates (9.15)
  faps::Fapu fapu;
  faps::FapuReport fapuReport;
  // The manifest's `proposal`, one slot per canonical landmark (empty: no file).
  std::vector<std::optional<Eigen::Vector3d>> proposal;
};

FaceManifest readFaceManifest(const std::filesystem::path& folderOrManifest);
// The manifest from its text (`manifestPath` names it in errors and resolves its parts);
// th::InputError naming the file and field. A manifest is a few hundred bytes: at most
// kMaxManifestBytes are read.
FaceManifest parseFaceManifest(const std::string& text, const std::filesystem::path& manifestPath);
constexpr std::uintmax_t kMaxManifestBytes = std::uintmax_t{1} << 20;

// The project's own generic face (content/, generated at build time): $TALKINGHEAD_DEFAULT_FACE
// when set, else the build tree's content/default-face. Commands use it when no face is given.
std::filesystem::path defaultFacePath();
// `given` when not empty, else defaultFacePath(); th::InputError naming `option` when that
// folder does not exist either.
std::filesystem::path faceOrDefault(const std::string& given, const std::string& option);
// Writes folder/face.json (atomically) with paths relative to `folder`, and its parts; `extra`
// adds fields beyond the format's (e.g. the default face's "units"), which readers ignore.
void writeFaceManifest(const std::filesystem::path& folder, const FaceManifest& manifest,
                       const nlohmann::json& extra = nlohmann::json::object());

// Loads and validates every file and the parts against the mesh; throws th::InputError naming
// the file and field.
Face loadFace(const std::filesystem::path& folderOrManifest);

// The automatic-landmark options for proposing points with this face as the generic: its
// `proposal` positions as ProposalOptions::carriedFrom.
calibrate::ProposalOptions proposalOptions(const Face& face,
                                           calibrate::ProposalOptions options = {});

// Builds the CPU reference rig for a loaded face.
faps::FaceRig buildRig(const Face& face, const faps::RigOptions& options = {});

}  // namespace face
