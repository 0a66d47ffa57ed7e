// libFuzzer target: the OBJ reader parses or throws th::InputError; output indices are in range.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/error.h"
#include "common/obj_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const th::Mesh mesh = th::parseObj(text, "fuzz.obj");
    if (mesh.F.size() > 0 && (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.vertexCount()))
      std::abort();
    if (mesh.hasUV() && (mesh.FUV.minCoeff() < 0 || mesh.FUV.maxCoeff() >= mesh.UV.rows()))
      std::abort();
  } catch (const th::InputError&) {
  }
  return 0;
}
