#include <gtest/gtest.h>

#include <bitset>
#include <map>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/text_lines.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"
#include "test_support.h"

namespace {

using faps::FapStream;

std::string mask(std::initializer_list<int> faps, int tokens = 68) {
  std::string s;
  for (int k = 1; k <= tokens; ++k) {
    bool on = std::find(faps.begin(), faps.end(), k) != faps.end();
    s += (k > 1 ? " " : "") + std::string(on ? "1" : "0");
  }
  return s;
}

// The worked example of mpeg4-fa.md §4, rewritten.
const std::string kExample = "# example: open jaw + stretch corners\n2.1 example 25 3\n" +
                             mask({3, 6, 7}) + "\n0 0 0 0\n" + mask({3, 6, 7}) + "\n1 300 60 60\n" +
                             mask({3, 6, 7, 31}) + "\n2 600 120 120 200\n";

std::string errorOf(const std::string& text, const faps::FapReadOptions& o = {}) {
  try {
    faps::parseFap(text, "bad.fap", o);
  } catch (const th::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

TEST(FapReader, ParsesTheReferenceExample) {
  FapStream s = faps::parseFap(kExample, "example.fap");
  EXPECT_EQ(s.version, "2.1");
  EXPECT_EQ(s.name, "example");
  EXPECT_EQ(s.fps, 25);
  ASSERT_EQ(s.frames.size(), 3u);
  EXPECT_EQ(s.frames[2].values[2], 600);
  EXPECT_EQ(s.frames[2].values[5], 120);
  EXPECT_EQ(s.frames[2].values[30], 200);
  EXPECT_FALSE(s.frames[1].mask[30]);
  EXPECT_DOUBLE_EQ(s.durationSeconds(), 3 / 25.0);
}

TEST(FapReader, CrlfTabsCommentsAnywhereAndSpacedNames) {
  std::string text = kExample;
  // CRLF, TABs, a comment and blank lines between frames, a name with spaces.
  std::string crlf;
  for (char c : text) {
    if (c == '\n')
      crlf += "\r\n";
    else if (c == ' ')
      crlf += '\t';
    else
      crlf += c;
  }
  crlf.replace(crlf.find("example\t25"), 7, "my  example");
  size_t second = crlf.find("\r\n", crlf.find("0\t0\t0\t0")) + 2;
  crlf.insert(second, "# between frames\r\n\r\n");
  FapStream s = faps::parseFap(crlf, "crlf.fap");
  EXPECT_EQ(s.name, "my  example");
  ASSERT_EQ(s.frames.size(), 3u);
  EXPECT_EQ(s.frames[1].values[2], 300);
}

TEST(FapReader, HighLevelFapsInBothForms) {
  const std::string wide = "2.1 hl 25 2\n" + mask({1, 2, 3}) + "\n0 3 7 40 0 1 50 6 10 0 0 100\n" +
                           mask({1}) + "\n1 1 0 63 1\n";
  FapStream s = faps::parseFap(wide, "wide.fap");
  EXPECT_EQ(s.frames[0].viseme.select1, 3);
  EXPECT_EQ(s.frames[0].viseme.select2, 7);
  EXPECT_EQ(s.frames[0].viseme.blend, 40);
  EXPECT_EQ(s.frames[0].expression.select1, 1);
  EXPECT_EQ(s.frames[0].expression.intensity1, 50);
  EXPECT_EQ(s.frames[0].expression.select2, 6);
  EXPECT_EQ(s.frames[0].expression.intensity2, 10);
  EXPECT_EQ(s.frames[0].values[2], 100);
  EXPECT_FALSE(s.frames[0].compactHighLevel);
  const std::string compact = "2.1 hl 25 1\n" + mask({1, 2, 3}, 69) + "\n0 4 2 100\n";
  FapStream c = faps::parseFap(compact, "compact.fap");
  EXPECT_TRUE(c.frames[0].compactHighLevel);
  EXPECT_EQ(c.frames[0].viseme.select1, 4);
  EXPECT_EQ(c.frames[0].viseme.blend, 63);
  EXPECT_EQ(c.frames[0].expression.select1, 2);
  EXPECT_EQ(c.frames[0].expression.intensity1, 63);
  EXPECT_EQ(c.maskTokens, 69);
}

TEST(FapReader, MalformedInputGetsFileAndLine) {
  const std::string h = "2.1 t 25 1\n";
  EXPECT_NE(errorOf("").find("empty"), std::string::npos);
  EXPECT_NE(errorOf("2.1 t 25\n").find("bad.fap:1"),
            std::string::npos);  // too few header tokens? 3 ok
  EXPECT_NE(errorOf("x t 25 1\n" + mask({3}) + "\n0 5\n").find("VERSION"), std::string::npos);
  EXPECT_NE(errorOf("2.1 t abc 1\n" + mask({3}) + "\n0 5\n").find("FPS"), std::string::npos);
  EXPECT_NE(errorOf("2.1 t 25 -1\n").find("NFRAMES"), std::string::npos);
  // Truncated: a mask line without its value line.
  EXPECT_NE(errorOf(h + mask({3})).find("bad.fap:2: truncated"), std::string::npos);
  // Mask of the wrong length.
  EXPECT_NE(errorOf(h + "0 0 1\n0 5\n").find("bad.fap:2"), std::string::npos);
  EXPECT_NE(errorOf(h + mask({3}) + " 0 0\n0 5\n").find("70 tokens"), std::string::npos);
  // Bad mask token.
  std::string m = mask({3});
  m[0] = '2';
  EXPECT_NE(errorOf(h + m + "\n0 5\n").find("mask token 1"), std::string::npos);
  // Values that are not integers / not finite.
  EXPECT_NE(errorOf(h + mask({3}) + "\n0 5.5\n").find("bad.fap:3: FAP 3 (open_jaw)"),
            std::string::npos);
  EXPECT_NE(errorOf(h + mask({3}) + "\n0 inf\n").find("not a finite number"), std::string::npos);
  EXPECT_NE(errorOf(h + mask({3}) + "\n0 nan\n").find("bad.fap:3"), std::string::npos);
  EXPECT_NE(errorOf(h + mask({3}) + "\n0 -inf\n").find("bad.fap:3"), std::string::npos);
  EXPECT_NE(errorOf(h + mask({3}) + "\n0 abc\n").find("bad.fap:3"), std::string::npos);
  // Value count does not match the mask.
  EXPECT_NE(errorOf(h + mask({3, 4}) + "\n0 5\n").find("expected 2"), std::string::npos);
  EXPECT_NE(errorOf(h + mask({3}) + "\n0 5 6\n").find("bad.fap:3"), std::string::npos);
  // Frame numbers.
  EXPECT_NE(errorOf(h + mask({3}) + "\n-1 5\n").find("frame number"), std::string::npos);
  EXPECT_NE(errorOf("2.1 t 25 2\n" + mask({3}) + "\n3 5\n" + mask({3}) + "\n3 6\n")
                .find("does not increase"),
            std::string::npos);
  // Frame count disagrees with the header.
  EXPECT_NE(
      errorOf("2.1 t 25 5\n" + mask({3}) + "\n0 5\n").find("declares 5 frames but the file has 1"),
      std::string::npos);
  // High-level fields out of range.
  EXPECT_NE(errorOf(h + mask({1}) + "\n0 15 0 0 0\n").find("viseme_select1"), std::string::npos);
  EXPECT_NE(errorOf(h + mask({2}) + "\n0 1 64 0 0 0 0\n").find("expression_intensity1"),
            std::string::npos);
}

TEST(FapReader, OptionsRelaxFractionsAndCounts) {
  const std::string h = "2.1 t 25 3\n";
  faps::FapReadOptions o;
  o.allowFractional = true;
  o.allowFrameCountMismatch = true;
  FapStream s = faps::parseFap(h + mask({3}) + "\n0 5.5\n", "ok.fap", o);
  EXPECT_EQ(s.frames[0].values[2], 5.5);
}

TEST(FapWriter, RoundTripIsExact) {
  const std::string text = "2.1 name with spaces 12.5 3\n" + mask({1, 2, 3, 48}) +
                           "\n0 3 7 40 0 1 50 6 10 0 0 100 -56298\n" + mask({3}) + "\n1 7\n" +
                           mask({1}) + "\n4 1 0 63 1\n";
  FapStream a = faps::parseFap(text, "a.fap");
  const std::string once = faps::formatFap(a);
  FapStream b = faps::parseFap(once, "b.fap");
  EXPECT_EQ(faps::formatFap(b), once);
  EXPECT_EQ(b.name, "name with spaces");
  EXPECT_EQ(b.fps, 12.5);
  ASSERT_EQ(b.frames.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(a.frames[i].mask, b.frames[i].mask);
    EXPECT_EQ(a.frames[i].values, b.frames[i].values);
    EXPECT_EQ(a.frames[i].frameNumber, b.frames[i].frameNumber);
  }
  EXPECT_EQ(b.frames[2].viseme.define, 1);
}

TEST(FapResolve, HoldZeroAndGaps) {
  const std::string text = "2.1 g 25 2\n" + mask({3, 4}) + "\n0 100 50\n" + mask({3}) + "\n3 200\n";
  FapStream s = faps::parseFap(text, "g.fap");
  EXPECT_EQ(s.frameSpan(), 4);
  auto hold = faps::resolveFrames(s);
  ASSERT_EQ(hold.size(), 4u);
  EXPECT_EQ(hold[1].values[2], 100);  // gap holds
  EXPECT_EQ(hold[3].values[2], 200);
  EXPECT_EQ(hold[3].values[3], 50);  // FAP 4 masked out: held
  faps::ResolveOptions zero;
  zero.maskPolicy = faps::MaskPolicy::Zero;
  auto z = faps::resolveFrames(s, zero);
  EXPECT_EQ(z[1].values[2], 0);
  EXPECT_EQ(z[3].values[3], 0);
}

TEST(FapResolve, LipCouplingFillsUnsentPartner) {
  const std::string text =
      "2.1 l 25 1\n" + mask({4, 53, 12}) + "\n0 10 20 30\n";  // FAP order: 4 = 10, 12 = 20, 53 = 30
  FapStream s = faps::parseFap(text, "l.fap");
  auto r = faps::resolveFrames(s);
  EXPECT_EQ(r[0].values[50], 10);  // 51 from 4
  EXPECT_EQ(r[0].values[5], 30);   // 6 from 53
  EXPECT_EQ(r[0].values[58], 20);  // 59 from 12
  faps::ResolveOptions off;
  off.lipCoupling = false;
  EXPECT_EQ(faps::resolveFrames(s, off)[0].values[50], 0);
}

TEST(HighLevel, VisemeBlendFollowsTheStandard) {
  faps::ResolvedFrame f;
  f.hasViseme = true;
  f.viseme = {10, 14, 0, 0};  // blend 0: pure viseme 2
  auto v = faps::lowLevelValues(f);
  EXPECT_EQ(v[2], faps::visemeTable(14)[2]);
  f.viseme.blend = 63;
  f.values[2] = 5;  // low-level FAPs of the frame add on top
  v = faps::lowLevelValues(f);
  EXPECT_EQ(v[2], faps::visemeTable(10)[2] + 5);
  faps::ResolvedFrame e;
  e.hasExpression = true;
  e.expression = {1, 63, 6, 63, 0, 0};
  v = faps::lowLevelValues(e);
  EXPECT_EQ(v[2], faps::expressionTable(1)[2] + faps::expressionTable(6)[2]);
  for (int k = 1; k < faps::kVisemeCount; ++k) {
    double sum = 0;
    for (double x : faps::visemeTable(k)) sum += std::abs(x);
    EXPECT_GT(sum, 0) << "viseme " << k << " does nothing";
  }
}

// Independent, naive reading of a shared file: non-comment lines after the header pair up as
// (mask, values); the union of mask tokens gives the FAPs used.
struct NaiveCount {
  int frames = 0;
  std::bitset<68> used;
  int firstFrame = -1, lastFrame = -1;
};
NaiveCount naive(const std::string& text) {
  NaiveCount n;
  int content = 0;
  for (const auto& line : th::splitLines(text)) {
    auto tok = th::splitTokens(line.text);
    if (tok.empty() || tok[0][0] == '#') continue;
    if (content++ == 0) continue;  // header
    if (content % 2 == 0) {
      for (size_t k = 0; k < 68 && k < tok.size(); ++k)
        if (tok[k] == "1") n.used.set(k);
      ++n.frames;
    } else {
      int f = std::stoi(std::string(tok[0]));
      if (n.firstFrame < 0) n.firstFrame = f;
      n.lastFrame = f;
    }
  }
  return n;
}

class SharedStreams : public ::testing::TestWithParam<std::string> {};

TEST_P(SharedStreams, ParsesAndMatchesANaiveCount) {
  TH_REQUIRE_SHARED(path, "faps/" + GetParam());
  const std::string text = th::readWholeFile(path);
  FapStream s = faps::readFap(path);
  NaiveCount n = naive(text);
  EXPECT_EQ(static_cast<int>(s.frames.size()), n.frames);
  EXPECT_EQ(s.declaredFrameCount, n.frames);
  EXPECT_EQ(s.fapsUsed(), n.used);
  EXPECT_EQ(s.firstFrameNumber(), n.firstFrame);
  EXPECT_EQ(s.frames.back().frameNumber, n.lastFrame);
  // Round trip through the writer preserves every frame.
  FapStream again = faps::parseFap(faps::formatFap(s), "again.fap");
  ASSERT_EQ(again.frames.size(), s.frames.size());
  for (size_t i = 0; i < s.frames.size(); ++i) {
    EXPECT_EQ(again.frames[i].values, s.frames[i].values);
    EXPECT_EQ(again.frames[i].mask, s.frames[i].mask);
  }
}

INSTANTIATE_TEST_SUITE_P(All, SharedStreams,
                         ::testing::Values("xface_joy.fap", "xface_anger.fap", "xface_hate.fap",
                                           "vreng_jag.fap", "vreng_eyes.fap", "vreng_joy.fap",
                                           "greta_AU_Interpolation_2.fap",
                                           "greta_1-Welcome_1.fap"));

TEST(SharedStreams, KnownQuirks) {
  TH_REQUIRE_SHARED(dir, "faps");
  FapStream joy = faps::readFap(dir / "xface_joy.fap");
  EXPECT_EQ(joy.frames.size(), 108u);
  EXPECT_EQ(joy.fapsUsed().count(), 42u);
  EXPECT_EQ(joy.name, "C:\\Users\\balci\\Work\\FACE\\exml2fap\\files\\TempFile");
  FapStream eyes = faps::readFap(dir / "vreng_eyes.fap");
  EXPECT_EQ(eyes.firstFrameNumber(), 1);  // one-based
  EXPECT_EQ(eyes.frameSpan(), 52);
  EXPECT_EQ(eyes.fps, 2);
  FapStream jag = faps::readFap(dir / "vreng_jag.fap");  // CRLF + TAB
  EXPECT_EQ(jag.version, "2.0");
  EXPECT_EQ(jag.fapsUsed().count(), 66u);
  EXPECT_EQ(jag.fps, 5);
  FapStream au = faps::readFap(dir / "greta_AU_Interpolation_2.fap");
  EXPECT_EQ(au.name, "AU Interpolation_2.fap");
  EXPECT_EQ(au.maskTokens, 69);
  EXPECT_EQ(au.fapsUsed().count(), 28u);
  FapStream welcome = faps::readFap(dir / "greta_1-Welcome_1.fap");
  ASSERT_EQ(welcome.frames.size(), 1u);
  EXPECT_TRUE(welcome.frames[0].compactHighLevel);
  EXPECT_EQ(welcome.frames[0].viseme.select1, 0);
}

// Issue 22, defect 18: fps 1e-300 was accepted (a 1e302 s stream), versions 3.0 and 99.5 were
// accepted, and fps 1e9 was refused as "not a positive number".
TEST(FapReader, HeaderFrameRateAndVersionAreRangeChecked) {
  const auto headerError = [](const std::string& header) {
    return errorOf(header + "\n" + mask({3}) + "\n0 10\n");
  };
  for (const char* fps : {"1e-300", "0.01", "1e9", "1001"}) {
    const std::string e = headerError(std::string("2.1 x ") + fps + " 1");
    EXPECT_NE(
        e.find("bad.fap:1: FPS: frame rate '" + std::string(fps) + "' is outside 0.1..1000 fps"),
        std::string::npos)
        << e;
  }
  EXPECT_NE(headerError("2.1 x 0 1").find("outside 0.1..1000 fps"), std::string::npos);
  EXPECT_NE(headerError("2.1 x abc 1").find("is not a number"), std::string::npos);
  for (const char* version : {"3.0", "99.5", "1.0", "2.2"}) {
    const std::string e = headerError(std::string(version) + " x 25 1");
    EXPECT_NE(
        e.find("bad.fap:1: VERSION: unsupported FAP file version '" + std::string(version) + "'"),
        std::string::npos)
        << e;
  }
  for (const char* ok : {"2.0 x 0.1 1", "2 x 1000 1", "2.1 x 25 1", "2.10 x 25 1"})
    EXPECT_NO_THROW(faps::parseFap(std::string(ok) + "\n" + mask({3}) + "\n0 10\n", "ok.fap"))
        << ok;
}

}  // namespace
