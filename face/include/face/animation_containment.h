#pragma once
// Whether a face's inner parts stay inside its skin while it animates: every measured frame
// is deformed by the CPU reference rig (faps::FaceRig::deform: the FAPs limited to their ranges,
// translations, eye rotations, head rotation) and its crossing edges counted per part as
// partCrossings does (an edge of an eyeball, tooth row or tongue through a skin triangle; one
// BVH per frame). Why: lids close over the eyeballs, eyes turn and the jaw opens, so a part
// clear of the skin at neutral can still show through it in a frame.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "face/face_parts.h"
#include "faps/face_rig.h"
#include "faps/fap_table.h"

namespace face {

using FapValues = std::array<double, faps::kFapCount>;  // FAP n at [n−1], FAPU counts

// A stream's frames as low-level values (faps::resolveFrames with its defaults, then
// faps::lowLevelValues: FAP 1/2 added in), read as the player reads shared streams (fractional
// values and a wrong NFRAMES accepted). th::InputError naming the file when it is malformed.
std::vector<FapValues> streamFrameValues(const std::filesystem::path& fap);

struct PartAnimationCrossings {
  std::string name;
  PartKind kind = PartKind::Eyeball;
  int edges = 0;           // the part's distinct edges
  int worst = 0;           // most of them crossing the skin in one measured frame
  int worstFrame = -1;     // that frame (index into the frames given), −1 when none crossed
  int framesCrossing = 0;  // measured frames in which at least one edge crossed
};

struct AnimationCrossings {
  int framesMeasured = 0;
  int framesCrossing = 0;                     // measured frames in which any part crossed
  std::vector<PartAnimationCrossings> parts;  // partCrossings' parts, in order
};

// Frames 0, stride, 2·stride, … of `frames` (stride ≥ 1; the last frame is measured too, so a
// stream that ends posed is seen). `rig` and F (#F×3) are the face's (buildRig(face), its mesh's
// F); parts: its manifest's, checked against the mesh. No parts: no entries. std::invalid_argument
// for stride < 1 or a rig and F of different meshes.
AnimationCrossings animationCrossings(const faps::FaceRig& rig, const th::MatX3i& F,
                                      const FaceParts& parts, const std::vector<FapValues>& frames,
                                      int stride = 1);

// The poses fitFace seats the inner parts for (calibrate::seatForPoses), FAPU counts, each
// limited by the face's ranges of motion when deformed: a blink (upper lids 1.1 × 1024 IRISD,
// past full closure; lower lids 0.6 × 1024, as far as the shared streams raise them), the upper
// and the lower lids alone; the jaw open 600 MNS, thrust ±1000 (the ranges bound it), open and
// thrust together, shifted and the chin depressed ±400; every lip FAP (4–13, 16–17, 51–60)
// ±450; brows (31–38), cheeks (39–42) and tongue (43–46) ±300; the standard's 14 visemes and 6
// expressions at full intensity (faps/high_level.h). Why these: about the largest each FAP
// takes in the streams measured (docs/fitted-face.md); a pose combines what the visemes and
// expressions combine, not every stream's mixture.
std::vector<FapValues> seatingPoses();

}  // namespace face
