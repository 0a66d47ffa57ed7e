// speech/ without a synthesiser: the viseme map (espeak-ng names, SAMPA, IPA), the .pho and
// phonemes.json readers and their errors, and the coarticulation rules (bilabial closure,
// pauses close the mouth, anticipation reaches further than carry-over, rounding).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "common/error.h"
#include "faps/high_level.h"
#include "speech/coarticulation.h"
#include "speech/phonemes.h"
#include "speech/viseme_map.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using speech::PhonemeClass;

int viseme(const char* s) {
  const auto v = speech::visemeForPhoneme(s);
  return v ? v->viseme : -1;
}

TEST(VisemeMap, EspeakSampaAndIpaSymbols) {
  EXPECT_EQ(viseme("p"), 1);
  EXPECT_EQ(viseme("m"), 1);
  EXPECT_EQ(speech::visemeForPhoneme("b")->kind, PhonemeClass::Bilabial);
  EXPECT_EQ(viseme("f"), 2);
  EXPECT_EQ(speech::visemeForPhoneme("v")->kind, PhonemeClass::Labiodental);
  EXPECT_EQ(viseme("D"), 3);
  EXPECT_EQ(viseme("t"), 4);
  EXPECT_EQ(viseme("N"), 5);
  EXPECT_EQ(viseme("tS"), 6);
  EXPECT_EQ(viseme("S;"), 6);  // palatalised
  EXPECT_EQ(viseme("z"), 7);
  EXPECT_EQ(viseme("l^"), 8);
  EXPECT_EQ(viseme("R2"), 9);
  EXPECT_EQ(viseme("A:"), 10);
  EXPECT_EQ(viseme("'a:"), 10);  // stress and length marks
  EXPECT_EQ(viseme("E~"), 11);
  EXPECT_EQ(viseme("i:"), 12);
  EXPECT_EQ(viseme("O~"), 13);
  EXPECT_EQ(speech::visemeForPhoneme("u:")->kind, PhonemeClass::RoundedVowel);
  EXPECT_EQ(viseme("Y:"), 14);
  EXPECT_EQ(viseme("aI@"), 10);  // the longest known prefix
  EXPECT_EQ(viseme("ʃ"), 6);     // IPA
  EXPECT_EQ(viseme("tʃ"), 6);
  EXPECT_EQ(viseme("ʊ"), 14);
  EXPECT_EQ(viseme("ɛː"), 11);
  EXPECT_EQ(viseme("_:"), 0);
  EXPECT_EQ(speech::visemeForPhoneme("_")->kind, PhonemeClass::Silence);
  EXPECT_EQ(viseme("§"), -1);
  EXPECT_TRUE(speech::isModifier(";"));
  EXPECT_FALSE(speech::isModifier("a"));
}

fs::path writeText(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const th::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PhonemeReaders, PhoTimesVisemesAndErrorsWithLines) {
  const fs::path dir = th::test::freshTempDir("speech_pho");
  const fs::path good = writeText(
      dir / "good.pho", "; MBROLA\n_ 100\nb 80 50 120\na 150 0 110 100 100\nm 90\n_ 200\n");
  const speech::Utterance u = speech::readPho(good);
  ASSERT_EQ(u.phonemes.size(), 5u);
  EXPECT_NEAR(u.duration, 0.62, 1e-12);
  EXPECT_NEAR(u.phonemes[1].start, 0.1, 1e-12);
  EXPECT_NEAR(u.phonemes[1].end, 0.18, 1e-12);
  EXPECT_EQ(u.phonemes[1].viseme, 1);
  EXPECT_EQ(u.phonemes[2].viseme, 10);
  const std::string neg =
      errorOf([&] { speech::readPho(writeText(dir / "neg.pho", "_ 10\na -5\n")); });
  EXPECT_NE(neg.find("neg.pho:2"), std::string::npos) << neg;
  const std::string unk =
      errorOf([&] { speech::readPho(writeText(dir / "unk.pho", "a 10\n§ 50\n")); });
  EXPECT_NE(unk.find("unk.pho:2"), std::string::npos) << unk;
  EXPECT_NE(unk.find("unknown phoneme"), std::string::npos) << unk;
  const std::string odd =
      errorOf([&] { speech::readPho(writeText(dir / "odd.pho", "a 10 50\n")); });
  EXPECT_NE(odd.find("odd.pho:1"), std::string::npos) << odd;
  EXPECT_NE(errorOf([&] { speech::readPho(writeText(dir / "empty.pho", "; nothing\n")); }),
            "no error");
}

