#include "speech/coarticulation.h"

#include <algorithm>
#include <cmath>

#include "faps/high_level.h"

namespace speech {

namespace {

enum Group { kJaw, kLipVertical, kLipWidth, kProtrusion, kTongue, kGroups };

// FAP number → group (-1: not a mouth FAP).
int groupOf(int fap) {
  switch (fap) {
    case 3:
    case 14:
    case 15:
      return kJaw;
    case 4:
    case 5:
    case 8:
    case 9:
    case 10:
    case 11:
    case 51:
    case 52:
    case 55:
    case 56:
    case 57:
    case 58:
      return kLipVertical;
    case 6:
    case 7:
    case 12:
    case 13:
    case 53:
    case 54:
    case 59:
    case 60:
      return kLipWidth;
    case 16:
    case 17:
      return kProtrusion;
    case 43:
    case 44:
    case 45:
    case 46:
    case 47:
      return kTongue;
    default:
      return -1;
  }
}

// α per class (rows, PhonemeClass order) and group (columns).
constexpr double kAlpha[6][kGroups] = {
    // jaw  lipV  width prot  tongue
    {1.0, 1.0, 1.0, 1.0, 1.0},     // Silence
    {1.5, 3.0, 0.8, 0.6, 0.3},     // Bilabial
    {1.0, 2.5, 0.6, 0.6, 0.3},     // Labiodental
    {0.7, 0.35, 0.35, 0.35, 2.0},  // Consonant
    {1.0, 1.0, 1.0, 0.8, 0.6},     // Vowel
    {1.0, 1.0, 1.6, 1.8, 0.6},     // RoundedVowel
};

std::bitset<faps::kFapCount> makeSet(bool closureOnly) {
  std::bitset<faps::kFapCount> s;
  for (int n = 1; n <= faps::kFapCount; ++n) {
    const int g = groupOf(n);
    if (g >= 0 && (!closureOnly || g == kJaw || g == kLipVertical))
      s.set(static_cast<size_t>(n - 1));
  }
  return s;
}

}  // namespace

const std::array<double, faps::kFapCount>& restTarget() {
  static const std::array<double, faps::kFapCount> rest = [] {
    std::array<double, faps::kFapCount> r{};
    r[3] = 50;   // FAP 4 lower_t_midlip
    r[4] = 60;   // FAP 5 raise_b_midlip
    r[50] = 50;  // FAP 51 lower_t_midlip_o
    r[51] = 60;  // FAP 52 raise_b_midlip_o
    return r;
  }();
  return rest;
}

const std::bitset<faps::kFapCount>& mouthFaps() {
  static const auto s = makeSet(false);
  return s;
}
const std::bitset<faps::kFapCount>& closureFaps() {
  static const auto s = makeSet(true);
  return s;
}

Coarticulator::Coarticulator(const Utterance& u, const CoarticulationParams& params)
    : m_params(params) {
  double t = 0;
  // Adjacent pauses (espeak-ng's `_:` then `_`, gaps) are one pause: its length decides.
  auto add = [&](double a, double b, int viseme, PhonemeClass kind) {
    if (b <= a + 1e-9) return;
    if (kind == PhonemeClass::Silence && !m_segments.empty() &&
        m_segments.back().kind == PhonemeClass::Silence) {
      m_segments.back().end = b;
      m_segments.back().centre = 0.5 * (m_segments.back().start + b);
      return;
    }
    m_segments.push_back({a, b, 0.5 * (a + b), viseme, kind});
  };
  for (const TimedPhoneme& p : u.phonemes) {
    add(t, p.start, 0, PhonemeClass::Silence);
    add(p.start, p.end, p.viseme, p.kind);
    t = std::max(t, p.end);
  }
  add(t, u.duration, 0, PhonemeClass::Silence);
}

MouthFrame Coarticulator::at(double time, double framePeriod) const {
  MouthFrame out;
  const double t = time + m_params.lead;
  if (m_segments.empty()) return out;
  // Segments whose dominance matters: those within 1.5 s (exp(−18·1.5) ≈ 2e-12).
  constexpr double kReach = 1.5;
  const auto lo = std::lower_bound(m_segments.begin(), m_segments.end(), t - kReach,
                                   [](const Segment& s, double v) { return s.end < v; });
  std::array<double, faps::kFapCount> num{}, den{};
  std::array<double, 15> perViseme{};
  for (auto it = lo; it != m_segments.end() && it->start <= t + kReach; ++it) {
    const Segment& s = *it;
    const double d = s.end - s.start;
    const double tau = std::max(0.0, std::abs(t - s.centre) - m_params.plateau * d);
    const double theta = t < s.centre ? m_params.anticipation : m_params.carryOver;
    const double decay = std::exp(-theta * std::pow(tau, m_params.exponent));
    const auto& target =
        s.kind == PhonemeClass::Silence ? restTarget() : faps::visemeTable(s.viseme);
    const double* alpha = kAlpha[static_cast<int>(s.kind)];
    for (int n = 1; n <= faps::kFapCount; ++n) {
      const int g = groupOf(n);
      if (g < 0) continue;
      const double dk = alpha[g] * decay;
      num[static_cast<size_t>(n - 1)] += dk * target[static_cast<size_t>(n - 1)];
      den[static_cast<size_t>(n - 1)] += dk;
    }
    // FAP 1: the two visemes of most lip dominance (silence counts as viseme 0).
    perViseme[static_cast<size_t>(s.viseme)] += alpha[kLipVertical] * decay;
    if (s.kind == PhonemeClass::Bilabial &&
        ((t >= s.start && t <= s.end) || std::abs(t - s.centre) <= 0.5 * framePeriod + 1e-9))
      out.closure = 1.0;
    if (s.kind == PhonemeClass::Silence && d > m_params.longPause && t >= s.start && t <= s.end) {
      const double edge = std::min(t - s.start, s.end - t);
      out.pause = std::max(out.pause, std::clamp(edge / m_params.pauseFade, 0.0, 1.0));
    }
  }
  const auto& bilabial = faps::visemeTable(1);
  for (int n = 1; n <= faps::kFapCount; ++n) {
    const size_t k = static_cast<size_t>(n - 1);
    if (!mouthFaps()[k] || den[k] <= 0) continue;
    double v = num[k] / den[k];
    if (out.closure > 0 && closureFaps()[k]) v = bilabial[k];
    v = (1.0 - out.pause) * v + out.pause * restTarget()[k];
    out.values[k] = v;
  }
  int best = 0, second = 0;
  for (int v = 1; v < 15; ++v)
    if (perViseme[static_cast<size_t>(v)] > perViseme[static_cast<size_t>(best)]) best = v;
  second = best == 0 ? 1 : 0;
  for (int v = 0; v < 15; ++v)
    if (v != best && perViseme[static_cast<size_t>(v)] > perViseme[static_cast<size_t>(second)])
      second = v;
  const double d1 = perViseme[static_cast<size_t>(best)],
               d2 = perViseme[static_cast<size_t>(second)];
  out.viseme.select1 = best;
  out.viseme.select2 = d2 > 0 ? second : best;
  out.viseme.blend = d1 + d2 > 0 ? static_cast<int>(std::lround(63.0 * d1 / (d1 + d2))) : 63;
  out.viseme.define = 1;
  if (out.pause >= 1.0) out.viseme = {0, 0, 63, 1};
  return out;
}

}  // namespace speech
