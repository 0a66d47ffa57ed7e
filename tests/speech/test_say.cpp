// `talkinghead say` end to end on the default face (and on a fitted shared head, skipped
// without ../shared): the stream lasts as long as the WAV; every p/b/m closes the lips (inner
// lip distance, FPs 2.2–2.3 of the CPU-deformed face, below 5 % of MNS0 within ±1 frame of its
// midpoint), also with an expression blended in; long silences keep the mouth closed; the
// mouth opening follows the audio's loudness within ±40 ms; no FAP leaves the face's ranges
// and no triangle inverts over a minute of speech; seeded blinks; timed phonemes from
// another TTS; MP4 output; and the bad-input paths leave no output folder.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "common/json_file.h"
#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"
#include "speech/lip_sync_metrics.h"
#include "speech/phonemes.h"
#include "speech/wav_writer.h"
#include "test_support.h"
#include "wav_info.h"

namespace {

namespace fs = std::filesystem;
using th::test::CommandResult;
using th::test::runCommand;

std::string exe() {
  return th::test::talkinghead();
}

std::string q(const fs::path& p) {
  return th::test::shellQuoted(p);
}

// A face, its rig and the CPU deformation of a stream's frames.
struct Playback {
  face::Face face;
  faps::FaceRig rig;
  int upper = -1, lower = -1;  // FP 2.2, 2.3 control vertices
  explicit Playback(const fs::path& facePath)
      : face(face::loadFace(facePath)), rig(face::buildRig(face)) {
    upper = face.fdp.find("2.2")->controlVertex;
    lower = face.fdp.find("2.3")->controlVertex;
  }
  // Inner-lip gap per frame (speech/lip_sync_metrics.h), as a fraction of MNS0.
  std::vector<double> lipGap(const std::vector<faps::ResolvedFrame>& frames) const {
    std::vector<std::array<double, faps::kFapCount>> values;
    for (const auto& f : frames) values.push_back(faps::lowLevelValues(f));
    return speech::innerLipGap(rig, upper, lower, values);
  }
};

struct Said {
  speech::Utterance phonemes;
  std::vector<faps::ResolvedFrame> frames;
  faps::FapStream stream;
  app::WavInfo wav;
};

Said readSaid(const fs::path& dir) {
  Said s;
  s.phonemes = speech::readPhonemesJson(dir / "phonemes.json");
  s.stream = faps::readFap(dir / "speech.fap");
  s.frames = faps::resolveFrames(s.stream);
  s.wav = app::readWavInfo(dir / "speech.wav");
  return s;
}

const char* kText =
    "Bob bought a map of Boston. Please pass me the purple pen... "
    "Maybe my mom may come by, but probably not.";

void expectClosures(const Said& s, const Playback& pb, const std::string& what, int atLeast = 12) {
  const std::vector<double> gap = pb.lipGap(s.frames);
  int closures = 0;
  for (const auto& p : s.phonemes.phonemes) {
    if (p.kind != speech::PhonemeClass::Bilabial) continue;
    ++closures;
    const int mid = static_cast<int>(std::lround(0.5 * (p.start + p.end) * s.stream.fps));
    double best = 1e9;
    for (int i = std::max(0, mid - 1);
         i <= std::min<int>(mid + 1, static_cast<int>(gap.size()) - 1); ++i)
      best = std::min(best, gap[static_cast<size_t>(i)]);
    EXPECT_LT(best, 0.05) << what << ": '" << p.symbol << "' at " << p.start << " s";
  }
  EXPECT_GE(closures, atLeast) << what;
  // The mouth does open in between (the test would pass on a frozen face otherwise).
  EXPECT_GT(*std::max_element(gap.begin(), gap.end()), 0.25) << what;
}

TEST(Say, DefaultFaceClosesLipsOnBilabialsAndMatchesTheAudio) {
  const fs::path dir = th::test::freshTempDir("say_default");
  const CommandResult r = runCommand(exe() + " say --text '" + kText + "' --out " + q(dir / "out"));
  ASSERT_EQ(r.status, 0) << r.output;
  const Said s = readSaid(dir / "out");
  // Stream duration = WAV duration within one frame.
  EXPECT_LE(std::abs(static_cast<double>(s.frames.size()) / s.stream.fps - s.wav.durationSeconds()),
            1.0 / s.stream.fps);
  EXPECT_EQ(s.wav.channels, 1);
  EXPECT_EQ(s.wav.bitsPerSample, 16);
  const Playback pb(face::defaultFacePath());
  expectClosures(s, pb, "default face");
  // Silences longer than 200 ms: closed, beyond 60 ms from their edges.
  const std::vector<double> gap = pb.lipGap(s.frames);
  int silentFrames = 0;
  for (const auto& p : s.phonemes.phonemes) {
    if (p.kind != speech::PhonemeClass::Silence || p.end - p.start <= 0.2) continue;
    for (int i = static_cast<int>(std::ceil((p.start + 0.06) * s.stream.fps));
         i / s.stream.fps <= p.end - 0.06 && i < static_cast<int>(gap.size());
         ++i, ++silentFrames) {
      EXPECT_LT(gap[static_cast<size_t>(i)], 0.05) << "open in the pause at " << i / s.stream.fps;
    }
  }
  EXPECT_GE(silentFrames, 5);
  // FAP 1 carries the viseme (define = 1), FAP 19/20 the blinks.
  int visemes = 0;
  for (const auto& f : s.stream.frames) visemes += f.mask[0] && f.viseme.select1 > 0;
  EXPECT_GT(visemes, static_cast<int>(s.stream.frames.size()) / 3);
}

TEST(Say, ExpressionKeepsClosuresAndSeedsRepeat) {
  const fs::path dir = th::test::freshTempDir("say_expression");
  CommandResult r = runCommand(exe() + " say --text '" + kText +
                               "' --expression joy:0.8 --seed 7 --out " + q(dir / "a"));
  ASSERT_EQ(r.status, 0) << r.output;
  const Said s = readSaid(dir / "a");
  const Playback pb(face::defaultFacePath());
  expectClosures(s, pb, "joy:0.8");
  ASSERT_TRUE(s.stream.frames[0].mask[1]);
  EXPECT_EQ(s.stream.frames[0].expression.select1, 1);
  // Same seed: the same stream; another seed: other blinks.
  r = runCommand(exe() + " say --text '" + kText + "' --expression joy:0.8 --seed 7 --out " +
                 q(dir / "b"));
  ASSERT_EQ(r.status, 0) << r.output;
  r = runCommand(exe() + " say --text '" + kText + "' --expression joy:0.8 --seed 8 --out " +
                 q(dir / "c"));
  ASSERT_EQ(r.status, 0) << r.output;
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(bytes(dir / "a" / "speech.fap"), bytes(dir / "b" / "speech.fap"));
  EXPECT_NE(bytes(dir / "a" / "speech.fap"), bytes(dir / "c" / "speech.fap"));
  // Blinks: the upper lids close fully (FAP 19 at the face's range or IRISD0) at least once.
  double lid = 0;
  for (const auto& f : s.frames) lid = std::max(lid, f.values[18]);
  EXPECT_GE(lid, 0.99 * std::min(1024.0, pb.rig.maxValue[18]));
}

// Mouth opening against the audio's RMS envelope, both at 100 Hz: the cross-correlation peaks
// within ±40 ms (ITU-R BT.1359: detectable from +45 ms audio-first / −125 ms video-first).
TEST(Say, MouthOpeningFollowsTheAudioWithin40ms) {
  const fs::path dir = th::test::freshTempDir("say_lag");
  const CommandResult r = runCommand(
      exe() + " say --fps 100 --no-head-motion --no-blinks --text '" + kText +
      " Open your mouth wide and say ah, oh, and ee, all day long.' --out " + q(dir / "out"));
  ASSERT_EQ(r.status, 0) << r.output;
  const Said s = readSaid(dir / "out");
  const Playback pb(face::defaultFacePath());
  const std::vector<double> mouth = pb.lipGap(s.frames);
  std::ifstream in(dir / "out" / "speech.wav", std::ios::binary);
  in.seekg(s.wav.dataOffset);
  std::vector<int16_t> pcm(static_cast<size_t>(s.wav.frameCount));
  in.read(reinterpret_cast<char*>(pcm.data()), static_cast<std::streamsize>(pcm.size() * 2));
  const std::vector<double> env = speech::rmsEnvelope(pcm, s.wav.sampleRate, 100.0, mouth.size());
  const speech::LagResult lag = speech::correlationLag(env, mouth, 30);  // ±300 ms
  const int bestLag = lag.lag;
  std::printf("mouth vs audio: peak correlation %.3f at %+d ms\n", lag.peak, bestLag * 10);
  EXPECT_LE(std::abs(bestLag), 4) << "lag " << bestLag * 10 << " ms";
  EXPECT_GT(lag.peak, 0.3) << "the mouth does not follow the audio at all";
}

TEST(Say, MinuteOfSpeechStaysInRangeWithoutInvertedTriangles) {
  const fs::path dir = th::test::freshTempDir("say_minute");
  std::string text;
  while (text.size() < 900)
    text += "The quick brown fox jumps over the lazy dog, while Bob buys apples and plums. ";
  std::ofstream(dir / "text.txt") << text;
  const CommandResult r = runCommand(exe() + " say --text-file " + q(dir / "text.txt") +
                                     " --expression surprise:1 --out " + q(dir / "out"));
  ASSERT_EQ(r.status, 0) << r.output;
  const Said s = readSaid(dir / "out");
  EXPECT_GT(s.wav.durationSeconds(), 55.0);
  const Playback pb(face::defaultFacePath());
  const auto& F = pb.face.mesh.F;
  auto normals = [&](const faps::MatX3d& V) {
    faps::MatX3d n(F.rows(), 3);
    for (int t = 0; t < F.rows(); ++t)
      n.row(t) = (V.row(F(t, 1)) - V.row(F(t, 0))).cross(V.row(F(t, 2)) - V.row(F(t, 0)));
    return n;
  };
  const faps::MatX3d rest = normals(pb.rig.neutral);
  faps::MatX3d out;
  int inverted = 0, outOfRange = 0;
  for (const auto& f : s.frames) {
    for (int k = 2; k < faps::kFapCount; ++k)
      outOfRange += f.values[static_cast<size_t>(k)] < pb.rig.minValue[static_cast<size_t>(k)] ||
                    f.values[static_cast<size_t>(k)] > pb.rig.maxValue[static_cast<size_t>(k)];
    pb.rig.deform(faps::lowLevelValues(f), out);
    const faps::MatX3d n = normals(out);
    int here = 0;
    for (int t = 0; t < F.rows(); ++t) here += rest.row(t).dot(n.row(t)) < 0;
    if (here > 0 && inverted == 0) {
      std::string v;
      for (int k = 2; k < faps::kFapCount; ++k)
        if (f.values[static_cast<size_t>(k)] != 0)
          v += " " + std::to_string(k + 1) + ":" +
               std::to_string(static_cast<int>(f.values[static_cast<size_t>(k)]));
      ADD_FAILURE() << here << " triangles inverted at frame " << (&f - &s.frames[0]) << ", FAPs"
                    << v;
    }
    inverted += here;
  }
  EXPECT_EQ(outOfRange, 0);
  EXPECT_EQ(inverted, 0);
}

TEST(Say, FittedSharedHeadClosesLips) {
  TH_REQUIRE_SHARED(head, "heads/ict_neutral.obj");
  TH_REQUIRE_SHARED(landmarks, "heads/ict_neutral.landmarks.json");
  const fs::path dir = th::test::freshTempDir("say_fitted");
  CommandResult r = runCommand(exe() + " fit --input " + q(head) + " --landmarks " + q(landmarks) +
                               " --out " + q(dir / "face"));
  ASSERT_EQ(r.status, 0) << r.output;
  r = runCommand(exe() + " say --model " + q(dir / "face") + " --text '" + kText + "' --out " +
                 q(dir / "out"));
  ASSERT_EQ(r.status, 0) << r.output;
  expectClosures(readSaid(dir / "out"), Playback(dir / "face"), "fitted ict_neutral");
}

TEST(Say, TimedPhonemesFromAnotherTtsAndMp4) {
  if (runCommand("command -v ffprobe").status != 0)
    GTEST_SKIP() << "ffprobe (ffmpeg) not installed";
  const fs::path dir = th::test::freshTempDir("say_pho");
  // A voice made by say itself stands in for another TTS: its WAV, and its phonemes as .pho.
  CommandResult r =
      runCommand(exe() + " say --text 'Mama bought a big map.' --out " + q(dir / "tts"));
  ASSERT_EQ(r.status, 0) << r.output;
  const speech::Utterance u = speech::readPhonemesJson(dir / "tts" / "phonemes.json");
  {
    std::ofstream pho(dir / "x.pho");
    pho << "; from phonemes.json\n";
    for (const auto& p : u.phonemes)
      pho << p.symbol << " " << (p.end - p.start) * 1000 << " 50 110\n";
  }
  r = runCommand(exe() + " say --phonemes " + q(dir / "x.pho") + " --wav " +
                 q(dir / "tts" / "speech.wav") + " --out " + q(dir / "out") + " --mp4 " +
                 q(dir / "say.mp4") + " --size 96x96");
  ASSERT_EQ(r.status, 0) << r.output;
  const Said s = readSaid(dir / "out");
  EXPECT_EQ(s.phonemes.phonemes.size(), u.phonemes.size());
  expectClosures(s, Playback(face::defaultFacePath()), ".pho input",
                 6);  // M-a-m-a b-ought b-ig m-a-p
  const CommandResult probe = runCommand(
      "ffprobe -v error -select_streams a:0 -show_entries stream=duration -of default=nw=1:nk=1 " +
      q(dir / "say.mp4"));
  ASSERT_EQ(probe.status, 0) << probe.output;
  EXPECT_NEAR(std::atof(probe.output.c_str()), s.wav.durationSeconds(), 0.1);
}

// --play opens `play`'s window with the speech and its audio (under Xvfb here, quitting after
// 5 frames as only a test does).
TEST(Say, PlaysInAWindowUnderXvfb) {
  if (runCommand("command -v xvfb-run").status != 0) GTEST_SKIP() << "xvfb-run not installed";
  const fs::path dir = th::test::freshTempDir("say_play");
  const CommandResult r =
      runCommand("timeout 120 xvfb-run -a " + exe() +
                 " say --text 'Hello, Bob.' --play --play-frames 5 --out " + q(dir / "out"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("presented"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "speech.fap"));
}

TEST(Say, BadInputIsRefusedWithoutOutput) {
  const fs::path dir = th::test::freshTempDir("say_bad");
  const std::string out = " --out " + q(dir / "out");
  struct Case {
    std::string args, expect;
  };
  std::ofstream(dir / "neg.pho") << "_ 50\na -20\n";
  std::ofstream(dir / "unk.pho") << "_ 50\na 80\n§ 20\n";
  std::ofstream(dir / "long.pho") << "_ 50\na 8000\n";
  std::ofstream(dir / "bad.txt", std::ios::binary) << "caf\xe9";
  {
    speech::WavWriter wav(dir / "short.wav", 16000);  // 0.5 s of silence
    const std::vector<int16_t> silence(8000, 0);
    wav.write(silence.data(), silence.size());
    wav.finish();
  }
  const Case cases[] = {
      {"--text ''", "give exactly one"},
      {"--text '?!... ,'", "nothing to say"},
      {"--text-file " + q(dir / "bad.txt"), "UTF-8"},
      {"--text hello --voice englsh", "close matches"},
      {"--text hello --rate 20", "--rate"},
      {"--text hello --fps nan", "--fps"},
      {"--text hello --expression glee:0.5", "unknown expression"},
      {"--text hello --expression joy:2", "intensity"},
      {"--phonemes " + q(dir / "neg.pho") + " --wav " + q(dir / "short.wav"), "neg.pho:2"},
      {"--phonemes " + q(dir / "unk.pho") + " --wav " + q(dir / "short.wav"), "unk.pho:3"},
      {"--phonemes " + q(dir / "long.pho") + " --wav " + q(dir / "short.wav"), "audio lasts"},
      {"--phonemes " + q(dir / "long.pho"), "--wav"},
  };
  for (const Case& c : cases) {
    const CommandResult r = runCommand(exe() + " say " + c.args + out);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.args;
    for (const auto& e : fs::directory_iterator(dir))
      EXPECT_NE(e.path().filename().string().rfind(".tmp-", 0), 0u) << "left " << e.path();
  }
  // Voices are listed (five tested languages among them).
  const CommandResult voices = runCommand(exe() + " say --list-voices");
  ASSERT_EQ(voices.status, 0) << voices.output;
  for (const char* lang : {"\nen", "\nde", "\nfr", "\nes", "\nhu"})
    EXPECT_NE(("\n" + voices.output).find(lang), std::string::npos) << lang;
}

}  // namespace
