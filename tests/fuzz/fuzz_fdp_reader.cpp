// libFuzzer target: the xfdp reader parses or throws th::InputError; a parsed FDP round-trips.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/error.h"
#include "faps/fdp.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const faps::Fdp fdp = faps::parseFdp(text, "fuzz.fdp", 64);
    const faps::Fdp again = faps::parseFdp(faps::formatFdp(fdp), "again.fdp", 64);
    if (!(again == fdp)) std::abort();
  } catch (const th::InputError&) {
  }
  return 0;
}
