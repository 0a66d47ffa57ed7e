#pragma once
// A minimal GLB (glTF 2.0 §4.4) of a mesh's positions (float32) and faces (uint32), one node, so
// tests can feed the glTF reader a head they also have as OBJ. Test support only: talkinghead
// reads glTF but does not write it.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "common/mesh.h"

namespace th::test {

// The GLB container: header, the JSON chunk (space-padded), the BIN chunk (zero-padded).
inline std::string glbContainer(const nlohmann::json& j, std::string bin) {
  auto put32 = [](std::string& s, std::uint32_t v) { s.append(reinterpret_cast<char*>(&v), 4); };
  std::string text = j.dump();
  while (text.size() % 4) text += ' ';
  while (bin.size() % 4) bin += '\0';
  std::string file = "glTF";
  put32(file, 2);
  put32(file, static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
  put32(file, static_cast<std::uint32_t>(text.size()));
  file += "JSON" + text;
  put32(file, static_cast<std::uint32_t>(bin.size()));
  file += std::string("BIN\0", 4) + bin;
  return file;
}

inline std::string glbFromMesh(const th::Mesh& mesh) {
  std::string bin;
  auto put32 = [](std::string& s, std::uint32_t v) { s.append(reinterpret_cast<char*>(&v), 4); };
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      const float f = static_cast<float>(mesh.V(i, k));
      bin.append(reinterpret_cast<const char*>(&f), 4);
    }
  const size_t positionBytes = bin.size();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) put32(bin, static_cast<std::uint32_t>(mesh.F(f, k)));
  const nlohmann::json j = {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"byteLength", bin.size()}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", positionBytes}},
        {{"buffer", 0},
         {"byteOffset", positionBytes},
         {"byteLength", bin.size() - positionBytes}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", mesh.V.rows()}, {"type", "VEC3"}},
        {{"bufferView", 1},
         {"componentType", 5125},
         {"count", 3 * mesh.F.rows()},
         {"type", "SCALAR"}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"scenes", {{{"nodes", {0}}}}},
      {"scene", 0}};
  return glbContainer(j, bin);
}

}  // namespace th::test
