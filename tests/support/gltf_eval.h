#pragma once
// An independent glTF 2.0 evaluator for tests: reads a GLB or .gltf (data: URI buffers) with
// nlohmann-json only (not talkinghead's writer or tinygltf), and computes the posed vertices of
// every primitive of the scene's skinned/plain mesh nodes:
//   p = POSITION + Σ_t w_t · target_t.POSITION   (dense or sparse accessors)
//   p' = Σ_j WEIGHTS_j · (world(joint_j) · inverseBind_j) · p   (skinned), or world(node) · p
// Node transforms are TRS (or matrix) with the animation's LINEAR channels sampled at time t
// (rotations by normalised lerp-free slerp), weights channels likewise.
// The application attribute _TH_VERTEX maps glTF vertices back to the face's vertex indices.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace th::test {

class GltfEval {
 public:
  explicit GltfEval(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string bytes = ss.str();
    if (bytes.size() >= 12 && bytes.compare(0, 4, "glTF") == 0) {
      std::uint32_t jsonLen = 0;
      std::memcpy(&jsonLen, bytes.data() + 12, 4);
      m_json = nlohmann::json::parse(bytes.substr(20, jsonLen));
      const size_t binAt = 20 + jsonLen;
      if (binAt + 8 <= bytes.size()) {
        std::uint32_t binLen = 0;
        std::memcpy(&binLen, bytes.data() + binAt, 4);
        m_bin = bytes.substr(binAt + 8, binLen);
      }
    } else {
      m_json = nlohmann::json::parse(bytes);
      const std::string uri = m_json["buffers"][0]["uri"];
      m_bin = decodeBase64(uri.substr(uri.find(',') + 1));
    }
  }

  const nlohmann::json& json() const { return m_json; }

  // Elements of an accessor as doubles (count × components), sparse applied.
  std::vector<double> accessor(int index) const {
    const nlohmann::json& a = m_json["accessors"][static_cast<size_t>(index)];
    const int count = a["count"];
    const int comps = components(a["type"]);
    std::vector<double> out(static_cast<size_t>(count) * static_cast<size_t>(comps), 0.0);
    const int ct = a["componentType"];
    const bool normalized = a.value("normalized", false);
    if (a.contains("bufferView")) {
      const nlohmann::json& v =
          m_json["bufferViews"][static_cast<size_t>(a["bufferView"].get<int>())];
      const size_t base = v.value("byteOffset", size_t{0}) + a.value("byteOffset", size_t{0});
      const size_t width = componentSize(ct);
      const size_t stride = v.value("byteStride", width * static_cast<size_t>(comps));
      for (int i = 0; i < count; ++i)
        for (int c = 0; c < comps; ++c)
          out[static_cast<size_t>(i * comps + c)] =
              read(ct, base + static_cast<size_t>(i) * stride + static_cast<size_t>(c) * width,
                   normalized);
    }
    if (a.contains("sparse")) {
      const nlohmann::json& s = a["sparse"];
      const int n = s["count"];
      const nlohmann::json& iv =
          m_json["bufferViews"][static_cast<size_t>(s["indices"]["bufferView"].get<int>())];
      const nlohmann::json& vv =
          m_json["bufferViews"][static_cast<size_t>(s["values"]["bufferView"].get<int>())];
      const int ict = s["indices"]["componentType"];
      for (int k = 0; k < n; ++k) {
        const size_t idx = static_cast<size_t>(
            read(ict,
                 iv.value("byteOffset", size_t{0}) + s["indices"].value("byteOffset", size_t{0}) +
                     static_cast<size_t>(k) * componentSize(ict),
                 false));
        for (int c = 0; c < comps; ++c)
          out[idx * static_cast<size_t>(comps) + static_cast<size_t>(c)] = read(
              ct,
              vv.value("byteOffset", size_t{0}) + s["values"].value("byteOffset", size_t{0}) +
                  (static_cast<size_t>(k) * static_cast<size_t>(comps) + static_cast<size_t>(c)) *
                      componentSize(ct),
              normalized);
      }
    }
    return out;
  }

