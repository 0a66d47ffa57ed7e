// libFuzzer target: an edit script (EDITS.json) decodes into typed actions or throws
// th::InputError — no other exception, no crash, no hang — and what it accepts keeps the
// decoder's promises (one place target, indices that fit int, finite numbers in range).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/error.h"
#include "edit_script.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    for (const app::EditAction& a : app::parseEditScript(text, "fuzz/edits.json")) {
      using K = app::EditActionKind;
      if (a.kind == K::Place &&
          int(a.vertex.has_value()) + int(a.position.has_value()) + int(a.pixel.has_value()) != 1)
        std::abort();
      if (a.kind == K::Drag && (!a.vertex || a.delta.has_value() == a.pixels.has_value()))
        std::abort();
      if (a.vertex && *a.vertex < 0) std::abort();
      if (a.position && !a.position->allFinite()) std::abort();
      if (a.zoom && !(*a.zoom >= 0.2 && *a.zoom <= 20)) std::abort();
      if (a.pitch && !(std::abs(*a.pitch) <= 89)) std::abort();
      if (a.yaw && !std::isfinite(*a.yaw)) std::abort();
    }
  } catch (const th::InputError&) {
  }
  return 0;
}
