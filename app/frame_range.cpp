#include "frame_range.h"

#include <algorithm>

#include "common/error.h"
#include "common/text_lines.h"

namespace app {

std::pair<int, int> parseFrameRange(const std::string& spec, int count) {
  int first = 0, last = count - 1;
  if (!spec.empty()) {
    const auto colon = spec.find(':');
    if (colon == std::string::npos)
      throw th::InputError("--frames", 0, "expected A:B, got '" + spec + "'");
    auto parse = [&](std::string_view s, int fallback) {
      if (s.empty()) return fallback;
      auto v = th::parseInteger(s);
      if (!v || *v < 0)
        throw th::InputError("--frames", 0, "'" + std::string(s) + "' is not a frame index");
      return static_cast<int>(std::min<long long>(*v, 1 << 30));
    };
    first = parse(std::string_view(spec).substr(0, colon), 0);
    last = std::min(parse(std::string_view(spec).substr(colon + 1), count - 1), count - 1);
  }
  if (count <= 0 || first > last)
    throw th::InputError(
        "--frames", 0,
        "range '" + spec + "' selects no frames (stream has " + std::to_string(count) + ")");
  return {first, last};
}

}  // namespace app
