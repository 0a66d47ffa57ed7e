#pragma once
// Shared set-up of the edit tests: the built-in face as the "input head" with its own landmark
// file, and partial landmark files made from it.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <vector>

#include "face/face.h"

namespace th::test {

struct DefaultHead {
  std::filesystem::path head, landmarks;
  DefaultHead() {
    const face::FaceManifest m = face::readFaceManifest(face::defaultFacePath());
    head = m.mesh;
    landmarks = m.landmarks;
  }
};

// Writes to `to` the landmarks of `from` (same document, same order) for which keep(item, index)
// holds, and returns the items left out.
inline std::vector<nlohmann::json> writeLandmarkSubset(
    const std::filesystem::path& from, const std::filesystem::path& to,
    const std::function<bool(const nlohmann::json& item, size_t index)>& keep) {
  nlohmann::json doc;
  std::ifstream(from) >> doc;
  nlohmann::json subset = doc;
  subset["landmarks"] = nlohmann::json::array();
  std::vector<nlohmann::json> dropped;
  for (size_t i = 0; i < doc["landmarks"].size(); ++i) {
    const nlohmann::json& item = doc["landmarks"][i];
    if (keep(item, i))
      subset["landmarks"].push_back(item);
    else
      dropped.push_back(item);
  }
  std::ofstream(to) << subset.dump();
  return dropped;
}

}  // namespace th::test
