#pragma once
// Wall-clock stage timing for reports and benchmarks (steady clock, seconds).
#include <chrono>

namespace th {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace th
