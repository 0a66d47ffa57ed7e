#include "face/fitted_face_folder.h"

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/obj_io.h"
#include "faps/face_fapu.h"
#include "faps/face_rig.h"

namespace face {
namespace fs = std::filesystem;
namespace {

void writeCage(const fs::path& path, const calibrate::Cage& c, const std::string& header) {
  th::Mesh m;
  m.V = c.V;
  m.F = c.F;
  th::writeObj(path, m, nullptr, header);
}

}  // namespace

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
  faps::FeaturePoints marked;
  for (calibrate::Landmark& l : landmarks.points) {
    if (l.vertex >= 0)
      l.position = fitted.V.row(l.vertex).transpose();
    else
      l.position = fittedV.row(0).transpose();  // unreachable for loadFace'd generics with vertices
    marked[l.name] = l.position;
  }
  const faps::FaceFapu measured =
      faps::measureFaceFapu(fitted.V, generic.fdp, std::move(marked), input.string());
  const faps::Fapu& fapu = measured.fapu;
  nlohmann::json fapuNotes = nlohmann::json::array();
  for (const std::string& n : measured.report.notes) fapuNotes.push_back(n);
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
  m.parts = generic.manifest.parts;  // vertex order is kept, so every part and region still holds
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

}  // namespace face
