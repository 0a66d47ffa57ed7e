#include "common/gltf_writer.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstring>
#include <limits>

#include "common/atomic_file.h"
#include "common/error.h"

namespace th {

namespace {

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                       (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += k[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

void put32(std::string& s, std::uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);  // GLB is little-endian, as every platform talkinghead builds on
  s.append(b, 4);
}

}  // namespace

const char* gltfAccessorType(int components) {
  switch (components) {
    case 1:
      return "SCALAR";
    case 2:
      return "VEC2";
    case 3:
      return "VEC3";
    case 4:
      return "VEC4";
    case 16:
      return "MAT4";
    default:
      assert(false && "unsupported component count");
      return "SCALAR";
  }
}

GltfBuilder::GltfBuilder() {
  m_json["asset"] = {{"version", "2.0"}, {"generator", "talkinghead export"}};
}

int GltfBuilder::addBufferView(std::span<const std::uint8_t> bytes, int target) {
  while (m_bin.size() % 4) m_bin += '\0';
  nlohmann::json view = {{"buffer", 0}, {"byteOffset", m_bin.size()}, {"byteLength", bytes.size()}};
  if (target) view["target"] = target;
  m_bin.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  m_json["bufferViews"].push_back(view);
  return static_cast<int>(m_json["bufferViews"].size()) - 1;
}

int GltfBuilder::addAccessor(int view, GltfComponent component, int count, const char* type) {
  nlohmann::json a = {
      {"componentType", static_cast<int>(component)}, {"count", count}, {"type", type}};
  if (view >= 0) a["bufferView"] = view;
  m_json["accessors"].push_back(a);
  return static_cast<int>(m_json["accessors"].size()) - 1;
}

int GltfBuilder::addFloatAccessor(std::span<const float> data, int components, bool withMinMax,
                                  int target) {
  assert(components > 0 && data.size() % static_cast<size_t>(components) == 0);
  const int count = static_cast<int>(data.size() / static_cast<size_t>(components));
  const int view = addBufferView(
      {reinterpret_cast<const std::uint8_t*>(data.data()), data.size() * sizeof(float)}, target);
  const int index = addAccessor(view, GltfComponent::Float, count, gltfAccessorType(components));
  if (withMinMax) {
    std::vector<float> lo(static_cast<size_t>(components), std::numeric_limits<float>::max()),
        hi(static_cast<size_t>(components), std::numeric_limits<float>::lowest());
    for (size_t i = 0; i < data.size(); ++i) {
      const size_t c = i % static_cast<size_t>(components);
      lo[c] = std::min(lo[c], data[i]);
      hi[c] = std::max(hi[c], data[i]);
    }
    if (count == 0) std::fill(lo.begin(), lo.end(), 0.0f), std::fill(hi.begin(), hi.end(), 0.0f);
    m_json["accessors"][static_cast<size_t>(index)]["min"] = lo;
    m_json["accessors"][static_cast<size_t>(index)]["max"] = hi;
  }
  return index;
}

int GltfBuilder::addUintAccessor(std::span<const std::uint32_t> data, int components,
                                 GltfComponent component, int target) {
  const int count = static_cast<int>(data.size() / static_cast<size_t>(components));
  std::vector<std::uint8_t> bytes;
  const size_t width = component == GltfComponent::UnsignedByte    ? 1
                       : component == GltfComponent::UnsignedShort ? 2
                                                                   : 4;
  bytes.resize(data.size() * width);
  for (size_t i = 0; i < data.size(); ++i) {
    const std::uint32_t v = data[i];
    std::memcpy(bytes.data() + i * width, &v, width);  // little-endian low bytes
  }
  // Vertex attributes need 4-byte aligned elements (glTF §3.6.2.4): pad VEC4 of bytes is 4.
  const int view = addBufferView(bytes, target);
  return addAccessor(view, component, count, gltfAccessorType(components));
}

int GltfBuilder::addSparseVec3(int count, std::span<const std::uint32_t> indices,
                               std::span<const float> values) {
  assert(values.size() == 3 * indices.size());
  const int index = addAccessor(-1, GltfComponent::Float, count, "VEC3");
  std::array<float, 3> lo{0, 0, 0}, hi{0, 0, 0};  // the implicit zeros count when sparse
  const bool allTouched = indices.size() == static_cast<size_t>(count);
  if (allTouched && !values.empty()) lo = hi = {values[0], values[1], values[2]};
  for (size_t i = 0; i < values.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], values[i]);
    hi[i % 3] = std::max(hi[i % 3], values[i]);
  }
  nlohmann::json& a = m_json["accessors"][static_cast<size_t>(index)];
  a["min"] = lo;
  a["max"] = hi;
  if (!indices.empty()) {
    const bool shortIdx = count <= 65535;
    std::vector<std::uint8_t> idx(indices.size() * (shortIdx ? 2 : 4));
    for (size_t i = 0; i < indices.size(); ++i) {
      const std::uint32_t v = indices[i];
      std::memcpy(idx.data() + i * (shortIdx ? 2 : 4), &v, shortIdx ? 2 : 4);
    }
    const int iv = addBufferView(idx);
    const int vv = addBufferView(
        {reinterpret_cast<const std::uint8_t*>(values.data()), values.size() * sizeof(float)});
    m_json["accessors"][static_cast<size_t>(index)]["sparse"] = {
        {"count", indices.size()},
        {"indices",
         {{"bufferView", iv},
          {"componentType", static_cast<int>(shortIdx ? GltfComponent::UnsignedShort
                                                      : GltfComponent::UnsignedInt)}}},
        {"values", {{"bufferView", vv}}}};
  }
  return index;
}

