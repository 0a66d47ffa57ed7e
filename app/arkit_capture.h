#pragma once
// ARKit blendshape captures ↔ MPEG-4 FAP streams through the table of faps/arkit.h
// (`talkinghead fap from-arkit`, `talkinghead fap to-arkit`).
//
// Accepted captures (by content: a first non-blank character '{' means JSON lines, else CSV):
//   Live Link Face CSV: a header row, then one row per frame, comma-separated, any column order,
//     names matched case-insensitively (Live Link writes ARKit names capitalised, EyeBlinkLeft):
//       Timecode         seconds ("12.345") or HH:MM:SS:FF[.sss] at the timecode rate
//                        (--timecode-rate, default 60, Live Link Face's) — required
//       BlendShapeCount  a number (not used) — optional
//       the 52 shapes    ARKit names, each in [−0.01, 1.01] (clamped to [0, 1]) — all required
//       HeadYaw HeadPitch HeadRoll   radians, MPEG-4 signs (yaw to the face's left, pitch down,
//                        roll to the right shoulder) → FAPs 49, 48, 50 — optional, all three
//       LeftEyeYaw … RightEyeRoll    radians — optional, read and ignored: the eyeLook shapes
//                        carry the gaze (FAPs 23–26 through the table)
//     Any other column, a missing one, a row with more or fewer cells, a non-numeric cell or a
//     timecode not after the previous row's is an InputError naming the line and column.
//   JSON lines (ARKit or MediaPipe face blendshapes): one object per line,
//       {"time": seconds, "blendshapes": {"jawOpen": 0.3, …}  or  [{"categoryName": "jawOpen",
//        "score": 0.3}, …], "head": {"yaw": r, "pitch": r, "roll": r} (optional)}
//     MediaPipe's "_neutral" category is ignored; the 52 names are required on every line.
// A capture becomes a FAP 2.1 stream: x = Σ_s w_s·row_s (exact, the deformation is linear in x),
// FAPs 48–50 from the head angles, values rounded to integers, resampled linearly at k/fps from
// the first timecode (fps: --fps, else the capture's mean rate rounded to 0.001).
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "faps/arkit.h"
#include "faps/face_rig.h"
#include "faps/fap_stream.h"

namespace app {

struct ArkitCapture {
  std::vector<double> times;  // seconds, strictly increasing
  std::vector<std::array<double, faps::kArkitShapeCount>> weights;
  bool hasHead = false;
  std::vector<std::array<double, 3>> head;  // yaw, pitch, roll (radians), when hasHead
};

ArkitCapture readArkitCapture(const std::filesystem::path& path, double timecodeRate = 60.0);
ArkitCapture parseArkitCapture(const std::string& text, const std::string& name,
                               double timecodeRate = 60.0);

// fps ≤ 0: the capture's mean rate. Throws InputError (naming `name`) for fewer than one frame
// or a capture longer than one hour.
faps::FapStream arkitToFap(const ArkitCapture& capture, double fps, const std::string& name);

// FAP stream → capture (least squares through the table, faps::arkitWeightsFromFaps, residuals
// weighed by the rig's FAPU so the fit is in model units; head FAPs 48–50 as the head columns).
ArkitCapture fapToArkit(const std::vector<std::array<double, faps::kFapCount>>& frames, double fps,
                        const faps::FaceRig& rig);
// Live Link Face CSV with Timecode in seconds and the 52 shapes (+ head columns when present).
std::string formatArkitCsv(const ArkitCapture& capture);

}  // namespace app
