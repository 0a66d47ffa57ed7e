#include "speech/liveliness.h"

#include <algorithm>
#include <cmath>

#include "faps/high_level.h"

namespace speech {

namespace {

// SplitMix64: a small, portable generator (std::uniform_real_distribution differs between
// standard libraries; a seed must give the same stream everywhere).
struct Random {
  uint64_t state;
  double uniform() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
  }
};

constexpr double kPi = 3.14159265358979323846;
constexpr double kBlinkHalf = 0.075;  // s: 150 ms blinks
// Closed (0..1) at time x from the blink's centre: 50 ms closing, 40 ms shut (so at 25 fps a
// frame always sees the eye shut), 60 ms opening; smoothstep ramps.
double blinkClosure(double x) {
  auto smooth = [](double u) { return u * u * (3 - 2 * u); };
  const double t = x + kBlinkHalf;  // from the blink's start
  if (t <= 0 || t >= 0.15) return 0;
  if (t < 0.05) return smooth(t / 0.05);
  if (t <= 0.09) return 1;
  return smooth((0.15 - t) / 0.06);
}

double pulse(double t, double centre, double sigma) {
  const double x = (t - centre) / sigma;
  return std::exp(-0.5 * x * x);
}

}  // namespace

Liveliness::Liveliness(const Utterance& u, const LivelinessOptions& options) : m_options(options) {
  Random rng{options.seed};
  for (double& p : m_phases) p = 2 * kPi * rng.uniform();
  if (options.blinks)
    for (double t = 0.6 + 1.4 * rng.uniform(); t + kBlinkHalf < u.duration;
         t += 2.0 + 3.5 * rng.uniform())
      m_blinks.push_back(t);
  double lastNod = -1e9;
  for (const Word& w : u.words)
    if (w.stressed && w.start - lastNod >= 0.6) {
      m_nods.push_back(w.start + 0.08);
      lastNod = w.start;
    }
  // Phrase ends: the start of a pause of ≥ 150 ms that follows speech.
  bool spoke = false;
  double pauseStart = -1;
  for (const TimedPhoneme& p : u.phonemes) {
    if (p.kind != PhonemeClass::Silence) {
      spoke = true;
      pauseStart = -1;
      continue;
    }
    if (pauseStart < 0) pauseStart = p.start;  // adjacent pauses are one
    if (spoke && p.end - pauseStart >= 0.15) {
      m_phraseEnds.push_back(pauseStart);
      m_phraseSigns.push_back(rng.uniform() < 0.5 ? -1.0 : 1.0);
      spoke = false;
    }
  }
}

void Liveliness::apply(double t, const MouthFrame& mouth,
                       std::array<double, faps::kFapCount>& v) const {
  auto at = [&v](int fap) -> double& { return v[static_cast<size_t>(fap - 1)]; };
  // Blinks: the nearest centre decides (they are ≥ 2 s apart).
  if (!m_blinks.empty()) {
    const auto it = std::lower_bound(m_blinks.begin(), m_blinks.end(), t - kBlinkHalf);
    if (it != m_blinks.end() && std::abs(t - *it) <= kBlinkHalf) {
      const double c = blinkClosure(t - *it);
      at(19) += 1024.0 * c;
      at(20) += 1024.0 * c;
      at(21) += 150.0 * c;
      at(22) += 150.0 * c;
    }
  }
  if (m_options.headMotion) {
    double pitch = 0, yaw = 0, roll = 0;
    for (double c : m_nods)
      if (std::abs(t - c) < 0.6) pitch += 2100.0 * pulse(t, c, 0.12);
    for (size_t i = 0; i < m_phraseEnds.size(); ++i) {
      const double c = m_phraseEnds[i] + 0.15;
      if (std::abs(t - c) < 1.0) {
        const double p = pulse(t, c, 0.22);
        pitch += 1200.0 * p;
        roll += 900.0 * m_phraseSigns[i] * p;
      }
    }
    // Drift: periods of about 7, 4.3 and 5.9 s.
    yaw += 900.0 * std::sin(0.9 * t + m_phases[0]) + 350.0 * std::sin(1.46 * t + m_phases[1]);
    pitch += 400.0 * std::sin(1.07 * t + m_phases[2]) + 200.0 * std::sin(1.7 * t + m_phases[3]);
    roll += 300.0 * std::sin(0.77 * t + m_phases[4]) + 120.0 * std::sin(1.31 * t + m_phases[5]);
    at(48) += pitch;
    at(49) += yaw;
    at(50) += roll;
  }
  if (m_options.expression > 0 && m_options.intensity > 0) {
    const auto& row = faps::expressionTable(m_options.expression);
    const double keepClosed = std::max(mouth.closure, mouth.pause);
    for (size_t k = 2; k < row.size(); ++k) {
      double add = m_options.intensity * row[k];
      if (closureFaps()[k]) add *= 1.0 - keepClosed;
      if (!mouthFaps()[k] || add * v[k] <= 0) {
        v[k] += add;  // elsewhere, or pulling the other way: the two add
        continue;
      }
      // The mouth is already moving the same way: the larger of the two, plus a quarter of the
      // smaller, so a surprised /a/ does not open the jaw by both amounts at once.
      const double big = std::max(std::abs(add), std::abs(v[k])),
                   small = std::min(std::abs(add), std::abs(v[k]));
      v[k] = std::copysign(big + 0.25 * small, add);
    }
  }
}

}  // namespace speech