namespace {
size_t widthOf(GltfComponent c) {
  return c == GltfComponent::Byte || c == GltfComponent::UnsignedByte     ? 1
         : c == GltfComponent::Short || c == GltfComponent::UnsignedShort ? 2
                                                                          : 4;
}
int clampTo(GltfComponent c, int v) {
  switch (c) {
    case GltfComponent::Byte:
      return std::clamp(v, -127, 127);
    case GltfComponent::UnsignedByte:
      return std::clamp(v, 0, 255);
    case GltfComponent::Short:
      return std::clamp(v, -32767, 32767);
    case GltfComponent::UnsignedShort:
      return std::clamp(v, 0, 65535);
    default:
      return v;
  }
}
}  // namespace

int GltfBuilder::addIntAccessor(std::span<const int> data, int components, GltfComponent component,
                                bool normalized, bool withMinMax, int target) {
  const size_t w = widthOf(component), comps = static_cast<size_t>(components);
  const size_t stride = (w * comps + 3) / 4 * 4;
  const size_t count = data.size() / comps;
  std::vector<std::uint8_t> bytes(count * stride, 0);
  std::vector<int> lo(comps, std::numeric_limits<int>::max()),
      hi(comps, std::numeric_limits<int>::min());
  for (size_t i = 0; i < count; ++i)
    for (size_t c = 0; c < comps; ++c) {
      const int v = clampTo(component, data[i * comps + c]);
      lo[c] = std::min(lo[c], v);
      hi[c] = std::max(hi[c], v);
      std::memcpy(bytes.data() + i * stride + c * w, &v, w);  // little-endian low bytes
    }
  const int view = addBufferView(bytes, target);
  if (stride != w * comps) m_json["bufferViews"][static_cast<size_t>(view)]["byteStride"] = stride;
  const int index =
      addAccessor(view, component, static_cast<int>(count), gltfAccessorType(components));
  nlohmann::json& a = m_json["accessors"][static_cast<size_t>(index)];
  if (normalized) a["normalized"] = true;
  if (withMinMax) {
    a["min"] = lo;
    a["max"] = hi;
  }
  return index;
}

