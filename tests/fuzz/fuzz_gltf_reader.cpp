// libFuzzer target: the glTF reader (JSON or GLB bytes, no side-car files) parses or throws
// th::InputError; what it returns has faces in range, UVs per vertex when present, finite values.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "common/error.h"
#include "common/gltf_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const th::Mesh mesh = th::parseGltf(bytes, "fuzz.gltf");
    if (mesh.F.rows() == 0 || mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.vertexCount())
      std::abort();
    if (!mesh.V.allFinite() || !mesh.UV.allFinite()) std::abort();
    if (mesh.UV.rows() > 0 && (mesh.UV.rows() != mesh.V.rows() || mesh.FUV != mesh.F)) std::abort();
  } catch (const th::InputError&) {
  }
  return 0;
}
