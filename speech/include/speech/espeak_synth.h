#pragma once
// Text → speech with libespeak-ng (Debian libespeak-ng-dev, espeak-ng-data) in synchronous
// mode: one callback receives the audio and the phoneme and word events, whose times
// (audio_position) are positions in that same audio, so the WAV and the phoneme timings cannot
// drift. The audio is handed on as it is made (memory does not grow with the text's length).
//
// espeak-ng keeps global state: calls are serialised inside (one synthesis at a time).
// Errors: espeak-ng-data missing → th::EnvironmentError; an unknown voice → th::InputError on
// --voice listing close matches; text that is not UTF-8 → th::InputError naming the byte.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "speech/phonemes.h"

namespace speech {

struct VoiceInfo {
  std::string name;        // espeak-ng's voice name ("English (Great Britain)")
  std::string identifier;  // its file ("gmw/en")
  std::string language;    // its first language ("en-gb")
};

// The sample rate synthesize() speaks at (starts espeak-ng if needed).
int sampleRate();

// Every installed voice; --voice takes a language ("de"), an identifier or a name.
std::vector<VoiceInfo> listVoices();

struct SynthOptions {
  std::string voice = "en";
  int rate = 175;                                 // words per minute, 80..450
  int pitch = 50;                                 // 0..100
  std::string textName = "--text";                // for messages
  std::function<void(double fraction)> progress;  // share of the text spoken so far; may be empty
};

struct SynthResult {
  int sampleRate = 0;
  int64_t sampleCount = 0;
  Utterance utterance;  // phonemes with visemes, words with stress, duration = samples / rate
};

// Speaks `text`; mono 16-bit samples go to `sink` as they come.
SynthResult synthesize(std::string_view text, const SynthOptions& options,
                       const std::function<void(const int16_t*, size_t)>& sink);

// The byte offset of the first invalid UTF-8 sequence, or npos.
size_t invalidUtf8Offset(std::string_view text);

}  // namespace speech
