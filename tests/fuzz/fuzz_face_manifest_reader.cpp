// libFuzzer target: the face manifest (face.json) parses or throws th::InputError — no other
// exception (issue 22: 1e400 escaped as nlohmann's out_of_range.406), no crash, no hang. Its
// parts are resolved against this target's own folder of seed parts when they exist there.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/error.h"
#include "face/face.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const face::FaceManifest m = face::parseFaceManifest(text, "/nonexistent-fuzz/face.json");
    if (m.mesh.empty() || m.fdp.empty() || m.landmarks.empty()) std::abort();
  } catch (const th::InputError&) {
  }
  return 0;
}
