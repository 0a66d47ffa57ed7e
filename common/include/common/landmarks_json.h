#pragma once
// The one reader of the landmarks JSON layout (../shared/data/heads/*.landmarks.json, the fitted
// face's landmarks.json, the default face's feature_points.json):
//   { "landmarks": [ { "name": "2.1", "vertex": 5624, "position": [x, y, z] }, ... ] }
// (or "feature_points" for the list). It checks the syntax and each point on its own; what a
// name means, which points are required and whether a position lies on the mesh are the
// callers' (calibrate/landmarks.h, faps/zone_builder.h).
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace th {

struct MarkedPoint {
  std::string name;
  int vertex = -1;                          // 0-based; -1 when the file gives none
  std::optional<Eigen::Vector3d> position;  // as the file gives it
  std::string field;                        // where it is, for errors: "landmarks[3]"
};

struct LandmarksFormat {
  // Why a name is refused, or "" when it is accepted. Names 12.x (Standardize Me's
  // bounding-box helpers, computed, never read) are skipped before this is asked.
  std::function<std::string(const std::string& name)> refuseName;
  // Also accept {"feature_points": [...]}, which wins when both lists are present.
  bool featurePointsKey = false;
};

// Throws th::InputError naming `file` and the field: not a JSON object with the list, an item
// without a string name, a refused or repeated name, neither vertex nor position, a vertex that
// is not an integer in [0, vertexCount), a position that is not three numbers within
// ±th::kMaxCoordinate. Points come back in file order.
std::vector<MarkedPoint> parseLandmarksJson(const std::string& text, const std::string& file,
                                            int vertexCount, const LandmarksFormat& format = {});
std::vector<MarkedPoint> readLandmarksJson(const std::filesystem::path& path, int vertexCount,
                                           const LandmarksFormat& format = {});

}  // namespace th
