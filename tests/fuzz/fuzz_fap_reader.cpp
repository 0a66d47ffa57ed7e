// libFuzzer target: the .fap reader must either parse or throw th::InputError — never crash,
// hang or read out of bounds — and whatever it parses must survive a write/read round trip.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/error.h"
#include "faps/fap_stream.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (bool lenient : {false, true}) {
    faps::FapReadOptions options;
    options.allowFractional = lenient;
    options.allowFrameCountMismatch = lenient;
    try {
      const faps::FapStream stream = faps::parseFap(text, "fuzz.fap", options);
      const faps::FapStream again = faps::parseFap(faps::formatFap(stream), "again.fap", options);
      if (again.frames.size() != stream.frames.size()) std::abort();
      for (size_t i = 0; i < stream.frames.size(); ++i)
        if (again.frames[i].values != stream.frames[i].values ||
            again.frames[i].mask != stream.frames[i].mask)
          std::abort();
      (void)faps::resolveFrames(stream);
    } catch (const th::InputError&) {
    }
  }
  return 0;
}
