#include "calibrate/landmarks.h"

#include <algorithm>
#include <limits>
#include <map>
#include <set>

#include "calibrate/point_triangle.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/obj_io.h"

namespace calibrate {
namespace {
using th::InputError;

constexpr std::array<std::string_view, kLandmarkCount> kNames = {
    "2.1",  "2.10", "2.12", "8.4",  "5.2",  "8.8",  "2.11", "8.3", "8.7",  "5.1",  "8.2",  "2.7",
    "8.6",  "8.1",  "2.2",  "2.6",  "8.5",  "9.1",  "9.2",  "5.3", "3.7",  "9.7",  "9.3",  "9.12",
    "9.6",  "5.4",  "3.12", "3.99", "3.3",  "3.98", "3.11", "3.5", "3.97", "3.1",  "3.96", "4.3",
    "4.1",  "4.2",  "3.8",  "3.95", "3.4",  "3.94", "3.92", "3.6", "3.2",  "3.93", "4.6",  "4.4",
    "11.2", "11.1", "11.3", "4.5",  "10.1", "10.5", "10.2", "10.6"};

// Paired points, (left, right) in MPEG-4's sense (the face's own left; faps/fap_table.cpp).
constexpr std::array<std::pair<std::string_view, std::string_view>, 20> kLeftRight = {{
    {"2.11", "2.12"}, {"2.6", "2.7"}, {"8.3", "8.4"},   {"8.5", "8.6"},   {"8.7", "8.8"},
    {"5.1", "5.2"},   {"5.3", "5.4"}, {"9.1", "9.2"},   {"9.7", "9.6"},   {"3.1", "3.2"},
    {"3.3", "3.4"},   {"3.5", "3.6"}, {"3.7", "3.12"},  {"3.11", "3.8"},  {"4.1", "4.2"},
    {"4.3", "4.4"},   {"4.5", "4.6"}, {"10.1", "10.2"}, {"10.5", "10.6"}, {"11.3", "11.2"},
}};
// Points that lie in this order from the face's left to its right (outer, inner corner of the
// left eye, inner, outer of the right; the eyebrows' outer and inner ends alike), which the
// pairs alone do not pin down: swapping 3.7 with 3.8 keeps every pair's sign.
constexpr std::array<std::string_view, 4> kEyeCorners = {"3.7", "3.11", "3.8", "3.12"};
constexpr std::array<std::string_view, 4> kBrowEnds = {"4.5", "4.1", "4.2", "4.6"};

// The landmarks' own lateral axis (the mean of left − right over the pairs; a few swapped
// points do not turn it), then every pair and every left-to-right chain checked against it.
void checkLeftRight(const std::map<std::string, Landmark>& byName, const std::string& file) {
  Eigen::Vector3d lateral = Eigen::Vector3d::Zero();
  for (const auto& [l, r] : kLeftRight) {
    const Eigen::Vector3d d =
        byName.at(std::string(l)).position - byName.at(std::string(r)).position;
    if (d.norm() > 0) lateral += d.normalized();
  }
  if (!(lateral.norm() > 1e-9)) return;  // all on one point: refused by the cage's checks
  lateral.normalize();
  const auto along = [&](std::string_view n) {
    return lateral.dot(byName.at(std::string(n)).position);
  };
  for (const auto& [l, r] : kLeftRight)
    if (!(along(l) > along(r)))
      throw InputError(file, 0,
                       "'" + std::string(l) + "' (a left point) lies right of its partner '" +
                           std::string(r) +
                           "' in the frame the landmarks define: left and right swapped?",
                       "landmarks");
  for (const auto* chain : {&kEyeCorners, &kBrowEnds})
    for (size_t k = 0; k + 1 < chain->size(); ++k)
      if (!(along((*chain)[k]) > along((*chain)[k + 1])))
        throw InputError(file, 0,
                         "'" + std::string((*chain)[k]) + "' must lie left of '" +
                             std::string((*chain)[k + 1]) +
                             "' (order from the face's left: " + std::string((*chain)[0]) + " " +
                             std::string((*chain)[1]) + " " + std::string((*chain)[2]) + " " +
                             std::string((*chain)[3]) + "): points swapped?",
                         "landmarks");
}
}  // namespace

std::span<const std::string_view> requiredLandmarkNames() {
  return kNames;
}

const Landmark* Landmarks::find(std::string_view name) const {
  for (const Landmark& l : points)
    if (l.name == name) return &l;
  return nullptr;
}

th::MatX3d Landmarks::positions() const {
  th::MatX3d P(static_cast<Eigen::Index>(points.size()), 3);
  for (size_t i = 0; i < points.size(); ++i)
    P.row(static_cast<Eigen::Index>(i)) = points[i].position.transpose();
  return P;
}

double distanceToMesh(const th::MatX3d& V, const th::MatX3i& F, const Eigen::Vector3d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const double d2 =
        pointTriangleDistanceSquared(q, V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2)));
    best = std::min(best, d2);
  }
  return std::sqrt(best);
}

