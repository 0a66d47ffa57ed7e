#include "cli_values.h"

#include <algorithm>
#include <cstdio>

#include "common/error.h"
#include "common/text_lines.h"

namespace app {

std::pair<int, int> parseSize(const std::string& spec, const std::string& option) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(spec.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w < 16 || h < 16 || w > 8192 || h > 8192)
    throw th::InputError(option, 0, "expected WxH with 16 ≤ W, H ≤ 8192, got '" + spec + "'");
  return {w, h};
}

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
