#include "speech/lip_sync_metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace speech {

std::vector<double> innerLipGap(const faps::FaceRig& rig, int upper, int lower,
                                const std::vector<std::array<double, faps::kFapCount>>& frames) {
  std::vector<double> gap;
  gap.reserve(frames.size());
  faps::MatX3d out;
  for (const auto& values : frames) {
    rig.deform(values, out);
    gap.push_back(std::max(0.0, out(upper, 1) - out(lower, 1)) / rig.fapu.MNS0);
  }
  return gap;
}

std::vector<double> rmsEnvelope(const std::vector<int16_t>& pcm, int rate, double hz,
                                size_t frames) {
  std::vector<double> env(frames, 0.0);
  const double hop = rate / hz;
  for (size_t i = 0; i < frames; ++i) {
    const auto a = static_cast<size_t>(i * hop), b = static_cast<size_t>((i + 1) * hop);
    double sum = 0;
    size_t n = 0;
    for (size_t k = a; k < b && k < pcm.size(); ++k, ++n) sum += double(pcm[k]) * pcm[k];
    env[i] = n ? std::sqrt(sum / n) : 0.0;
  }
  return env;
}

LagResult correlationLag(const std::vector<double>& leader, const std::vector<double>& follower,
                         int maxLag) {
  auto zscore = [](std::vector<double> v) {
    if (v.empty()) return v;
    const double mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    double ss = 0;
    for (double& x : v) {
      x -= mean;
      ss += x * x;
    }
    const double sd = std::sqrt(ss / v.size()) + 1e-12;
    for (double& x : v) x /= sd;
    return v;
  };
  const std::vector<double> a = zscore(leader), b = zscore(follower);
  LagResult best{0, -2.0};
  const int n = static_cast<int>(std::min(a.size(), b.size()));
  for (int lag = -maxLag; lag <= maxLag; ++lag) {
    double c = 0;
    for (int i = 0; i < n; ++i) {
      const int j = i + lag;
      if (j >= 0 && j < n) c += a[static_cast<size_t>(i)] * b[static_cast<size_t>(j)];
    }
    c /= std::max(1, n);
    if (c > best.peak) best = {lag, c};
  }
  return best;
}

}  // namespace speech
