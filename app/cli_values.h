#pragma once
// The values the commands take on the command line, one parser each: `--size WxH` and
// `--frames A:B` (inclusive, 0-based stream frame indices; either side may be omitted).
// Errors are th::InputError naming the option.
#include <string>
#include <utility>

namespace app {

// W and H in 16..8192 ("x" or "X" between them, nothing after).
std::pair<int, int> parseSize(const std::string& spec, const std::string& option = "--size");

// Returns [first, last] clipped to [0, count-1]; throws on a malformed or empty range.
std::pair<int, int> parseFrameRange(const std::string& spec, int count);

}  // namespace app
