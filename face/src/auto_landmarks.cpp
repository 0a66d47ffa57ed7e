#include "face/auto_landmarks.h"

#include <algorithm>

#include "calibrate/cage.h"
#include "common/error.h"
#include "common/gltf_io.h"
#include "common/stopwatch.h"
#include "face/face.h"

namespace face {

AutoLandmarks proposeHeadLandmarks(const std::filesystem::path& head,
                                   const std::filesystem::path& generic,
                                   const calibrate::ProposalOptions& options) {
  const Face g = loadFace(generic);
  const th::Mesh mesh = th::readMesh(head);  // OBJ, glTF or GLB; errors name the file
  if (mesh.faceCount() == 0)
    throw th::InputError(head.string(), 0, "no face found: the mesh has no triangles");
  AutoLandmarks a;
  const auto t = th::Clock::now();
  a.proposal = calibrate::proposeLandmarks(mesh, g.mesh, g.landmarks, proposalOptions(g, options));
  a.seconds = th::secondsSince(t);
  if (!a.proposal.refusal.empty())
    throw th::InputError(head.string(), 0, "no face found: " + a.proposal.refusal);

  nlohmann::json doc;
  doc["mesh"] = head.filename().string();
  doc["vertex_count"] = mesh.vertexCount();
  doc["triangle_count"] = mesh.faceCount();
  doc["index_base"] = 0;
  doc["method"] = "auto";
  doc["generic"] = g.manifest.manifestPath.string();
  doc["head_height_top_to_2.1"] = a.proposal.headHeight;
  doc["order"] = "the 56 required feature points in CreateCage order, then 12.1–12.8";
  const th::Aabb box = th::boundingBox(mesh.V);
  const double diagonal = box.extent().norm();
  nlohmann::json list = nlohmann::json::array();
  calibrate::Landmarks proposed;
  for (const calibrate::ProposedLandmark& p : a.proposal.points) {
    nlohmann::json item;
    item["name"] = p.name;
    // The nearest vertex rides along only where it is close enough for readers that check
    // vertex against position (calibrate::LandmarkCheck, 1 % of the diagonal).
    if ((mesh.V.row(p.vertex).transpose() - p.position).norm() < 0.005 * diagonal)
      item["vertex"] = p.vertex;
    item["position"] = {p.position.x(), p.position.y(), p.position.z()};
    item["confidence"] = std::clamp(p.confidence, 0.0, 1.0);
    item["method"] = "auto";
    if (!p.rule.empty()) item["rule"] = p.rule;  // found on the geometry (landmark_rules.h)
    list.push_back(item);
    proposed.points.push_back({p.name, -1, p.position});
  }
  const th::MatX3d base = calibrate::baseCagePoints(proposed, mesh.V);
  const auto names = calibrate::baseCageNames();
  for (int i = calibrate::kLandmarkCount; i < calibrate::kBaseCageVertexCount; ++i) {
    nlohmann::json item;
    item["name"] = std::string(names[static_cast<size_t>(i)]);
    item["position"] = {base(i, 0), base(i, 1), base(i, 2)};
    item["method"] = "auxiliary: the head's bounding box, as the fit computes it";
    list.push_back(item);
  }
  doc["landmarks"] = list;
  a.json = doc;
  return a;
}

nlohmann::json proposalSummary(const AutoLandmarks& a) {
  const calibrate::LandmarkProposal& p = a.proposal;
  nlohmann::json j;
  j["method"] = "auto";
  j["seconds"] = a.seconds;
  j["frame_seconds"] = p.frameSeconds;
  j["fit_seconds"] = p.fitSeconds;
  j["scale"] = p.frame.toHead.scale;
  j["tilt_degrees"] = p.frame.tiltDegrees;
  j["frame_residual"] = p.frame.residual;
  j["frame_face_overlap"] = p.frame.faceOverlap;
  j["fit_residual"] = p.fitResidual;
  j["fit_face_overlap"] = p.fitOverlap;
  j["bend"] = p.bend;
  std::vector<const calibrate::ProposedLandmark*> order;
  for (const calibrate::ProposedLandmark& l : p.points) order.push_back(&l);
  std::sort(order.begin(), order.end(),
            [](const auto* x, const auto* y) { return x->confidence < y->confidence; });
  nlohmann::json doubtful = nlohmann::json::array();
  for (size_t i = 0; i < std::min<size_t>(8, order.size()); ++i)
    doubtful.push_back({{"name", order[i]->name}, {"confidence", order[i]->confidence}});
  j["least_confident"] = doubtful;
  return j;
}

}  // namespace face
