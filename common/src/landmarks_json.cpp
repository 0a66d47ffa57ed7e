#include "common/landmarks_json.h"

#include <set>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/obj_io.h"

namespace th {

std::vector<MarkedPoint> parseLandmarksJson(const std::string& text, const std::string& file,
                                            int vertexCount, const LandmarksFormat& format) {
  const nlohmann::json doc = parseJson(text, file);
  const char* key = format.featurePointsKey && doc.is_object() && doc.contains("feature_points")
                        ? "feature_points"
                        : "landmarks";
  const nlohmann::json& list = requireField(doc, key, file, "");
  if (!list.is_array()) throw InputError(file, 0, "expected an array", key);
  std::vector<MarkedPoint> out;
  std::set<std::string> seen;
  for (size_t i = 0; i < list.size(); ++i) {
    MarkedPoint m;
    m.field = std::string(key) + "[" + std::to_string(i) + "]";
    const nlohmann::json& item = list[i];
    m.name = requireString(requireField(item, "name", file, m.field), file, m.field + ".name");
    if (m.name.rfind("12.", 0) == 0) continue;
    if (format.refuseName)
      if (const std::string why = format.refuseName(m.name); !why.empty())
        throw InputError(file, 0, "'" + m.name + "' " + why, m.field + ".name");
    if (!seen.insert(m.name).second)
      throw InputError(file, 0, "duplicate landmark '" + m.name + "'", m.field + ".name");
    const bool hasVertex = item.contains("vertex") && !item["vertex"].is_null();
    const bool hasPosition = item.contains("position") && !item["position"].is_null();
    if (!hasVertex && !hasPosition)
      throw InputError(file, 0, "landmark '" + m.name + "' has neither a vertex nor a position",
                       m.field);
    if (hasVertex) {
      const long long v = requireInteger(item["vertex"], file, m.field + ".vertex");
      if (v < 0 || v >= vertexCount)
        throw InputError(file, 0,
                         "vertex " + std::to_string(v) + " of '" + m.name +
                             "' is out of range for a mesh of " + std::to_string(vertexCount) +
                             " vertices",
                         m.field + ".vertex");
      m.vertex = static_cast<int>(v);
    }
    if (hasPosition) {
      const nlohmann::json& p = item["position"];
      if (!p.is_array() || p.size() != 3)
        throw InputError(file, 0, "position must be [x, y, z]", m.field + ".position");
      Eigen::Vector3d q;
      for (int k = 0; k < 3; ++k)
        q[k] = requireNumberInRange(p[static_cast<size_t>(k)], -kMaxCoordinate, kMaxCoordinate,
                                    file, m.field + ".position[" + std::to_string(k) + "]");
      m.position = q;
    }
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<MarkedPoint> readLandmarksJson(const std::filesystem::path& path, int vertexCount,
                                           const LandmarksFormat& format) {
  return parseLandmarksJson(readWholeFile(path), path.string(), vertexCount, format);
}

}  // namespace th
