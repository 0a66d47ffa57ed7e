#pragma once
// `--frames A:B` (inclusive, 0-based stream frame indices; either side may be omitted).
#include <string>
#include <utility>

namespace app {
// Returns [first, last] clipped to [0, count-1]; throws th::InputError on a malformed or empty
// range.
std::pair<int, int> parseFrameRange(const std::string& spec, int count);
}  // namespace app
