#pragma once
// Measures of lip synchronisation, shared by the tests and bench_say:
//  * the inner-lip gap of a deformed face: how far FP 2.2 (upper inner lip midpoint) is above
//    FP 2.3 (lower) along the face's vertical (y, the axis FAPs 4/5 move them on), as a fraction
//    of MNS0, 0 when the lips touch or press — the vertical part, since the two points need not
//    lie on one vertical line (on the default face they are 0.36 units apart sideways);
//  * the audio's RMS envelope at a frame rate;
//  * the lag of the cross-correlation peak between two such curves (ITU-R BT.1359 puts the
//    detectability of lip-sync errors at +45 ms audio first / −125 ms video first).
#include <array>
#include <cstdint>
#include <vector>

#include "faps/face_rig.h"
#include "faps/fap_table.h"

namespace speech {

// One value per frame of low-level FAP values; upper/lower are the FP 2.2 / 2.3 vertices.
std::vector<double> innerLipGap(const faps::FaceRig& rig, int upper, int lower,
                                const std::vector<std::array<double, faps::kFapCount>>& frames);

// RMS of mono samples over windows of rate / hz samples; `frames` values (zeros past the end).
std::vector<double> rmsEnvelope(const std::vector<int16_t>& pcm, int rate, double hz,
                                size_t frames);

struct LagResult {
  int lag = 0;      // frames; positive: `follower` comes after `leader`
  double peak = 0;  // normalised cross-correlation at that lag (−1..1)
};
// The lag in [−maxLag, maxLag] maximising the correlation of the z-scored curves.
LagResult correlationLag(const std::vector<double>& leader, const std::vector<double>& follower,
                         int maxLag);

}  // namespace speech
