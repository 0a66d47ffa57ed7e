#pragma once
// A minimal static parallel-for over [0, n) on std::thread. Used instead of OpenMP because
// OpenMP's spinning idle threads compete with OpenBLAS's threads inside CHOLMOD (measured: 3×
// slower solves on 2 cores).
#include <algorithm>
#include <thread>
#include <vector>

namespace calibrate {

template <class Fn>
void parallelFor(long long n, Fn&& fn) {
  const long long threads = std::clamp<long long>(std::thread::hardware_concurrency(), 1, 16);
  if (n < 64 || threads == 1) {
    for (long long i = 0; i < n; ++i) fn(i);
    return;
  }
  std::vector<std::thread> pool;
  for (long long t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (long long i = t; i < n; i += threads) fn(i);  // interleaved: balances uneven rows
    });
  for (auto& th : pool) th.join();
}

}  // namespace calibrate