  // Posed positions per face vertex (via _TH_VERTEX) at animation 0's time t, or with the mesh's
  // morph weights replaced by `weights` (by target name) and rest node poses when t < 0.
  std::map<int, Eigen::Vector3d> evaluate(double t,
                                          const std::map<std::string, double>& weights = {}) const {
    const size_t N = m_json["nodes"].size();
    std::vector<Eigen::Vector3d> T(N, Eigen::Vector3d::Zero()), S(N, Eigen::Vector3d::Ones());
    std::vector<Eigen::Quaterniond> R(N, Eigen::Quaterniond::Identity());
    std::vector<std::vector<double>> W(N);
    for (size_t n = 0; n < N; ++n) {
      const nlohmann::json& node = m_json["nodes"][n];
      if (node.contains("translation")) T[n] = vec3(node["translation"]);
      if (node.contains("scale")) S[n] = vec3(node["scale"]);
      if (node.contains("rotation")) {
        const auto& q = node["rotation"];
        R[n] = Eigen::Quaterniond(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(),
                                  q[2].get<double>());
      }
      if (node.contains("mesh")) {
        const auto& mesh = m_json["meshes"][static_cast<size_t>(node["mesh"].get<int>())];
        if (mesh.contains("weights")) W[n] = mesh["weights"].get<std::vector<double>>();
        const auto names = mesh.value("extras", nlohmann::json::object())
                               .value("targetNames", std::vector<std::string>{});
        for (size_t k = 0; k < names.size() && k < W[n].size(); ++k)
          if (auto it = weights.find(names[k]); it != weights.end()) W[n][k] = it->second;
      }
    }
    if (t >= 0 && m_json.contains("animations"))
      for (const auto& ch : m_json["animations"][0]["channels"]) {
        const auto& sm =
            m_json["animations"][0]["samplers"][static_cast<size_t>(ch["sampler"].get<int>())];
        const std::vector<double> in = accessor(sm["input"]);
        const std::vector<double> out = accessor(sm["output"]);
        const size_t node = ch["target"]["node"];
        const std::string path = ch["target"]["path"];
        const size_t K = in.size();
        const size_t width = out.size() / K;
        size_t k0 = 0;
        double f = 0;
        if (t <= in.front())
          k0 = 0, f = 0;
        else if (t >= in.back())
          k0 = K - 1, f = 0;
        else {
          while (k0 + 1 < K && in[k0 + 1] <= t) ++k0;
          f = k0 + 1 < K ? (t - in[k0]) / (in[k0 + 1] - in[k0]) : 0;
        }
        auto at = [&](size_t k, size_t c) { return out[k * width + c]; };
        const size_t k1 = std::min(k0 + 1, K - 1);
        if (path == "rotation") {
          Eigen::Quaterniond a(at(k0, 3), at(k0, 0), at(k0, 1), at(k0, 2)),
              b(at(k1, 3), at(k1, 0), at(k1, 1), at(k1, 2));
          R[node] = a.slerp(f, b).normalized();
        } else if (path == "translation" || path == "scale") {
          Eigen::Vector3d v;
          for (int c = 0; c < 3; ++c)
            v(c) = (1 - f) * at(k0, static_cast<size_t>(c)) + f * at(k1, static_cast<size_t>(c));
          (path == "translation" ? T[node] : S[node]) = v;
        } else if (path == "weights") {
          W[node].resize(width);
          for (size_t c = 0; c < width; ++c) W[node][c] = (1 - f) * at(k0, c) + f * at(k1, c);
        }
      }
    // World matrices.
    std::vector<Eigen::Affine3d> local(N), world(N);
    std::vector<int> parent(N, -1);
    for (size_t n = 0; n < N; ++n) {
      const nlohmann::json& node = m_json["nodes"][n];
      if (node.contains("matrix")) {
        Eigen::Matrix4d m;
        for (int c = 0; c < 16; ++c) m(c % 4, c / 4) = node["matrix"][static_cast<size_t>(c)];
        local[n].matrix() = m;
      } else {
        local[n] = Eigen::Translation3d(T[n]) * R[n] * Eigen::Scaling(S[n]);
      }
      for (const auto& c : node.value("children", std::vector<int>{}))
        parent[static_cast<size_t>(c)] = static_cast<int>(n);
    }
    std::vector<bool> done(N, false);
    std::function<void(size_t)> solve = [&](size_t n) {
      if (done[n]) return;
      if (parent[n] >= 0) {
        solve(static_cast<size_t>(parent[n]));
        world[n] = world[static_cast<size_t>(parent[n])] * local[n];
      } else {
        world[n] = local[n];
      }
      done[n] = true;
    };
    for (size_t n = 0; n < N; ++n) solve(n);

    std::map<int, Eigen::Vector3d> result;
    for (size_t n = 0; n < N; ++n) {
      const nlohmann::json& node = m_json["nodes"][n];
      if (!node.contains("mesh")) continue;
      std::vector<Eigen::Affine3d> jointMatrix;
      if (node.contains("skin")) {
        const auto& skin = m_json["skins"][static_cast<size_t>(node["skin"].get<int>())];
        const std::vector<double> ibm = accessor(skin["inverseBindMatrices"]);
        size_t k = 0;
        for (const auto& jn : skin["joints"]) {
          Eigen::Matrix4d m;
          for (int c = 0; c < 16; ++c) m(c % 4, c / 4) = ibm[16 * k + static_cast<size_t>(c)];
          Eigen::Affine3d a;
          a.matrix() = m;
          jointMatrix.push_back(world[static_cast<size_t>(jn.get<int>())] * a);
          ++k;
        }
      }
      const auto& mesh = m_json["meshes"][static_cast<size_t>(node["mesh"].get<int>())];
      for (const auto& prim : mesh["primitives"]) {
        const auto& attr = prim["attributes"];
        const std::vector<double> pos = accessor(attr["POSITION"]);
        std::vector<double> p = pos;
        if (prim.contains("targets"))
          for (size_t k = 0; k < prim["targets"].size(); ++k) {
            const double w = k < W[n].size() ? W[n][k] : 0.0;
            if (w == 0) continue;
            const std::vector<double> d = accessor(prim["targets"][k]["POSITION"]);
            for (size_t i = 0; i < p.size(); ++i) p[i] += w * d[i];
          }
        const std::vector<double> src = accessor(attr["_TH_VERTEX"]);
        std::vector<double> jo, we;
        if (!jointMatrix.empty()) jo = accessor(attr["JOINTS_0"]), we = accessor(attr["WEIGHTS_0"]);
        for (size_t i = 0; i < src.size(); ++i) {
          const Eigen::Vector3d v(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
          Eigen::Vector3d out = Eigen::Vector3d::Zero();
          if (jointMatrix.empty())
            out = world[n] * v;
          else
            for (int c = 0; c < 4; ++c)
              out += we[4 * i + static_cast<size_t>(c)] *
                     (jointMatrix[static_cast<size_t>(jo[4 * i + static_cast<size_t>(c)])] * v);
          result[static_cast<int>(src[i])] = out;
        }
      }
    }
    return result;
  }

 private:
  static Eigen::Vector3d vec3(const nlohmann::json& j) {
    return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
  }
  static int components(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4") return 4;
    if (type == "MAT4") return 16;
    throw std::runtime_error("unsupported accessor type " + type);
  }
  static size_t componentSize(int ct) {
    return ct == 5120 || ct == 5121 ? 1 : ct == 5122 || ct == 5123 ? 2 : 4;
  }
  double read(int ct, size_t at, bool normalized) const {
    if (at + componentSize(ct) > m_bin.size()) throw std::runtime_error("accessor past the buffer");
    const char* p = m_bin.data() + at;
    switch (ct) {
      case 5126: {
        float f;
        std::memcpy(&f, p, 4);
        return f;
      }
      case 5125: {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
      case 5123: {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0 : v;
      }
      case 5121: {
        std::uint8_t v;
        std::memcpy(&v, p, 1);
        return normalized ? v / 255.0 : v;
      }
      case 5122: {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(v / 32767.0, -1.0) : v;
      }
      case 5120: {
        std::int8_t v;
        std::memcpy(&v, p, 1);
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      default:
        throw std::runtime_error("bad componentType");
    }
  }
  static std::string decodeBase64(const std::string& s) {
    std::string out;
    int val = 0, bits = -8;
    for (unsigned char c : s) {
      int d;
      if (c >= 'A' && c <= 'Z')
        d = c - 'A';
      else if (c >= 'a' && c <= 'z')
        d = c - 'a' + 26;
      else if (c >= '0' && c <= '9')
        d = c - '0' + 52;
      else if (c == '+')
        d = 62;
      else if (c == '/')
        d = 63;
      else
        break;
      val = (val << 6) | d;
      bits += 6;
      if (bits >= 0) {
        out.push_back(static_cast<char>((val >> bits) & 0xFF));
        bits -= 8;
      }
    }
    return out;
  }

  nlohmann::json m_json;
  std::string m_bin;
};

}  // namespace th::test
