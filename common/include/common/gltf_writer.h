#pragma once
// A small glTF 2.0 document builder (Khronos glTF 2.0 §3.6 buffers/accessors, §4.4 GLB): the
// JSON as nlohmann::json plus one binary buffer, with helpers that append typed data as buffer
// views and accessors (min/max filled where the spec requires them), sparse accessors, and the
// two containers: GLB (JSON chunk + BIN chunk) and .gltf (the buffer as a base64 data: URI).
// Knows nothing about faces or MPEG-4; app/gltf_export.h maps a face onto it.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

namespace th {

// glTF componentType values.
enum class GltfComponent : int {
  Byte = 5120,
  UnsignedByte = 5121,
  Short = 5122,
  UnsignedShort = 5123,
  UnsignedInt = 5125,
  Float = 5126,
};

class GltfBuilder {
 public:
  GltfBuilder();

  nlohmann::json& json() { return m_json; }
  const nlohmann::json& json() const { return m_json; }
  const std::string& bin() const { return m_bin; }

  // Appends raw bytes (4-byte aligned) as a buffer view; returns its index. `target` 0 = none,
  // 34962 ARRAY_BUFFER, 34963 ELEMENT_ARRAY_BUFFER.
  int addBufferView(std::span<const std::uint8_t> bytes, int target = 0);
  // Float accessor of `count` elements of `components` (1, 2, 3, 4 or 16) → SCALAR … MAT4.
  // withMinMax: per-component min/max (required for POSITION and animation inputs).
  int addFloatAccessor(std::span<const float> data, int components, bool withMinMax,
                       int target = 0);
  // Unsigned integer accessor (indices, JOINTS_0): component UnsignedByte/Short/Int.
  int addUintAccessor(std::span<const std::uint32_t> data, int components, GltfComponent component,
                      int target = 0);
  // VEC3 float accessor of `count` elements that are zero except at `indices` (ascending), given
  // as a sparse accessor with no base buffer view (glTF §3.6.2.3: the base is all zeros).
  // `min`/`max` are over all `count` elements. count = 0 entries → an all-zero accessor.
  int addSparseVec3(int count, std::span<const std::uint32_t> indices,
                    std::span<const float> values);

  // Integer vertex attribute (KHR_mesh_quantization §"Extending Mesh Attributes"): `components`
  // values per element of component Byte/Short/UnsignedByte/UnsignedShort, each element padded
  // to a multiple of 4 bytes (byteStride) as vertex attributes require. withMinMax: integer
  // min/max (POSITION). Values are clamped to the component's range.
  int addIntAccessor(std::span<const int> data, int components, GltfComponent component,
                     bool normalized, bool withMinMax, int target = 34962);
  // As addSparseVec3 with the values stored as `component` integers (quantized morph targets).
  int addSparseIntVec3(int count, std::span<const std::uint32_t> indices,
                       std::span<const int> values, GltfComponent component, bool normalized);

  // Appends an image (PNG bytes) as a buffer view and an `images` entry; returns the image index.
  int addPngImage(std::span<const std::uint8_t> png, const std::string& name);

  // Serialises: GLB container (JSON chunk space-padded, BIN chunk zero-padded) or .gltf text
  // with the buffer as a data: URI (no side-car files).
  std::string glb() const;
  std::string gltfText() const;
  // By extension: .glb → glb(), .gltf → gltfText(); written atomically (atomic_file.h). Throws
  // InputError naming the path for any other extension.
  void write(const std::filesystem::path& path) const;

 private:
  int addAccessor(int view, GltfComponent component, int count, const char* type);
  void finish(nlohmann::json& j) const;

  nlohmann::json m_json;
  std::string m_bin;
};

// The accessor "type" for a component count (1 → SCALAR, 2 → VEC2, …, 16 → MAT4).
const char* gltfAccessorType(int components);

}  // namespace th
