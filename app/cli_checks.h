#pragma once
// Validators for the numeric command-line options. CLI11's Range compares with < and >, so a
// NaN (`--strength nan`) passes it; every numeric option of talkinghead is checked with
// FiniteRange instead, before any work starts: finite and within [lo, hi], else a usage error
// (exit 2) naming the option.
#include <CLI/CLI.hpp>
#include <cmath>
#include <sstream>
#include <string>

namespace app {

inline CLI::Validator FiniteRange(double lo, double hi) {
  std::ostringstream desc;
  desc << "FINITE in [" << lo << " - " << hi << "]";
  return CLI::Validator(
      [lo, hi](std::string& input) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(input, v)) return "'" + input + "' is not a number";
        if (!std::isfinite(v)) return "'" + input + "' is not a finite number";
        if (v < lo || v > hi) {
          std::ostringstream out;
          out << "value " << input << " is not in [" << lo << ", " << hi << "]";
          return out.str();
        }
        return {};
      },
      desc.str());
}

}  // namespace app
