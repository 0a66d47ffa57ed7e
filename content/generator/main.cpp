// th_make_default_face OUT_DIR: generates the project's own generic MPEG-4 face into OUT_DIR
// (face.json, generic_head.obj with UVs, skin.png, generic_head.fdp, generic_head.landmarks.json,
// feature_points.json). Deterministic: same build, same bytes. See content/README.md.
#include <chrono>
#include <filesystem>
#include <iostream>

#include "build_surfaces.h"
#include "calibrate/landmarks.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/obj_io.h"
#include "face/face.h"
#include "faps/fdp.h"
#include "faps/zone_builder.h"
#include "feature_points.h"
#include "head_sculpt.h"
#include "mesher.h"
#include "uv_texture.h"

namespace fs = std::filesystem;

namespace {

// A tiny closed tetrahedron whose top vertex is FP 7.1 (the top of the spine lies inside the
// neck, so no skin vertex can carry it).
th::Mesh spineMarker(const Eigen::Vector3d& apex) {
  th::Mesh m;
  const double s = 0.15;
  m.V.resize(4, 3);
  m.V.row(0) = apex.transpose();
  m.V.row(1) = (apex + Eigen::Vector3d(-s, -1.5 * s, s)).transpose();
  m.V.row(2) = (apex + Eigen::Vector3d(s, -1.5 * s, s)).transpose();
  m.V.row(3) = (apex + Eigen::Vector3d(0, -1.5 * s, -s)).transpose();
  m.F.resize(4, 3);
  m.F << 0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2;
  return m;
}

// What each skin vertex is (face_parts.h): the sculpt's own carve regions, and the flat
// bottom of the neck cut (below the rim's rounding, facing down by the sculpt's gradient).
std::vector<face::SkinRegion> skinRegions(const th::Mesh& skin) {
  std::vector<face::SkinRegion> regions = {{"neck_cap", face::VertexKind::Cap, {}},
                                           {"mouth", face::VertexKind::Cavity, {}},
                                           {"nostrils", face::VertexKind::Cavity, {}},
                                           {"eye_sockets", face::VertexKind::Cavity, {}}};
  const double neckBottom = content::headShape().neckBottomY;
  for (int v = 0; v < skin.vertexCount(); ++v) {
    const Eigen::Vector3d p = skin.V.row(v).transpose();
    int region = -1;
    switch (content::skinRegion(p)) {
      case content::SkinRegion::MouthInterior:
        region = 1;
        break;
      case content::SkinRegion::NostrilInterior:
        region = 2;
        break;
      case content::SkinRegion::SocketInterior:
        region = 3;
        break;
      case content::SkinRegion::Skin:
        if (p.y() < neckBottom + 1.0) {
          const double h = 0.01;
          const double dy = content::skinSdf(p + Eigen::Vector3d(0, h, 0)) -
                            content::skinSdf(p - Eigen::Vector3d(0, h, 0));
          const Eigen::Vector3d g(content::skinSdf(p + Eigen::Vector3d(h, 0, 0)) -
                                      content::skinSdf(p - Eigen::Vector3d(h, 0, 0)),
                                  dy,
                                  content::skinSdf(p + Eigen::Vector3d(0, 0, h)) -
                                      content::skinSdf(p - Eigen::Vector3d(0, 0, h)));
          if (g.norm() > 0 && g.normalized().y() < -0.7) region = 0;
        }
        break;
    }
    if (region >= 0) regions[static_cast<size_t>(region)].vertices.push_back(v);
  }
  return regions;
}

face::PartKind partKind(int part) {
  switch (part) {
    case content::kSkin:
      return face::PartKind::Skin;
    case content::kLeftEye:
    case content::kRightEye:
      return face::PartKind::Eyeball;
    case content::kUpperTeeth:
    case content::kLowerTeeth:
      return face::PartKind::Teeth;
    case content::kTongue:
      return face::PartKind::Tongue;
    default:
      return face::PartKind::Marker;
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc != 2 && argc != 3) {
      std::cerr << "usage: th_make_default_face OUT_DIR [PROPOSAL_JSON]\n";
      return 2;
    }
    const fs::path out = argv[1];
    fs::create_directories(out);
    const auto t0 = std::chrono::steady_clock::now();
    using content::Part;
    const content::HeadShape& s = content::headShape();
    std::vector<Part> parts(content::kPartCount);
    parts[content::kSkin] = {"skin", content::buildSkin(0.1)};
    parts[content::kLeftEye] = {"left_eye",
                                content::buildEyeball(s.eyeCentre, s.eyeRadius, 22, 32)};
    parts[content::kRightEye] = {
        "right_eye",
        content::buildEyeball(Eigen::Vector3d(-s.eyeCentre.x(), s.eyeCentre.y(), s.eyeCentre.z()),
                              s.eyeRadius, 22, 32)};
    parts[content::kUpperTeeth] = {
        "upper_teeth",
        content::buildSmallPart(&content::upperTeethSdf, Eigen::Vector3d(-2.1, -4.8, 6.3),
                                Eigen::Vector3d(2.1, -3.6, 8.6), 0.05, 0.16)};
    parts[content::kLowerTeeth] = {
        "lower_teeth",
        content::buildSmallPart(&content::lowerTeethSdf, Eigen::Vector3d(-2.0, -5.5, 6.2),
                                Eigen::Vector3d(2.0, -4.35, 8.45), 0.05, 0.16)};
    parts[content::kTongue] = {
        "tongue", content::buildSmallPart(&content::tongueSdf, Eigen::Vector3d(-1.7, -5.6, 4.9),
                                          Eigen::Vector3d(1.7, -4.4, 7.7), 0.06, 0.22)};
    parts[content::kSpineMarker] = {"spine_marker", spineMarker(s.spineTop)};
    for (const Part& p : parts) {
      const int bad = th::countUnmatchedEdges(p.mesh.F);
      if (bad)
        throw std::runtime_error("generated part " + p.name + " has " + std::to_string(bad) +
                                 " bad edges");
    }
    std::vector<int> partOfVertex;
    th::Mesh mesh = content::concatenate(parts, &partOfVertex);
    const content::Texture texture = content::assignUvAndBake(mesh, partOfVertex, 1024);
    const content::PlacedPoints placed = content::placeFeaturePoints(mesh, partOfVertex);

    const std::string meshFile = "generic_head.obj";
    mesh.materialLibrary = "";
    th::writeObj(out / meshFile, mesh, nullptr,
                 "talkinghead generic head, generated by th_make_default_face (content/generator); "
                 "units cm, "
                 "+y up, +z gaze, +x the face's left. Parts in order: skin, left eye, right eye, "
                 "upper teeth, "
                 "lower teeth, tongue, spine marker (FP 7.1).");
    content::writePng((out / "skin.png").string(), texture);

    faps::ZoneBuildReport report;
    const faps::Fdp fdp =
        faps::buildFdp(mesh, placed.vertex, meshFile, "generated feature points", &report);
    faps::writeFdp(out / "generic_head.fdp", fdp);

    calibrate::Landmarks landmarks;
    for (std::string_view name : calibrate::requiredLandmarkNames()) {
      calibrate::Landmark l;
      l.name = std::string(name);
      l.vertex = placed.vertex.at(l.name);
      l.position = mesh.V.row(l.vertex).transpose();
      landmarks.points.push_back(l);
    }
    calibrate::writeLandmarks(out / "generic_head.landmarks.json", landmarks, meshFile);

    nlohmann::json fp;
    fp["mesh"] = meshFile;
    fp["index_base"] = 0;
    nlohmann::json list = nlohmann::json::array();
    for (const auto& [name, v] : placed.vertex)
      list.push_back({{"name", name},
                      {"vertex", v},
                      {"position", {mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)}}});
    fp["feature_points"] = list;
    nlohmann::json absent = nlohmann::json::object();
    for (const auto& [name, why] : placed.absent) absent[name] = why;
    fp["absent"] = absent;
    th::writeJsonFile(out / "feature_points.json", fp);

