#pragma once
// Timed phonemes: what a synthesiser (espeak_synth.h) or another TTS (MBROLA .pho, or the
// phonemes.json that `say` writes) says when, and which MPEG-4 viseme (reference mpeg4-fa.md
// §2.1, FAP 1's table) each one shows.
//
// Times are seconds from the start of the audio; phonemes are sorted and do not overlap
// (end of one ≤ start of the next). Silence is a phoneme too (viseme 0, PhonemeClass::Silence).
#include <filesystem>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace speech {

enum class PhonemeClass {
  Silence,      // pause: the mouth relaxes to neutral
  Bilabial,     // p b m: the lips close fully at the centre
  Labiodental,  // f v: lower lip to the upper teeth
  Consonant,    // other consonants: the tongue and jaw act, the lips coarticulate
  Vowel,        // unrounded vowels
  RoundedVowel  // rounded vowels and w: the lips round and protrude
};

struct TimedPhoneme {
  std::string symbol;  // as the source names it (espeak mnemonic, SAMPA or IPA)
  double start = 0, end = 0;
  int viseme = 0;  // 0..14
  PhonemeClass kind = PhonemeClass::Silence;
  int word = -1;          // index into the word list, -1 for none (silence)
  bool stressed = false;  // the phoneme's word carries primary stress
};

struct Word {
  std::string text;
  double start = 0;
  bool stressed = false;
};

struct Utterance {
  std::vector<TimedPhoneme> phonemes;
  std::vector<Word> words;
  double duration = 0;  // of the audio, seconds
};

// Fills viseme and kind from the symbol (viseme_map.h); throws th::InputError naming `file` and
// `line` for a symbol no table knows.
void classify(TimedPhoneme& p, const std::string& file, int line);

// MBROLA .pho: `PHONEME DURATION_MS [POSITION% PITCH_HZ]...` per line, `;` comments, SAMPA
// symbols, `_` silence. Durations must be finite and ≥ 0; every symbol must be known. Errors:
// th::InputError naming the file and line.
Utterance readPho(const std::filesystem::path& path);
// The layout phonemesJson() writes: {"duration": s, "phonemes": [{"phoneme", "start", "end",
// "viseme", "word"}...]}. Errors name the file and the field.
Utterance readPhonemesJson(const std::filesystem::path& path);
// Checks order, non-overlap, finiteness; throws th::InputError naming `file`.
void validate(const Utterance& u, const std::string& file);

// Writes that layout, one phoneme object at a time (memory does not grow with the length).
void writePhonemesJson(std::ostream& out, const Utterance& u);
std::string phonemesJson(const Utterance& u);

}  // namespace speech
