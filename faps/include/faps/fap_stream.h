#pragma once
// MPEG-4 FAP text streams (`.fap`): data model, reader, writer and frame resolution.
// Grammar and real-world variants: ../shared/reference/mpeg4-fa.md §4.
//
//   file   := (comment | blank)* header (mask-line value-line)*
//   header := VERSION NAME... FPS NFRAMES          (NAME may contain spaces)
//   mask   := 68 tokens 0/1 (a 69th token, Greta's spare slot, is accepted and ignored)
//   values := FRAMENO v...                          one group per set bit, in FAP order;
//             FAP 1 takes 4 values (select1 select2 blend def) or 1 (Greta/VREng: select1),
//             FAP 2 takes 6 values (sel1 int1 sel2 int2 init def) or 1 (sel1)
// Comments (`#`) and blank lines are accepted anywhere; CRLF and TABs are accepted.
#include <array>
#include <bitset>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "faps/fap_table.h"

namespace faps {

// FAP 1 (14496-2 C.4.2, reference §2.1): mouth = viseme1·blend/63 + viseme2·(1 − blend/63).
struct Viseme {
  int select1 = 0;  // 0..14
  int select2 = 0;  // 0..14
  int blend = 63;   // 0..63
  int define = 0;   // viseme_def: 0/1 (1: the frame's low-level FAPs define it, high_level.h)
};

// FAP 2 (reference §2.2): face += expr1·intensity1/63 + expr2·intensity2/63.
struct Expression {
  int select1 = 0;     // 0..6
  int intensity1 = 0;  // 0..63
  int select2 = 0;     // 0..6
  int intensity2 = 0;  // 0..63
  int initFace = 0;    // 0/1
  int define = 0;      // 0/1 (1: the frame's low-level FAPs define it, high_level.h)
};

struct FapFrame {
  int frameNumber = 0;                     // as written in the file
  int sourceLine = 0;                      // line of the mask line (for messages)
  std::bitset<kFapCount> mask;             // bit n-1 set: FAP n sent in this frame
  std::array<double, kFapCount> values{};  // FAP n at [n-1], in FAP units; 0 when not sent
  Viseme viseme;                           // valid when mask[0]
  Expression expression;                   // valid when mask[1]
  bool compactHighLevel = false;           // FAP 1/2 written with one value each (Greta form)
};

struct FapStream {
  std::string version = "2.1";
  std::string name = "talkinghead";
  double fps = 25.0;
  int declaredFrameCount = 0;    // header NFRAMES
  int maskTokens = 68;           // 68 or 69 (kept for round trips)
  std::vector<FapFrame> frames;  // file order (strictly increasing frame numbers)

  // Frame number of frames.front() maps to time 0. 1 for one-based files (VREng eyes.fap).
  int firstFrameNumber() const { return frames.empty() ? 0 : frames.front().frameNumber; }
  // Number of frame slots from the first to the last frame number, gaps included.
  int frameSpan() const;
  double durationSeconds() const { return fps > 0 ? frameSpan() / fps : 0.0; }
  std::bitset<kFapCount> fapsUsed() const;  // union of masks
};

struct FapReadOptions {
  // MPEG-4 FAP values are integers; Xface's writer can emit fractions. Off: a fractional
  // value is an error naming the line; on: accepted as is.
  bool allowFractional = false;
  // The header's NFRAMES must equal the number of frames read, unless this is set.
  bool allowFrameCountMismatch = false;
};

FapStream readFap(const std::filesystem::path& path, const FapReadOptions& options = {});
// `name` is the file name used in error messages.
FapStream parseFap(std::string_view text, const std::string& name,
                   const FapReadOptions& options = {});

// Writes the stream in the standard text form (68-token masks unless maskTokens == 69;
// FAP 1/2 in the 4/6-value form unless a frame is compactHighLevel). Integral values are
// written as integers. parseFap(formatFap(s)) reproduces s.
std::string formatFap(const FapStream& stream);
// The same, a piece at a time (for streams written as they are made): the header line with
// NFRAMES = frameCount (stream.frames is not looked at), and one frame's mask and value lines.
std::string formatFapHeader(const FapStream& stream, size_t frameCount);
void appendFapFrame(std::string& out, const FapFrame& frame, int maskTokens = 68);
void writeFap(const std::filesystem::path& path, const FapStream& stream);

// How a FAP that a frame does not send is treated (reference §4, "Masked-out semantics").
enum class MaskPolicy {
  Hold,  // keep its last sent value (Greta; what sparse streams expect). Default.
  Zero,  // return it to neutral (Xface, where "not sent" and 0 are the same)
};

struct ResolveOptions {
  MaskPolicy maskPolicy = MaskPolicy::Hold;
  // Xface's adjustFAPs (reference §4 step 6, §6.6): when one of an inner/outer lip pair is
  // absent or zero and the other is not, copy it, so streams with one lip contour move both.
  bool lipCoupling = true;
};

// One frame's complete parameter set after mask resolution.
struct ResolvedFrame {
  std::array<double, kFapCount> values{};  // FAP n at [n-1], FAP units (AU for angles)
  bool hasViseme = false;
  Viseme viseme;
  bool hasExpression = false;
  Expression expression;
};

// Dense frames 0..frameSpan()-1 (frame i = file frame firstFrameNumber()+i); gaps hold the
// previous frame under Hold and are neutral under Zero.
std::vector<ResolvedFrame> resolveFrames(const FapStream& stream,
                                         const ResolveOptions& options = {});

}  // namespace faps
