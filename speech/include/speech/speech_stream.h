#pragma once
// An utterance as a FAP 2.1 stream: per frame, the coarticulated mouth (coarticulation.h) plus
// blinks, head motion and an expression (liveliness.h), clamped to the face's ranges of motion
// and rounded to integers (FAP values are integers). Every frame sends FAP 1 (the viseme pair
// with viseme_def = 1: the low-level FAPs define it), FAP 2 when an expression is asked for
// (expression_def = 1), the mouth FAPs, the lids (19–22) and the head (48–50).
//
// Frames: round(duration · fps) (at least 1), frame i at t = i / fps, so the stream lasts as
// long as the audio within half a frame. Frames are made one at a time: memory does not grow
// with the length of the speech.
#include <array>
#include <limits>
#include <ostream>
#include <string>

#include "faps/fap_stream.h"
#include "speech/coarticulation.h"
#include "speech/liveliness.h"
#include "speech/phonemes.h"

namespace speech {

struct SpeechStreamOptions {
  double fps = 25.0;
  std::string name = "talkinghead speech";
  CoarticulationParams coarticulation;
  LivelinessOptions liveliness;
  // The face's ranges of motion (faps::FaceRig minValue/maxValue), FAPU counts.
  std::array<double, faps::kFapCount> minValue, maxValue;
  SpeechStreamOptions() {
    minValue.fill(-std::numeric_limits<double>::infinity());
    maxValue.fill(std::numeric_limits<double>::infinity());
  }
};

class SpeechStream {
 public:
  SpeechStream(const Utterance& u, const SpeechStreamOptions& options);
  int frameCount() const { return m_frames; }
  double fps() const { return m_options.fps; }
  faps::FapFrame frame(int i) const;
  // The header (version 2.1, name, fps, frame count) as faps::formatFapHeader wants it.
  faps::FapStream header() const;

 private:
  Coarticulator m_mouth;
  Liveliness m_live;
  SpeechStreamOptions m_options;
  std::bitset<faps::kFapCount> m_mask;
  int m_frames = 0;
};

// Writes the stream as text, frame by frame (formatFapHeader + appendFapFrame).
void writeSpeechFap(std::ostream& out, const SpeechStream& stream);

}  // namespace speech
