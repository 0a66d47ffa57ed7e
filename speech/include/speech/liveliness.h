#pragma once
// What keeps a talking head from looking like a puppet, added to the mouth (coarticulation.h):
//  * blinks: seeded, 2–5.5 s apart (mean ≈ 3.8 s, within the 2–10 s of adult blink rates
//    while speaking), 150 ms each (raised cosine), both upper lids (FAPs 19, 20) down by a
//    full IRISD0 (1024 IRISD) and the lower lids (21, 22) up a little;
//  * head motion: a small nod (FAP 48, head pitch, ≈ 1.2° peak) at the onset of stressed words
//    (at most one per 0.6 s), a settle and tilt at phrase ends (pauses after speech), and a
//    slow drift (two incommensurate sines per axis) — all in AU (1e-5 rad);
//  * an expression (faps/high_level.h expressionTable) at an intensity, added to every FAP
//    except where the mouth's closure rules hold: over a bilabial closure or a long pause its
//    jaw and vertical lip part is faded out, so expressions never open a closed mouth.
// Deterministic: the same seed and utterance give the same values.
#include <array>
#include <cstdint>
#include <vector>

#include "faps/fap_table.h"
#include "speech/coarticulation.h"
#include "speech/phonemes.h"

namespace speech {

struct LivelinessOptions {
  uint64_t seed = 1;
  bool blinks = true;
  bool headMotion = true;
  int expression = 0;      // 0 none, 1..6 (faps/high_level.h)
  double intensity = 0.0;  // 0..1
};

class Liveliness {
 public:
  Liveliness(const Utterance& u, const LivelinessOptions& options);
  // Adds blinks, head motion and the expression at time t to `values` (FAPU counts / AU).
  void apply(double t, const MouthFrame& mouth, std::array<double, faps::kFapCount>& values) const;
  const std::vector<double>& blinkTimes() const { return m_blinks; }

 private:
  LivelinessOptions m_options;
  std::vector<double> m_blinks;       // centres, s
  std::vector<double> m_nods;         // centres, s
  std::vector<double> m_phraseEnds;   // s
  std::vector<double> m_phraseSigns;  // ±1 per phrase end (tilt direction)
  std::array<double, 6> m_phases{};
};

}  // namespace speech