    face::FaceManifest manifest;
    manifest.name = "talkinghead-generic";
    manifest.mesh = out / meshFile;
    manifest.fdp = out / "generic_head.fdp";
    manifest.landmarks = out / "generic_head.landmarks.json";
    manifest.texture = out / "skin.png";
    if (argc == 3) {
      // Where automatic landmarks are carried from (content/README.md "Proposal points"): a
      // table learned by bench_landmarks --learn, copied as is; loadFace checks it on the mesh.
      manifest.proposal = out / "proposal.landmarks.json";
      th::copyFileAtomically(argv[2], *manifest.proposal);
    }
    int first = 0;
    for (size_t i = 0; i < parts.size(); ++i) {
      manifest.parts.parts.push_back(
          {parts[i].name, partKind(static_cast<int>(i)), first, parts[i].mesh.vertexCount()});
      first += parts[i].mesh.vertexCount();
    }
    // The skin is the first part, so its vertex indices are the face's.
    manifest.parts.regions = skinRegions(parts[content::kSkin].mesh);
    face::checkFaceParts(manifest.parts, mesh.vertexCount(), (out / "face.json").string());
    face::writeFaceManifest(out, manifest, {{"units", "cm"}});
    std::cout << "th_make_default_face: " << mesh.vertexCount() << " vertices, " << mesh.faceCount()
              << " triangles, " << fdp.items.size() << " FDP items, "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
              << " s -> " << out.string() << "\n";
    for (const std::string& n : report.notes)
      if (n.find("absent") != std::string::npos) std::cout << "  " << n << "\n";
  } catch (const std::exception& e) {
    std::cerr << "th_make_default_face: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