TEST(PhonemeReaders, JsonRoundTripAndFieldErrors) {
  const fs::path dir = th::test::freshTempDir("speech_json");
  speech::Utterance u;
  u.duration = 1.0;
  u.words = {{"bob", 0.1, true}, {"bob", 0.5, false}};
  for (auto [s, a, b, w] :
       std::initializer_list<std::tuple<const char*, double, double, int>>{{"_", 0, 0.1, -1},
                                                                           {"b", 0.1, 0.2, 0},
                                                                           {"0", 0.2, 0.3, 0},
                                                                           {"b", 0.3, 0.5, 0},
                                                                           {"b", 0.5, 0.6, 1},
                                                                           {"0", 0.6, 0.8, 1},
                                                                           {"_", 0.8, 1.0, -1}}) {
    speech::TimedPhoneme p;
    p.symbol = s;
    p.start = a;
    p.end = b;
    p.word = w;
    speech::classify(p, "test", 0);
    if (w >= 0) p.stressed = u.words[static_cast<size_t>(w)].stressed;
    u.phonemes.push_back(p);
  }
  writeText(dir / "p.json", speech::phonemesJson(u));
  const speech::Utterance back = speech::readPhonemesJson(dir / "p.json");
  ASSERT_EQ(back.phonemes.size(), u.phonemes.size());
  ASSERT_EQ(back.words.size(), 2u);  // two words of the same text stay two
  EXPECT_TRUE(back.words[0].stressed);
  EXPECT_FALSE(back.words[1].stressed);
  for (size_t i = 0; i < u.phonemes.size(); ++i) {
    EXPECT_EQ(back.phonemes[i].symbol, u.phonemes[i].symbol);
    EXPECT_EQ(back.phonemes[i].viseme, u.phonemes[i].viseme);
    EXPECT_EQ(back.phonemes[i].word, u.phonemes[i].word);
    EXPECT_DOUBLE_EQ(back.phonemes[i].start, u.phonemes[i].start);
  }
  const std::string overlap = errorOf([&] {
    speech::readPhonemesJson(
        writeText(dir / "o.json",
                  R"({"duration": 1, "phonemes": [{"phoneme": "a", "start": 0.2, "end": 0.5},
                                           {"phoneme": "b", "start": 0.3, "end": 0.6}]})"));
  });
  EXPECT_NE(overlap.find("phonemes[1]"), std::string::npos) << overlap;
  const std::string missing = errorOf([&] {
    speech::readPhonemesJson(writeText(
        dir / "m.json", R"({"duration": 1, "phonemes": [{"phoneme": "a", "start": 0.2}]})"));
  });
  EXPECT_NE(missing.find("end"), std::string::npos) << missing;
}

speech::Utterance utterance(std::initializer_list<std::pair<const char*, double>> phonemes) {
  speech::Utterance u;
  double t = 0;
  for (auto [s, d] : phonemes) {
    speech::TimedPhoneme p;
    p.symbol = s;
    p.start = t;
    p.end = t + d;
    speech::classify(p, "test", 0);
    u.phonemes.push_back(p);
    t += d;
  }
  u.duration = t;
  return u;
}

double fap(const speech::MouthFrame& m, int n) {
  return m.values[static_cast<size_t>(n - 1)];
}

TEST(Coarticulation, BilabialsCloseAndPausesRelax) {
  // "a m a", a long pause, "a".
  const speech::Utterance u =
      utterance({{"_", 0.3}, {"a", 0.2}, {"m", 0.05}, {"a", 0.2}, {"_", 0.6}, {"a", 0.2}});
  const speech::Coarticulator c(u);
  const double period = 1.0 / 25;
  // The bilabial is shorter than a frame; the frame nearest its centre (0.525 s) closes.
  const speech::MouthFrame closed = c.at(0.52, period);
  EXPECT_EQ(closed.closure, 1.0);
  const auto& bilabial = faps::visemeTable(1);
  for (int n : {3, 4, 5, 51, 52})
    EXPECT_DOUBLE_EQ(fap(closed, n), bilabial[static_cast<size_t>(n - 1)]) << n;
  EXPECT_EQ(closed.viseme.select1, 1);
  // In the vowels the jaw opens toward the /a/ target.
  EXPECT_GT(fap(c.at(0.4, period), 3), 0.5 * faps::visemeTable(10)[2]);
  EXPECT_EQ(c.at(0.4, period).closure, 0.0);
  // Inside the 0.6 s pause, beyond its 60 ms fades, the mouth is at rest, lips together.
  for (double t = 0.82; t <= 1.281; t += 0.04) {
    const speech::MouthFrame m = c.at(t, period);
    for (int n = 1; n <= faps::kFapCount; ++n)
      EXPECT_DOUBLE_EQ(fap(m, n), speech::restTarget()[static_cast<size_t>(n - 1)])
          << t << " FAP " << n;
    EXPECT_EQ(m.viseme.select1, 0);
  }
  // A short pause (≤ 200 ms) is not forced closed: the mouth stays in motion.
  const speech::Coarticulator shortPause(utterance({{"a", 0.2}, {"_", 0.15}, {"a", 0.2}}));
  EXPECT_GT(fap(shortPause.at(0.275, period), 3), 0.0);
}

TEST(Coarticulation, AnticipationReachesFurtherThanCarryOverAndRoundingProtrudes) {
  // A rounded vowel between two long neutral consonants: protrusion (FAP 16) 120 ms before its
  // centre exceeds that 120 ms after it (θ_anticipation < θ_carryOver).
  const speech::Coarticulator c(utterance({{"t", 0.3}, {"u:", 0.1}, {"t", 0.3}}));
  const double before = fap(c.at(0.35 - 0.12, 0.04), 16), after = fap(c.at(0.35 + 0.12, 0.04), 16);
  EXPECT_GT(before, after);
  EXPECT_GT(fap(c.at(0.35, 0.04), 16), 0.5 * faps::visemeTable(14)[15]);
  // Labiodental: the lower lip rises toward the upper teeth (FAP 5 raise_b_midlip > 0).
  const speech::Coarticulator f(utterance({{"a", 0.2}, {"f", 0.12}, {"a", 0.2}}));
  EXPECT_GT(fap(f.at(0.26, 0.04), 5), 0.6 * faps::visemeTable(2)[4]);
}

}  // namespace