int GltfBuilder::addSparseIntVec3(int count, std::span<const std::uint32_t> indices,
                                  std::span<const int> values, GltfComponent component,
                                  bool normalized) {
  const int index = addAccessor(-1, component, count, "VEC3");
  nlohmann::json& a = m_json["accessors"][static_cast<size_t>(index)];
  if (normalized) a["normalized"] = true;
  std::array<int, 3> lo{0, 0, 0}, hi{0, 0, 0};  // the implicit zeros count when sparse
  if (indices.size() == static_cast<size_t>(count) && !values.empty())
    lo = hi = {clampTo(component, values[0]), clampTo(component, values[1]),
               clampTo(component, values[2])};
  for (size_t i = 0; i < values.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], clampTo(component, values[i]));
    hi[i % 3] = std::max(hi[i % 3], clampTo(component, values[i]));
  }
  a["min"] = lo;
  a["max"] = hi;
  if (indices.empty()) return index;
  const size_t w = widthOf(component);
  std::vector<std::uint8_t> idx(indices.size() * (count <= 65535 ? 2 : 4));
  const bool shortIdx = count <= 65535;
  for (size_t i = 0; i < indices.size(); ++i)
    std::memcpy(idx.data() + i * (shortIdx ? 2 : 4), &indices[i], shortIdx ? 2 : 4);
  std::vector<std::uint8_t> val(values.size() * w);
  for (size_t i = 0; i < values.size(); ++i) {
    const int v = clampTo(component, values[i]);
    std::memcpy(val.data() + i * w, &v, w);
  }
  const int iv = addBufferView(idx);
  const int vv = addBufferView(val);
  m_json["accessors"][static_cast<size_t>(index)]["sparse"] = {
      {"count", indices.size()},
      {"indices",
       {{"bufferView", iv},
        {"componentType",
         static_cast<int>(shortIdx ? GltfComponent::UnsignedShort : GltfComponent::UnsignedInt)}}},
      {"values", {{"bufferView", vv}}}};
  return index;
}

int GltfBuilder::addPngImage(std::span<const std::uint8_t> png, const std::string& name) {
  const int view = addBufferView(png);
  m_json["images"].push_back({{"bufferView", view}, {"mimeType", "image/png"}, {"name", name}});
  return static_cast<int>(m_json["images"].size()) - 1;
}

void GltfBuilder::finish(nlohmann::json& j) const {
  std::string padded = m_bin;
  while (padded.size() % 4) padded += '\0';
  if (!padded.empty()) j["buffers"] = nlohmann::json::array({{{"byteLength", padded.size()}}});
}

std::string GltfBuilder::glb() const {
  nlohmann::json j = m_json;
  finish(j);
  std::string text = j.dump();
  while (text.size() % 4) text += ' ';
  std::string bin = m_bin;
  while (bin.size() % 4) bin += '\0';
  std::string file = "glTF";
  put32(file, 2);
  const size_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size());
  put32(file, static_cast<std::uint32_t>(total));
  put32(file, static_cast<std::uint32_t>(text.size()));
  file += "JSON";
  file += text;
  if (!bin.empty()) {
    put32(file, static_cast<std::uint32_t>(bin.size()));
    file += std::string("BIN\0", 4);
    file += bin;
  }
  return file;
}

std::string GltfBuilder::gltfText() const {
  nlohmann::json j = m_json;
  finish(j);
  if (!m_bin.empty()) {
    std::string bin = m_bin;
    while (bin.size() % 4) bin += '\0';
    j["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(bin);
  }
  return j.dump(1);
}

void GltfBuilder::write(const std::filesystem::path& path) const {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".glb")
    writeFileAtomically(path, glb());
  else if (ext == ".gltf")
    writeFileAtomically(path, gltfText());
  else
    throw InputError(path.string(), 0, "the output must end in .glb or .gltf", "--out");
}

}  // namespace th
