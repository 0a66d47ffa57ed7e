// The ARKit-52 table (arkit.h). FAP values in FAPU counts (AU = 1e-5 rad for FAPs 23–26).
// Magnitudes: lids in IRISD (1024 = the whole lid opening |3.1.y − 3.3.y|), lips/jaw in MNS/MW,
// brows in ENS, as the viseme and expression tables of high_level.cpp.
#include "faps/arkit.h"

#include <algorithm>
#include <cmath>

namespace faps {
namespace {

constexpr double kYaw = kArkitEyeYaw * 1e5;      // AU
constexpr double kPitch = kArkitEyePitch * 1e5;  // AU

const std::vector<ArkitShape>& table() {
  static const std::vector<ArkitShape> t = {
      // Eyes (left = the subject's left = MPEG-4 l).
      {"eyeBlinkLeft",
       "AU45",
       "the upper lid drops the whole opening (1024 IRISD, 3.1 onto 3.3) and the lower lid "
       "rises a fifth of it, the closed eye of the project's demo blink (demo_stream.cpp)",
       {{19, 1024}, {21, 200}}},
      {"eyeLookDownLeft",
       "AU64",
       "left eyeball pitched down 25° (FAP 25); baked as a chord morph",
       {{25, kPitch}}},
      {"eyeLookInLeft",
       "AU61/AU62",
       "left eyeball turned toward the nose (negative yaw, FAP 23) by 30°",
       {{23, -kYaw}}},
      {"eyeLookOutLeft",
       "AU61/AU62",
       "left eyeball turned to the face's left (positive yaw, FAP 23) by 30°",
       {{23, kYaw}}},
      {"eyeLookUpLeft", "AU63", "left eyeball pitched up 25° (negative FAP 25)", {{25, -kPitch}}},
      {"eyeSquintLeft",
       "AU7",
       "lid tightener: the lower lid rises (FAP 21) and the upper lid lowers a little (FAP 19); "
       "the cheek stays (lifting it is AU6, cheekSquintLeft)",
       {{21, 400}, {19, 100}}},
      {"eyeWideLeft", "AU5", "upper lid raiser: upper lid up (negative FAP 19)", {{19, -350}}},
      {"eyeBlinkRight", "AU45", "as eyeBlinkLeft on FAPs 20/22", {{20, 1024}, {22, 200}}},
      {"eyeLookDownRight", "AU64", "right eyeball pitched down 25° (FAP 26)", {{26, kPitch}}},
      {"eyeLookInRight",
       "AU61/AU62",
       "right eyeball turned toward the nose (positive yaw, FAP 24) by 30°",
       {{24, kYaw}}},
      {"eyeLookOutRight",
       "AU61/AU62",
       "right eyeball turned to the face's right (negative yaw, FAP 24) by 30°",
       {{24, -kYaw}}},
      {"eyeLookUpRight", "AU63", "right eyeball pitched up 25° (negative FAP 26)", {{26, -kPitch}}},
      {"eyeSquintRight", "AU7", "as eyeSquintLeft on FAPs 22/20", {{22, 400}, {20, 100}}},
      {"eyeWideRight", "AU5", "upper lid up (negative FAP 20)", {{20, -350}}},
      // Jaw.
      {"jawForward", "AU29", "jaw thrust: FAP 14 moves the chin 2.1 forward", {{14, 300}}},
      {"jawLeft",
       "AU30",
       "jaw sideways to the subject's left: FAP 15 (shift_jaw, positive = right) negative",
       {{15, -300}}},
      {"jawRight", "AU30", "jaw sideways to the right: FAP 15 positive", {{15, 300}}},
      {"jawOpen",
       "AU26/AU27",
       "jaw drop: FAP 3 (open_jaw) moves the chin; on a zoned face the lower lip is its own "
       "zone, so the inner and outer lower lip (5, 52, 10, 11, 57, 58) follow the jaw down and "
       "the mouth opens instead of the chin only lengthening",
       {{3, 700}, {5, -350}, {52, -350}, {10, -300}, {11, -300}, {57, -300}, {58, -300}}},
      // Mouth.
      {"mouthClose",
       "AU24 (with AU26)",
       "closes the lips while the jaw is open (ARKit uses it on top of jawOpen): the inner and "
       "outer lower lip rise (FAPs 5, 10, 11, 52, 57, 58) by exactly what jawOpen lowers them, "
       "so jawOpen = mouthClose = 1 is the open jaw with the lips at rest, touching",
       {{5, 350}, {52, 350}, {10, 300}, {11, 300}, {57, 300}, {58, 300}}},
      {"mouthFunnel",
       "AU22",
       "lip funneler: both lips pushed forward (16, 17), corners in (6, 7, 53, 54 negative), the "
       "lips everted, so their inner contours part (4, 8, 9 up, 5, 10, 11 down) while the outer "
       "ones stay",
       {{16, 250},
        {17, 250},
        {6, -200},
        {7, -200},
        {53, -200},
        {54, -200},
        {4, -120},
        {8, -100},
        {9, -100},
        {5, -120},
        {10, -100},
        {11, -100}}},
      {"mouthPucker",
       "AU18",
       "lip pucker: corners strongly in and lips forward, lips stay closed",
       {{6, -350}, {7, -350}, {53, -350}, {54, -350}, {16, 300}, {17, 300}}},
      {"mouthLeft",
       "AU14 (unilateral) / mouth shift",
       "the whole mouth to the subject's left: both corners move +x (6 and 53 positive = left, 7 "
       "and 54 negative)",
       {{6, 200}, {53, 200}, {7, -200}, {54, -200}}},
      {"mouthRight",
       "AU14 (unilateral) / mouth shift",
       "mirror of mouthLeft",
       {{6, -200}, {53, -200}, {7, 200}, {54, 200}}},
      {"mouthSmileLeft",
       "AU12",
       "lip corner puller: left corner back/out (6, 53) and up (12, 59); the cheek lift of a "
       "Duchenne smile is AU6 (cheekSquintLeft), so a smile without it stays expressible",
       {{6, 200}, {53, 200}, {12, 300}, {59, 300}}},
      {"mouthSmileRight",
       "AU12",
       "mirror of mouthSmileLeft on 7, 54, 13, 60",
       {{7, 200}, {54, 200}, {13, 300}, {60, 300}}},
      {"mouthFrownLeft",
       "AU15",
       "lip corner depressor: left corner down (12, 59 negative)",
       {{12, -250}, {59, -250}}},
      {"mouthFrownRight", "AU15", "right corner down (13, 60 negative)", {{13, -250}, {60, -250}}},
      {"mouthDimpleLeft",
       "AU14",
       "dimpler: left corner pulled back/out in the lip plane (6, 53) with no raise",
       {{6, 150}, {53, 150}}},
      {"mouthDimpleRight", "AU14", "mirror on 7, 54", {{7, 150}, {54, 150}}},
      {"mouthStretchLeft",
       "AU20",
       "lip stretcher: left corner laterally out (6, 53) and slightly down (12, 59 negative)",
       {{6, 250}, {53, 250}, {12, -80}, {59, -80}}},
      {"mouthStretchRight",
       "AU20",
       "mirror on 7, 54, 13, 60",
       {{7, 250}, {54, 250}, {13, -80}, {60, -80}}},
      {"mouthRollLower",
       "AU28 (lower)",
       "lower lip sucked in: the lip goes back (16 negative) and its red part rolls over the "
       "teeth, so the outer contour (52, 57, 58) rises to the lip line while the inner one "
       "(5, 10, 11), turning inward, rises a quarter as far",
       {{16, -250}, {52, 200}, {57, 200}, {58, 200}, {5, 50}, {10, 50}, {11, 50}}},
      {"mouthRollUpper",
       "AU28 (upper)",
       "upper lip sucked in: back (17 negative), the outer contour (51, 55, 56) down to the lip "
       "line, the inner one (4, 8, 9) a quarter as far",
       {{17, -250}, {51, 200}, {55, 200}, {56, 200}, {4, 50}, {8, 50}, {9, 50}}},
      {"mouthShrugLower",
       "AU17",
       "chin raiser: the chin boss up (18) pushes the whole lower lip up and out (16); the "
       "outer contour (52, 57, 58) rises twice as far as the inner one (5, 10, 11), which the "
       "upper lip holds back, so the lip pouts",
       {{18, 250}, {52, 200}, {57, 200}, {58, 200}, {5, 100}, {10, 100}, {11, 100}, {16, 100}}},
      {"mouthShrugUpper",
       "AU10 (with AU17)",
       "the upper lip lifted by the rising lower lip: the inner contour (4, 8, 9 negative) twice "
       "as far as the outer one (51, 55, 56)",
       {{4, -150}, {8, -150}, {9, -150}, {51, -75}, {55, -75}, {56, -75}}},
      {"mouthPressLeft",
       "AU24",
       "lip presser, left half: upper lip down (8, 55) and lower lip up (10, 57), half the "
       "midline (4, 51, 5, 52)",
       {{8, 120}, {55, 120}, {10, 120}, {57, 120}, {4, 60}, {51, 60}, {5, 60}, {52, 60}}},
      {"mouthPressRight",
       "AU24",
       "right half on 9, 56, 11, 58 and half the midline",
       {{9, 120}, {56, 120}, {11, 120}, {58, 120}, {4, 60}, {51, 60}, {5, 60}, {52, 60}}},
      {"mouthLowerDownLeft",
       "AU16",
       "lower lip depressor, left: inner and outer lower lip down (10, 57 negative) and half "
       "the midline (5, 52), so the two sides together lower the whole lip",
       {{10, -300}, {57, -300}, {5, -150}, {52, -150}}},
      {"mouthLowerDownRight",
       "AU16",
       "right: 11, 58 and half the midline 5, 52 negative",
       {{11, -300}, {58, -300}, {5, -150}, {52, -150}}},
      {"mouthUpperUpLeft",
       "AU10",
       "upper lip raiser, left: inner and outer upper lip up (8, 55 negative) and half the "
       "midline (4, 51), so the two sides together raise the whole lip",
       {{8, -300}, {55, -300}, {4, -150}, {51, -150}}},
      {"mouthUpperUpRight",
       "AU10",
       "right: 9, 56 and half the midline 4, 51 negative",
       {{9, -300}, {56, -300}, {4, -150}, {51, -150}}},
      // Brows.
      {"browDownLeft",
       "AU4",
       "brow lowerer: left inner, middle and outer brow down (31, 33, 35 negative), squeezed "
       "toward the nose (37)",
       {{31, -250}, {33, -200}, {35, -150}, {37, 150}}},
      {"browDownRight",
       "AU4",
       "mirror on 32, 34, 36, 38",
       {{32, -250}, {34, -200}, {36, -150}, {38, 150}}},
      {"browInnerUp",
       "AU1",
       "inner brow raiser, both sides (31, 32), the middle (33, 34) a little less; with AU2 "
       "the whole brow rises evenly (the middle's 350 split 150 + 200)",
       {{31, 350}, {32, 350}, {33, 150}, {34, 150}}},
      {"browOuterUpLeft",
       "AU2",
       "outer brow raiser: left outer (35) and the rest of the middle (33)",
       {{35, 350}, {33, 200}}},
      {"browOuterUpRight", "AU2", "mirror on 36, 34", {{36, 350}, {34, 200}}},
      // Cheeks and nose.
      {"cheekPuff", "AU34", "puff: both cheeks outward (39, 40)", {{39, 400}, {40, 400}}},
      {"cheekSquintLeft",
       "AU6",
       "cheek raiser: left cheek up (41); the skin it bunches below the eye pushes the lower "
       "lid up a little (21, 5 % of the opening; closing the lid from below is AU7, "
       "eyeSquintLeft)",
       {{41, 350}, {21, 50}}},
      {"cheekSquintRight", "AU6", "mirror on 42, 22", {{42, 350}, {22, 50}}},
      {"noseSneerLeft",
       "AU9",
       "nose wrinkler, left: left nostril out (61), nose tip up (63, shared with the right), left "
       "upper lip up (8, 55 negative), inner brow down (31)",
       {{61, 150}, {63, 100}, {8, -100}, {55, -100}, {31, -80}}},
      {"noseSneerRight",
       "AU9",
       "mirror on 62, 63, 9, 56, 32",
       {{62, 150}, {63, 100}, {9, -100}, {56, -100}, {32, -80}}},
      // Tongue.
      {"tongueOut",
       "AU19",
       "tongue show: the tongue tip thrust forward (45) past the teeth with the jaw a little "
       "open (3)",
       {{45, 600}, {3, 200}}},
  };
  return t;
}

}  // namespace

std::span<const ArkitShape> arkitShapes() {
  return table();
}

int arkitShapeIndex(std::string_view name) {
  const auto& t = table();
  for (size_t i = 0; i < t.size(); ++i)
    if (t[i].name == name) return static_cast<int>(i);
  return -1;
}

std::array<double, kFapCount> arkitFapValues(int shape) {
  std::array<double, kFapCount> x{};
  for (auto [fap, value] : table().at(static_cast<size_t>(shape)).faps)
    x[static_cast<size_t>(fap - 1)] += value;
  return x;
}

bool arkitIsEyeLook(int shape) {
  for (auto [fap, value] : table().at(static_cast<size_t>(shape)).faps)
    if (fap >= 23 && fap <= 26 && value != 0) return true;
  return false;
}

EyeLookError arkitEyeLookError(double theta) {
  // Unit vector along the rest gaze e = (0,0,1) rotated in its plane: the chord point
  // (1 − w)·e + w·R(θ)e against R(wθ)e.
  EyeLookError err;
  for (int i = 0; i <= 1000; ++i) {
    const double w = i / 1000.0;
    const double x = w * std::sin(theta), z = 1 - w + w * std::cos(theta);
    err.angle = std::max(err.angle, std::abs(std::atan2(x, z) - w * theta));
    err.shortening = std::max(err.shortening, 1 - std::hypot(x, z));
  }
  return err;
}

std::array<double, kArkitShapeCount> arkitWeightsFromFaps(const std::array<double, kFapCount>& x,
                                                          std::span<const double> scale) {
  // Columns a_s = row_s (scaled), target b = x (scaled); minimise ‖A w − b‖² with 0 ≤ w ≤ 1 by
  // cyclic coordinate descent (convex, box-constrained: converges to the minimiser).
  constexpr int S = kArkitShapeCount;
  std::array<std::array<double, kFapCount>, S> a{};
  std::array<double, kFapCount> b{};
  for (int n = 0; n < kFapCount; ++n) {
    const double s = scale.empty() ? 1.0 : scale[static_cast<size_t>(n)];
    b[static_cast<size_t>(n)] = x[static_cast<size_t>(n)] * s;
  }
  for (int s = 0; s < S; ++s) {
    a[static_cast<size_t>(s)] = arkitFapValues(s);
    for (int n = 0; n < kFapCount; ++n)
      a[static_cast<size_t>(s)][static_cast<size_t>(n)] *=
          scale.empty() ? 1.0 : scale[static_cast<size_t>(n)];
  }
  std::array<double, S> w{}, norm2{};
  std::array<double, kFapCount> r = b;  // residual b − A w
  for (int s = 0; s < S; ++s)
    for (int n = 0; n < kFapCount; ++n)
      norm2[static_cast<size_t>(s)] += a[static_cast<size_t>(s)][static_cast<size_t>(n)] *
                                       a[static_cast<size_t>(s)][static_cast<size_t>(n)];
  for (int sweep = 0; sweep < 2000; ++sweep) {
    double change = 0;
    for (int s = 0; s < S; ++s) {
      const auto& col = a[static_cast<size_t>(s)];
      if (norm2[static_cast<size_t>(s)] == 0) continue;
      double g = 0;
      for (int n = 0; n < kFapCount; ++n)
        g += col[static_cast<size_t>(n)] * r[static_cast<size_t>(n)];
      const double old = w[static_cast<size_t>(s)];
      const double next = std::clamp(old + g / norm2[static_cast<size_t>(s)], 0.0, 1.0);
      if (next == old) continue;
      for (int n = 0; n < kFapCount; ++n)
        r[static_cast<size_t>(n)] -= (next - old) * col[static_cast<size_t>(n)];
      w[static_cast<size_t>(s)] = next;
      change = std::max(change, std::abs(next - old));
    }
    if (change < 1e-12) break;
  }
  return w;
}

}  // namespace faps
