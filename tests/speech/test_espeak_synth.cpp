// speech::synthesize through libespeak-ng: one clock for audio and phonemes (the last phoneme
// ends where the audio ends, times increase), bilabials found where the text has them, five
// languages, stress from espeak's own dictionary, and the bad-input errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "speech/espeak_synth.h"

namespace {

struct Spoken {
  speech::SynthResult result;
  std::vector<int16_t> samples;
};

Spoken say(const std::string& text, const std::string& voice = "en") {
  Spoken s;
  speech::SynthOptions o;
  o.voice = voice;
  s.result = speech::synthesize(
      text, o, [&](const int16_t* p, size_t n) { s.samples.insert(s.samples.end(), p, p + n); });
  return s;
}

TEST(EspeakSynth, AudioAndPhonemesShareOneClock) {
  const Spoken s = say("Bob bought a map. Then he paused, and spoke again.");
  const speech::Utterance& u = s.result.utterance;
  ASSERT_GT(s.result.sampleRate, 8000);
  EXPECT_EQ(static_cast<int64_t>(s.samples.size()), s.result.sampleCount);
  EXPECT_DOUBLE_EQ(u.duration, static_cast<double>(s.samples.size()) / s.result.sampleRate);
  ASSERT_GT(u.phonemes.size(), 20u);
  EXPECT_NEAR(u.phonemes.back().end, u.duration, 1e-9);
  for (size_t i = 1; i < u.phonemes.size(); ++i) {
    EXPECT_GE(u.phonemes[i].start, u.phonemes[i - 1].end - 1e-12) << i;
    EXPECT_GT(u.phonemes[i].end, u.phonemes[i].start) << i;
  }
  int bilabials = 0;
  for (const auto& p : u.phonemes) bilabials += p.kind == speech::PhonemeClass::Bilabial;
  EXPECT_EQ(bilabials, 7);  // B-o-b, b-ought, m-a-p, p-aused, s-p-oke
  // The phonemes lie where the sound is: the audio is loud inside a vowel, quiet in the pause.
  auto rms = [&](double a, double b) {
    const size_t i0 = static_cast<size_t>(a * s.result.sampleRate),
                 i1 = static_cast<size_t>(b * s.result.sampleRate);
    double sum = 0;
    for (size_t i = i0; i < i1 && i < s.samples.size(); ++i)
      sum += double(s.samples[i]) * s.samples[i];
    return std::sqrt(sum / std::max<size_t>(1, i1 - i0));
  };
  double vowel = 0, pause = 1e9;
  for (const auto& p : u.phonemes) {
    if (p.kind == speech::PhonemeClass::Vowel || p.kind == speech::PhonemeClass::RoundedVowel)
      vowel = std::max(vowel, rms(p.start, p.end));
    if (p.kind == speech::PhonemeClass::Silence && p.end - p.start > 0.1)
      pause = std::min(pause, rms(p.start + 0.02, p.end - 0.02));
  }
  EXPECT_GT(vowel, 20 * pause);
  // Words carry espeak's stress: "bought" yes, "a" no.
  ASSERT_GE(u.words.size(), 4u);
  EXPECT_EQ(u.words[1].text, "bought");
  EXPECT_TRUE(u.words[1].stressed);
  EXPECT_EQ(u.words[2].text, "a");
  EXPECT_FALSE(u.words[2].stressed);
}

TEST(EspeakSynth, FiveLanguagesSpeakWithKnownVisemes) {
  const std::pair<const char*, const char*> texts[] = {
      {"en", "Peter made a beautiful map of Boston."},
      {"de", "Meine Mutter baut ein schönes Boot."},
      {"fr", "Mon père boit un bon vin blanc."},
      {"es", "Mi madre bebe un poco de vino blanco."},
      {"hu", "A mama megmosta a piros almát."}};
  for (auto [voice, text] : texts) {
    const Spoken s = say(text, voice);
    const auto& u = s.result.utterance;
    int bilabials = 0, vowels = 0, unknown = 0;
    for (const auto& p : u.phonemes) {
      bilabials += p.kind == speech::PhonemeClass::Bilabial;
      vowels +=
          p.kind == speech::PhonemeClass::Vowel || p.kind == speech::PhonemeClass::RoundedVowel;
      unknown += p.kind == speech::PhonemeClass::Consonant && p.viseme == 0;
    }
    EXPECT_GE(bilabials, 4) << voice;
    EXPECT_GE(vowels, 8) << voice;
    EXPECT_EQ(unknown, 0) << voice << ": a phoneme symbol the viseme map does not know";
    EXPECT_GT(u.duration, 1.0) << voice;
  }
}

std::string inputError(const std::string& text, const std::string& voice = "en") {
  try {
    say(text, voice);
  } catch (const th::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(EspeakSynth, BadInputIsAClearError) {
  EXPECT_NE(inputError("").find("nothing to say"), std::string::npos);
  EXPECT_NE(inputError("?! ... ,;").find("nothing to say"), std::string::npos);
  const std::string bad = inputError(std::string("ok caf\xe9 ok"));
  EXPECT_NE(bad.find("UTF-8"), std::string::npos) << bad;
  EXPECT_NE(bad.find("byte 6"), std::string::npos) << bad;
  const std::string voice = inputError("hello", "englsh");
  EXPECT_NE(voice.find("unknown voice 'englsh'"), std::string::npos) << voice;
  EXPECT_NE(voice.find("English"), std::string::npos) << "close matches listed: " << voice;
  EXPECT_EQ(speech::invalidUtf8Offset("Ünïcödé ✓"), std::string::npos);
  EXPECT_EQ(speech::invalidUtf8Offset("a\xc0\x80"), 1u);  // overlong
}

TEST(EspeakSynth, VoicesAreListed) {
  const auto voices = speech::listVoices();
  EXPECT_GT(voices.size(), 50u);
  for (const char* lang : {"en", "de", "fr", "es", "hu"})
    EXPECT_TRUE(std::any_of(voices.begin(), voices.end(), [&](const speech::VoiceInfo& v) {
      return v.language.rfind(lang, 0) == 0;
    })) << lang;
}

}  // namespace
