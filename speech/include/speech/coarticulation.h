#pragma once
// Phonemes → mouth FAPs with coarticulation (Cohen & Massaro 1993, "Modeling coarticulation in
// synthetic visual speech"): each phoneme s has, per FAP k, a target T_sk (the low-level FAPs of
// its viseme, faps/high_level.h visemeTable) and a dominance
//     D_sk(t) = α_sk · exp(−θ · τ^c),   τ = max(0, |t − centre_s| − plateau·duration_s),
// with θ = θ_anticipation before the centre and θ_carryOver after it; the mouth is
//     v_k(t) = Σ_s D_sk(t)·T_sk / Σ_s D_sk(t).
// α depends on the phoneme's class and the FAP's group (jaw, vertical lip, lip corners and
// width, protrusion, tongue): bilabials dominate the vertical lip FAPs, labiodentals the lower
// lip, rounded vowels the protrusion and width, other consonants mostly the tongue (their lips
// take the neighbouring vowels' shape). The plateau (a fraction of the duration around the
// centre with τ = 0) lets long phonemes, pauses above all, hold their target.
// Two hard rules follow the blend, as speech requires and viewers notice:
//  * bilabial closure: over a p/b/m (and at least the frame nearest its centre) the jaw and
//    vertical lip FAPs take the bilabial target exactly — the lips close;
//  * silence: inside a pause longer than 200 ms the mouth FAPs fade to the rest target within
//    60 ms of its edges — the mouth closes and stays closed.
// Silence's target (restTarget) is the lips at rest together: the inner lip midpoints moved
// toward each other by about 11 % of MNS0 (FAPs 4/5 and 51/52), since a neutral face may part
// them (the default face does, by 11 % of MNS0); the jaw and the rest stay neutral.
// Units: FAPU counts (faps/fap_table.h); times in seconds.
#include <array>
#include <bitset>

#include "faps/fap_stream.h"
#include "faps/fap_table.h"
#include "speech/phonemes.h"

namespace speech {

struct CoarticulationParams {
  double anticipation = 18.0;  // θ before the centre, 1/s (slower decay: lips anticipate)
  double carryOver = 28.0;     // θ after the centre, 1/s
  double exponent = 1.0;       // c
  double plateau = 0.25;       // half-width of the τ = 0 core, as a fraction of the duration
  double longPause = 0.2;      // s: pauses longer than this close the mouth
  double pauseFade = 0.06;     // s
  // The mouth at time t shows the articulation of t + lead: lips and jaw move before the sound
  // they shape (visible speech leads the acoustic signal); 20 ms puts the cross-correlation
  // peak of mouth opening and loudness at 0 to +20 ms on the five tested languages (bench_say).
  double lead = 0.02;
};

// Silence's target: the lips together at rest (FAPU counts).
const std::array<double, faps::kFapCount>& restTarget();
// The FAPs speech drives (jaw, lips, tongue), and the subset the closure rules set.
const std::bitset<faps::kFapCount>& mouthFaps();
const std::bitset<faps::kFapCount>& closureFaps();

struct MouthFrame {
  std::array<double, faps::kFapCount> values{};  // mouth FAPs only (others 0), FAPU counts
  faps::Viseme viseme;  // the two most dominant visemes and their mix (define = 1)
  double closure = 0;   // 1 where a bilabial closure holds, else 0
  double pause = 0;     // 1 inside a long pause (the mouth closed), fading at its edges
};

class Coarticulator {
 public:
  // `u` must be valid (speech::validate); gaps between phonemes are treated as silence.
  explicit Coarticulator(const Utterance& u, const CoarticulationParams& params = {});
  // The mouth at time t; framePeriod (1/fps) decides which frame is nearest a closure centre.
  MouthFrame at(double t, double framePeriod) const;

 private:
  struct Segment {
    double start, end, centre;
    int viseme;
    PhonemeClass kind;
  };
  std::vector<Segment> m_segments;
  CoarticulationParams m_params;
};

}  // namespace speech
