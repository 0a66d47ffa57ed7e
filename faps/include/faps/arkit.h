#pragma once
// The 52 ARKit blendshapes (Apple ARFaceAnchor.BlendShapeLocation, also Live Link Face's and
// MediaPipe's face blendshapes) defined as combinations of MPEG-4 low-level FAPs, so a face with
// an FDP can export them as glTF morph targets and an ARKit capture can be turned into a FAP
// stream through the same numbers.
//
// Conventions
//   - "Left"/"Right" in an ARKit name is the subject's own left/right, as MPEG-4's `l`/`r`
//     (FAP 19 close_t_l_eyelid is the face's own left upper lid → eyeBlinkLeft).
//   - Weight 1 of a shape = the FAP values of its row (FAPU counts, reference mpeg4-fa.md §1),
//     so a shape is  Σ_k value_k · D_k  on a rig (face_rig.h) and a mix of shapes with weights
//     w_s is the FAP vector  x = Σ_s w_s · row_s  exactly (deformation is linear in x).
//   - The eye-look shapes hold eyeball rotations (FAPs 23–26, AU = 1e-5 rad) of
//     kArkitEyeYaw / kArkitEyePitch. A glTF morph target cannot rotate, so the exporter bakes
//     them as the chord displacement R(θ)p − p of the eyeball's vertices; a weight w then gives
//     p + w·(R(θ)p − p) instead of R(w·θ)p. arkitEyeLookError() states that error.
//   - Each row names the FACS action unit(s) it corresponds to and why those FAPs; the values
//     are authored for talkinghead (the magnitudes follow the viseme/expression tables of
//     high_level.cpp, e.g. jawOpen = the open_jaw of viseme A: plus a margin).
//   - Rules the rows follow, so that a mix of shapes spans what MPEG-4 streams do:
//     a shape moves what its own AU moves (the cheek lift is AU6's cheekSquint, not the smile's
//     or the lid tightener's); a Left/Right pair that reaches the midline carries half of each
//     midline FAP (4, 5, 51, 52), so both at 1 move the whole lip; mouthClose undoes exactly the
//     lower-lip part of jawOpen; AU1 + AU2 raise the whole brow evenly.
//   - What the 52 shapes cannot express (weights are ≥ 0, and each shape is one fixed
//     direction): the tongue other than tongueOut (FAPs 43, 44, 46, 47), ears (65–68), pupils
//     and eyeball thrust (27–30), bend_nose (64); and the opposite of one-way AUs: brows pulled
//     apart (37/38 < 0), the lower lid lowered (21/22 < 0), the jaw pulled back or the chin
//     lowered (14/18 < 0), nostrils flared without the nose wrinkling (61/62 alone, AU38), lips
//     parted without the jaw (AU25) or pushed back without rolling in (16/17 < 0).
//     tests/app/test_arkit_capture.cpp measures the round trip of every shared stream and names the
//     FAPs of its residual.
#include <array>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "faps/fap_table.h"

namespace faps {

constexpr int kArkitShapeCount = 52;
constexpr double kArkitEyeYaw = 0.5235987755982988;    // 30°, eyeLookIn/Out at weight 1
constexpr double kArkitEyePitch = 0.4363323129985824;  // 25°, eyeLookUp/Down at weight 1

struct ArkitShape {
  std::string_view name;                     // ARKit camelCase, e.g. "eyeBlinkLeft"
  std::string_view facs;                     // FACS action unit(s), e.g. "AU45"
  std::string_view why;                      // why these FAPs
  std::vector<std::pair<int, double>> faps;  // (FAP number, value in FAPU counts / AU)
};

// The 52 shapes in ARKit's documented order (eye, jaw, mouth, brow, cheek, nose, tongue).
std::span<const ArkitShape> arkitShapes();
// Index into arkitShapes() or −1.
int arkitShapeIndex(std::string_view name);
// Row s as a dense FAP vector (FAP n at [n−1]).
std::array<double, kFapCount> arkitFapValues(int shape);
// True when the shape rotates an eyeball (FAP 23–26 in its row).
bool arkitIsEyeLook(int shape);

// The worst gaze-direction error (radians) and the worst relative shortening of the eye radius
// of the chord approximation p + w·(R(θ)p − p) against R(w·θ)p over w ∈ [0,1] for angle θ.
struct EyeLookError {
  double angle = 0, shortening = 0;
};
EyeLookError arkitEyeLookError(double theta);

// Least-squares ARKit weights for a FAP vector: minimises ‖Σ_s w_s·row_s − x‖ over the FAPs the
// table uses, w clamped to [0,1] by projected coordinate descent (shapes share FAPs, so this is
// a true least-squares problem). `scale[n−1]` weighs FAP n's residual (e.g. its FAPU in model
// units, so the fit is in displacement units); empty = all 1. In FAP space with FAPU weights
// the fit is that of the feature points; a fit of every vertex (the rig's basis times the
// rows) was measured too and gave the same or a larger worst-vertex residual on the shared
// streams (it trades the lips' few vertices for the jaw's many), so the FAP fit stays.
std::array<double, kArkitShapeCount> arkitWeightsFromFaps(const std::array<double, kFapCount>& x,
                                                          std::span<const double> scale = {});

}  // namespace faps
