#pragma once
// Line-oriented text helpers shared by the OBJ and FAP readers.
// Lines are split on LF; a trailing CR is stripped (CRLF files); TAB counts as a space.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace th {

struct TextLine {
  int number = 0;         // 1-based line number in the file
  std::string_view text;  // without the line terminator (and without a trailing CR)
};

// Splits text into lines. The views point into `text`, which must outlive them.
std::vector<TextLine> splitLines(std::string_view text);

// Splits on runs of spaces and TABs (and stray CR / form feed / vertical tab).
std::vector<std::string_view> splitTokens(std::string_view line);

// Strict number parsing: the whole token must be consumed. Rejects NaN and infinities.
std::optional<double> parseFiniteDouble(std::string_view token);
// Accepts optional sign and digits only; rejects overflow of int64.
std::optional<long long> parseInteger(std::string_view token);

// Trims leading/trailing whitespace.
std::string_view trim(std::string_view s);

}  // namespace th