Landmarks parseLandmarks(const std::string& text, const std::string& file, const th::Mesh& mesh,
                         const LandmarkCheck& check) {
  const nlohmann::json doc = th::parseJson(text, file);
  const nlohmann::json& list = th::requireField(doc, "landmarks", file, "");
  if (!list.is_array()) throw InputError(file, 0, "expected an array", "landmarks");
  const double diag = (mesh.V.rows() > 0) ? th::boundingBox(mesh.V).extent().norm() : 1.0;
  std::map<std::string, Landmark> byName;
  std::map<int, std::string> vertexOwner;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string path = "landmarks[" + std::to_string(i) + "]";
    const nlohmann::json& item = list[i];
    Landmark l;
    l.name = th::requireString(th::requireField(item, "name", file, path), file, path + ".name");
    if (std::find(kNames.begin(), kNames.end(), l.name) == kNames.end()) {
      // The 8 auxiliary points are computed from the bounding box, never read.
      if (l.name.rfind("12.", 0) == 0) continue;
      throw InputError(file, 0, "'" + l.name + "' is not one of the 56 required feature points",
                       path + ".name");
    }
    if (byName.count(l.name))
      throw InputError(file, 0, "duplicate landmark '" + l.name + "'", path + ".name");
    const bool hasVertex = item.contains("vertex") && !item["vertex"].is_null();
    const bool hasPosition = item.contains("position") && !item["position"].is_null();
    if (!hasVertex && !hasPosition)
      throw InputError(file, 0, "landmark '" + l.name + "' has neither a vertex nor a position",
                       path);
    if (hasVertex) {
      long long v = th::requireInteger(item["vertex"], file, path + ".vertex");
      if (v < 0 || v >= mesh.V.rows())
        throw InputError(file, 0,
                         "vertex " + std::to_string(v) + " of '" + l.name +
                             "' is out of range for a mesh of " + std::to_string(mesh.V.rows()) +
                             " vertices",
                         path + ".vertex");
      l.vertex = static_cast<int>(v);
      if (auto it = vertexOwner.find(l.vertex); it != vertexOwner.end())
        throw InputError(file, 0,
                         "'" + l.name + "' and '" + it->second + "' are on the same vertex " +
                             std::to_string(l.vertex),
                         path + ".vertex");
      vertexOwner[l.vertex] = l.name;
      l.position = mesh.V.row(l.vertex).transpose();
    }
    if (hasPosition) {
      const nlohmann::json& p = item["position"];
      if (!p.is_array() || p.size() != 3)
        throw InputError(file, 0, "position must be [x, y, z]", path + ".position");
      Eigen::Vector3d q;
      for (int k = 0; k < 3; ++k)
        q[k] = th::requireNumberInRange(p[static_cast<size_t>(k)], -th::kMaxCoordinate,
                                        th::kMaxCoordinate, file,
                                        path + ".position[" + std::to_string(k) + "]");
      if (hasVertex) {
        if ((q - l.position).norm() > check.maxVertexMismatch * diag)
          throw InputError(file, 0,
                           "position of '" + l.name + "' is " +
                               std::to_string((q - l.position).norm()) + " away from its vertex " +
                               std::to_string(l.vertex),
                           path + ".position");
      } else {
        const double d = distanceToMesh(mesh.V, mesh.F, q);
        if (d > check.maxSurfaceDistance * diag)
          throw InputError(
              file, 0,
              "'" + l.name + "' lies " + std::to_string(d) + " off the mesh surface (more than " +
                  std::to_string(check.maxSurfaceDistance * 100) + "% of the diagonal)",
              path + ".position");
        l.position = q;
      }
    }
    byName[l.name] = l;
  }
  std::string missing;
  for (std::string_view n : kNames)
    if (!byName.count(std::string(n))) missing += (missing.empty() ? "" : ", ") + std::string(n);
  if (!missing.empty())
    throw InputError(file, 0, "missing required landmarks: " + missing, "landmarks");
  if (check.leftRightOrder) checkLeftRight(byName, file);
  Landmarks out;
  for (std::string_view n : kNames) out.points.push_back(byName.at(std::string(n)));
  return out;
}

Landmarks readLandmarks(const std::filesystem::path& path, const th::Mesh& mesh,
                        const LandmarkCheck& check) {
  return parseLandmarks(th::readWholeFile(path), path.string(), mesh, check);
}

void writeLandmarks(const std::filesystem::path& path, const Landmarks& landmarks,
                    const std::string& meshName) {
  writeLandmarkPoints(path, landmarks.points, meshName);
}

void writeLandmarkPoints(const std::filesystem::path& path, const std::vector<Landmark>& points,
                         const std::string& meshName) {
  nlohmann::json doc;
  doc["mesh"] = meshName;
  doc["index_base"] = 0;
  doc["order"] = "the 56 required feature points in CreateCage order";
  nlohmann::json list = nlohmann::json::array();
  for (const Landmark& l : points) {
    nlohmann::json item;
    item["name"] = l.name;
    if (l.vertex >= 0) item["vertex"] = l.vertex;
    item["position"] = {l.position.x(), l.position.y(), l.position.z()};
    list.push_back(item);
  }
  doc["landmarks"] = list;
  th::writeJsonFile(path, doc);
}

}  // namespace calibrate
