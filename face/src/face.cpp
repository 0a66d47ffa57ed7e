#include "face/face.h"

#include "face/gltf_face.h"

#include <cstdlib>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/obj_io.h"
#include "faps/face_fapu.h"

namespace face {
namespace fs = std::filesystem;
using th::InputError;

FaceManifest readFaceManifest(const fs::path& folderOrManifest) {
  fs::path manifestPath = folderOrManifest;
  std::error_code ec;
  if (fs::is_directory(folderOrManifest, ec)) manifestPath = folderOrManifest / "face.json";
  if (!fs::exists(manifestPath, ec))
    throw InputError(manifestPath.string(), 0,
                     "face manifest not found (a face is a folder with face.json)");
  return parseFaceManifest(th::readWholeFile(manifestPath, kMaxManifestBytes), manifestPath);
}

FaceManifest parseFaceManifest(const std::string& text, const fs::path& manifestPath) {
  std::error_code ec;
  const std::string file = manifestPath.string();
  const nlohmann::json doc = th::parseJson(text, file);
  if (!doc.is_object()) throw InputError(file, 0, "expected a JSON object");
  if (doc.contains("format") && doc["format"] != "talkinghead-face")
    throw InputError(file, 0, "not a talkinghead face manifest", "format");
  if (doc.contains("version")) {
    long long v = th::requireInteger(doc["version"], file, "version");
    if (v != 1)
      throw InputError(file, 0, "unsupported manifest version " + std::to_string(v), "version");
  }
  FaceManifest m;
  m.manifestPath = manifestPath;
  const fs::path base = manifestPath.parent_path();
  auto pathField = [&](const char* key) {
    fs::path p = th::requireString(th::requireField(doc, key, file, ""), file, key);
    return p.is_absolute() ? p : base / p;
  };
  m.mesh = pathField("mesh");
  m.fdp = pathField("fdp");
  m.landmarks = pathField("landmarks");
  if (doc.contains("texture") && !doc["texture"].is_null()) m.texture = pathField("texture");
  if (doc.contains("proposal") && !doc["proposal"].is_null()) m.proposal = pathField("proposal");
  m.name = doc.contains("name") ? th::requireString(doc["name"], file, "name")
                                : manifestPath.parent_path().filename().string();
  m.parts = parseFaceParts(doc, file);
  for (const auto& [key, p] :
       {std::pair{"mesh", m.mesh}, std::pair{"fdp", m.fdp}, std::pair{"landmarks", m.landmarks}})
    if (!fs::exists(p, ec)) throw InputError(file, 0, "file not found: " + p.string(), key);
  if (m.texture && !fs::exists(*m.texture, ec))
    throw InputError(file, 0, "file not found: " + m.texture->string(), "texture");
  if (m.proposal && !fs::exists(*m.proposal, ec))
    throw InputError(file, 0, "file not found: " + m.proposal->string(), "proposal");
  return m;
}

fs::path defaultFacePath() {
  if (const char* env = std::getenv("TALKINGHEAD_DEFAULT_FACE"); env && *env) return env;
#ifdef TH_BUILTIN_FACE_DIR
  return TH_BUILTIN_FACE_DIR;
#else
  return {};
#endif
}

fs::path faceOrDefault(const std::string& given, const std::string& option) {
  if (!given.empty()) return given;
  const fs::path p = defaultFacePath();
  std::error_code ec;
  if (p.empty() || !fs::exists(p / "face.json", ec))
    throw InputError(option, 0,
                     "no face given and the built-in default face is missing (" + p.string() +
                         "; build the th_default_face target or set TALKINGHEAD_DEFAULT_FACE)");
  return p;
}

void writeFaceManifest(const fs::path& folder, const FaceManifest& m, const nlohmann::json& extra) {
  auto rel = [&](const fs::path& p) { return fs::relative(p, folder).generic_string(); };
  nlohmann::json doc = extra.is_object() ? extra : nlohmann::json::object();
  doc["format"] = "talkinghead-face";
  doc["version"] = 1;
  doc["name"] = m.name;
  doc["mesh"] = rel(m.mesh);
  doc["fdp"] = rel(m.fdp);
  doc["landmarks"] = rel(m.landmarks);
  if (m.texture) doc["texture"] = rel(*m.texture);
  if (m.proposal) doc["proposal"] = rel(*m.proposal);
  writeFaceParts(doc, m.parts);
  th::writeJsonFile(folder / "face.json", doc);
}

Face loadFace(const fs::path& folderOrManifest) {
  Face face;
  if (isGltfFacePath(folderOrManifest)) {
    face = loadGltfFace(folderOrManifest);  // a GLB written by `talkinghead export`
  } else {
    face.manifest = readFaceManifest(folderOrManifest);
    face.mesh = th::readObj(face.manifest.mesh);
    face.fdp = faps::readFdp(face.manifest.fdp, face.mesh.vertexCount());
    face.landmarks = calibrate::readLandmarks(face.manifest.landmarks, face.mesh);
    checkFaceParts(face.manifest.parts, face.mesh.vertexCount(),
                   face.manifest.manifestPath.string());
    if (face.manifest.proposal) {
      // Checked as marks are (on the surface, left/right order); errors name the file.
      for (const std::optional<calibrate::Landmark>& l :
           calibrate::readPartialLandmarks(*face.manifest.proposal, face.mesh))
        face.proposal.push_back(l ? std::optional(l->position) : std::nullopt);
    }
  }
  faps::FeaturePoints marked;
  for (const calibrate::Landmark& l : face.landmarks.points) marked[l.name] = l.position;
  faps::FaceFapu measured = faps::measureFaceFapu(face.mesh.V, face.fdp, std::move(marked),
                                                  face.manifest.manifestPath.string());
  face.points = std::move(measured.points);
  face.fapu = measured.fapu;
  face.fapuReport = std::move(measured.report);
  return face;
}

calibrate::ProposalOptions proposalOptions(const Face& face, calibrate::ProposalOptions options) {
  options.carriedFrom = face.proposal;
  return options;
}

faps::FaceRig buildRig(const Face& face, const faps::RigOptions& options) {
  return faps::buildFaceRig(face.mesh.V, face.mesh.F, face.fdp, face.points, face.fapu,
                            face.manifest.fdp.string(), options);
}

}  // namespace face
