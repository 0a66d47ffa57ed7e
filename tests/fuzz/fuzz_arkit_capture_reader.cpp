// libFuzzer target: the ARKit capture reader (Live Link Face CSV or JSON lines, app/
// arkit_capture.h) parses or throws th::InputError; a parsed capture has increasing times and
// weights in [0, 1], and its FAP stream has finite values.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "arkit_capture.h"
#include "common/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const app::ArkitCapture c = app::parseArkitCapture(text, "fuzz.csv");
    for (size_t i = 1; i < c.times.size(); ++i)
      if (!(c.times[i] > c.times[i - 1])) std::abort();
    for (const auto& w : c.weights)
      for (double x : w)
        if (!(x >= 0 && x <= 1)) std::abort();
    const faps::FapStream s = app::arkitToFap(c, 0, "fuzz.csv");
    for (const auto& f : s.frames)
      for (double v : f.values)
        if (!std::isfinite(v)) std::abort();
  } catch (const th::InputError&) {
  }
  return 0;
}
