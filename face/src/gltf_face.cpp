#include "face/gltf_face.h"

#include <cstring>
#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "faps/fdp.h"

namespace face {

namespace fs = std::filesystem;
using th::InputError;

bool isGltfFacePath(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".glb" || ext == ".gltf";
}

namespace {

struct Doc {
  std::string file;
  nlohmann::json json;
  std::string bin;

  const nlohmann::json& at(const nlohmann::json& j, const std::string& key,
                           const std::string& where) const {
    if (!j.is_object() || !j.contains(key)) throw InputError(file, 0, "missing", where + "." + key);
    return j[key];
  }
  // Float or uint accessor → doubles; no sparse (the exporter writes sparse only for targets).
  std::vector<double> accessor(const nlohmann::json& indexJson, int components,
                               const std::string& where) const {
    if (!indexJson.is_number_unsigned())
      throw InputError(file, 0, "expected an accessor index", where);
    const size_t index = indexJson.get<size_t>();
    const std::string aw = "accessors[" + std::to_string(index) + "]";
    if (!json.contains("accessors") || index >= json["accessors"].size())
      throw InputError(file, 0, "accessor out of range", where);
    const nlohmann::json& a = json["accessors"][index];
    if (a.contains("sparse") || !a.contains("bufferView"))
      throw InputError(file, 0, "sparse or empty accessor not expected here", aw);
    const int ct = at(a, "componentType", aw).get<int>();
    const size_t width = ct == 5126 || ct == 5125 ? 4 : ct == 5123 ? 2 : ct == 5121 ? 1 : 0;
    if (width == 0 || (ct != 5126 && a.value("normalized", false)))
      throw InputError(file, 0,
                       "unsupported component type " + std::to_string(ct) +
                           " (a --quantize export cannot be read back as a face)",
                       aw + ".componentType");
    const size_t count = at(a, "count", aw).get<size_t>();
    const size_t viewIndex = a["bufferView"].get<size_t>();
    if (viewIndex >= json["bufferViews"].size())
      throw InputError(file, 0, "out of range", aw + ".bufferView");
    const nlohmann::json& v = json["bufferViews"][viewIndex];
    const size_t stride = v.value("byteStride", width * static_cast<size_t>(components));
    const size_t base = v.value("byteOffset", size_t{0}) + a.value("byteOffset", size_t{0});
    if (count > 0 &&
        base + (count - 1) * stride + width * static_cast<size_t>(components) > bin.size())
      throw InputError(file, 0, "accessor past the buffer", aw);
    std::vector<double> out(count * static_cast<size_t>(components));
    for (size_t i = 0; i < count; ++i)
      for (size_t c = 0; c < static_cast<size_t>(components); ++c) {
        const char* p = bin.data() + base + i * stride + c * width;
        double d = 0;
        if (ct == 5126) {
          float f;
          std::memcpy(&f, p, 4);
          d = f;
        } else {
          std::uint32_t u = 0;
          std::memcpy(&u, p, width);
          d = u;
        }
        if (!std::isfinite(d)) throw InputError(file, 0, "non-finite value", aw);
        out[i * static_cast<size_t>(components) + c] = d;
      }
    return out;
  }
};

Doc readDoc(const std::string& bytes, const std::string& name) {
  Doc d;
  d.file = name;
  try {
    if (bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0) {
      if (bytes.size() < 20) throw InputError(d.file, 0, "truncated GLB header");
      std::uint32_t jsonLen = 0;
      std::memcpy(&jsonLen, bytes.data() + 12, 4);
      if (20 + static_cast<size_t>(jsonLen) > bytes.size())
        throw InputError(d.file, 0, "truncated JSON chunk");
      d.json = nlohmann::json::parse(bytes.substr(20, jsonLen));
      const size_t at = 20 + jsonLen;
      if (at + 8 <= bytes.size()) {
        std::uint32_t binLen = 0;
        std::memcpy(&binLen, bytes.data() + at, 4);
        if (at + 8 + binLen > bytes.size()) throw InputError(d.file, 0, "truncated BIN chunk");
        d.bin = bytes.substr(at + 8, binLen);
      }
    } else {
      d.json = nlohmann::json::parse(bytes);
      throw InputError(d.file, 0,
                       "only .glb files are read back as faces (a .gltf has its buffer as text)");
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(d.file, 0, std::string("bad JSON: ") + e.what());
  }
  return d;
}

}  // namespace

static Face parseGltfFaceUnchecked(const std::string& bytes, const std::string& name);

Face loadGltfFace(const fs::path& path) {
  return parseGltfFace(th::readWholeFile(path), path.string());
}

Face parseGltfFace(const std::string& bytes, const std::string& name) {
  try {
    return parseGltfFaceUnchecked(bytes, name);
  } catch (const nlohmann::json::exception& e) {  // a field of the wrong JSON type
    throw InputError(name, 0, std::string("malformed glTF field: ") + e.what());
  }
}

static Face parseGltfFaceUnchecked(const std::string& bytes, const std::string& name) {
  const fs::path path = name;
  const Doc d = readDoc(bytes, name);
  const nlohmann::json& j = d.json;
  const nlohmann::json assetExtras = d.at(j, "asset", "").value("extras", nlohmann::json::object());
  const nlohmann::json extras = d.at(assetExtras, "format", "asset.extras");
  if (extras != "talkinghead-gltf")
    throw InputError(d.file, 0, "not written by talkinghead export", "asset.extras.format");
  if (!j.contains("scenes") || j["scenes"].empty())
    throw InputError(d.file, 0, "missing", "scenes");
  const nlohmann::json& mpeg4 =
      d.at(d.at(j["scenes"][0], "extras", "scenes[0]"), "mpeg4", "scenes[0].extras");
  const int V = d.at(mpeg4, "vertexCount", "scenes[0].extras.mpeg4").get<int>();
  if (V <= 0 || V > 5'000'000)
    throw InputError(d.file, 0, "bad vertex count", "scenes[0].extras.mpeg4.vertexCount");
  Face face;
  face.manifest.manifestPath = path;
  face.manifest.mesh = face.manifest.fdp = face.manifest.landmarks = path;
  face.manifest.name = j["asset"]["extras"].value("face", std::string("glb"));
  th::Mesh& mesh = face.mesh;
  mesh.V = th::MatX3d::Zero(V, 3);
  std::vector<bool> seen(static_cast<size_t>(V), false);
  std::vector<Eigen::Vector2d> uvs;
  std::vector<Eigen::Vector3i> faces, faceUv;
  bool allUv = true;
  const nlohmann::json& meshes = d.at(j, "meshes", "");
  if (!meshes.is_array() || meshes.empty()) throw InputError(d.file, 0, "missing", "meshes");
  const nlohmann::json& prims = d.at(meshes[0], "primitives", "meshes[0]");
  for (size_t p = 0; p < prims.size(); ++p) {
    const std::string w = "meshes[0].primitives[" + std::to_string(p) + "]";
    const nlohmann::json& attr = d.at(prims[p], "attributes", w);
    const auto pos =
        d.accessor(d.at(attr, "POSITION", w + ".attributes"), 3, w + ".attributes.POSITION");
    const auto src =
        d.accessor(d.at(attr, "_TH_VERTEX", w + ".attributes"), 1, w + ".attributes._TH_VERTEX");
    const auto idx = d.accessor(d.at(prims[p], "indices", w), 1, w + ".indices");
    if (src.size() * 3 != pos.size())
      throw InputError(d.file, 0, "count differs from POSITION", w + ".attributes._TH_VERTEX");
    std::vector<double> tex;
    if (attr.contains("TEXCOORD_0"))
      tex = d.accessor(attr["TEXCOORD_0"], 2, w + ".attributes.TEXCOORD_0");
    if (!tex.empty() && tex.size() != 2 * src.size())
      throw InputError(d.file, 0, "count differs from POSITION", w + ".attributes.TEXCOORD_0");
    allUv = allUv && !tex.empty();
    const int uvBase = static_cast<int>(uvs.size());
    for (size_t k = 0; k < src.size(); ++k) {
      const double s = src[k];
      if (s < 0 || s >= V || s != std::floor(s))
        throw InputError(d.file, 0, "vertex index out of range", w + ".attributes._TH_VERTEX");
      mesh.V.row(static_cast<int>(s)) =
          Eigen::RowVector3d(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]);
      seen[static_cast<size_t>(s)] = true;
      if (!tex.empty()) uvs.emplace_back(tex[2 * k], 1.0 - tex[2 * k + 1]);
    }
    if (idx.size() % 3) throw InputError(d.file, 0, "not a triangle list", w + ".indices");
    for (size_t t = 0; t + 2 < idx.size(); t += 3) {
      Eigen::Vector3i f, fu;
      for (int c = 0; c < 3; ++c) {
        const double l = idx[t + static_cast<size_t>(c)];
        if (l >= static_cast<double>(src.size()))
          throw InputError(d.file, 0, "index out of range", w + ".indices");
        f(c) = static_cast<int>(src[static_cast<size_t>(l)]);
        fu(c) = uvBase + static_cast<int>(l);
      }
      faces.push_back(f);
      faceUv.push_back(fu);
    }
  }
  for (int i = 0; i < V; ++i)
    if (!seen[static_cast<size_t>(i)])
      throw InputError(d.file, 0, "vertex " + std::to_string(i) + " is in no primitive",
                       "meshes[0]");
  mesh.F.resize(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) mesh.F.row(static_cast<int>(f)) = faces[f].transpose();
  if (allUv && !uvs.empty()) {
    mesh.UV.resize(static_cast<int>(uvs.size()), 2);
    for (size_t k = 0; k < uvs.size(); ++k) mesh.UV.row(static_cast<int>(k)) = uvs[k].transpose();
    mesh.FUV.resize(static_cast<int>(faceUv.size()), 3);
    for (size_t f = 0; f < faceUv.size(); ++f)
      mesh.FUV.row(static_cast<int>(f)) = faceUv[f].transpose();
  }
  const nlohmann::json& fdpXml = d.at(mpeg4, "fdpXml", "scenes[0].extras.mpeg4");
  if (!fdpXml.is_string())
    throw InputError(d.file, 0, "expected a string", "scenes[0].extras.mpeg4.fdpXml");
  face.fdp =
      faps::parseFdp(fdpXml.get<std::string>(), d.file + " (scenes[0].extras.mpeg4.fdpXml)", V);
  face.landmarks =
      calibrate::parseLandmarks(d.at(mpeg4, "landmarks", "scenes[0].extras.mpeg4").dump(),
                                d.file + " (scenes[0].extras.mpeg4.landmarks)", mesh);
  return face;
}

}  // namespace face
