// bench_say: speech per language — time of text → WAV + phonemes + FAP stream for about 30 s of
// speech (target ≤ 2 s), bilabial closures hit (inner-lip gap < 5 % of MNS0 within ±1 frame of
// the phoneme's midpoint, default face), the lip-sync lag (cross-correlation of mouth opening and
// audio RMS at 100 Hz, target within ±40 ms), and `say --mp4` of the English text at 512²
// end to end (target ≤ 30 s on 2 cores).
//   bench_say [--no-mp4]
// Not a test: prints figures.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"
#include "speech/espeak_synth.h"
#include "speech/lip_sync_metrics.h"
#include "speech/speech_stream.h"
#include "speech/wav_writer.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string repeatTo(const std::string& sentence, int words) {
  std::string out;
  int n = 0;
  while (n < words) {
    out += sentence + " ";
    std::istringstream in(sentence);
    for (std::string w; in >> w;) ++n;
  }
  return out;
}

std::vector<std::array<double, faps::kFapCount>> lowLevel(const std::string& fapText) {
  const faps::FapStream s = faps::parseFap(fapText, "speech.fap");
  std::vector<std::array<double, faps::kFapCount>> out;
  for (const auto& f : faps::resolveFrames(s)) out.push_back(faps::lowLevelValues(f));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const bool mp4 = !(argc > 1 && !std::strcmp(argv[1], "--no-mp4"));
  const std::pair<const char*, const char*> texts[] = {
      {"en", "Peter bought a map of Boston, and my mother baked plum pies. Maybe we can come by?"},
      {"de", "Meine Mutter baut ein schönes Boot, und Peter malt bunte Bilder am Morgen."},
      {"fr", "Mon père boit un bon vin blanc, et ma mère prépare une pomme au beurre."},
      {"es", "Mi madre bebe un poco de vino blanco, y Pablo compra pan en el mercado."},
      {"hu", "A mama megmosta a piros almát, és Péter bement a boltba kenyérért."}};
  try {
    const face::Face face = face::loadFace(face::defaultFacePath());
    const faps::FaceRig rig = face::buildRig(face);
    const int upper = face.fdp.find("2.2")->controlVertex,
              lower = face.fdp.find("2.3")->controlVertex;
    const fs::path dir = fs::temp_directory_path() / ("bench_say_" + std::to_string(getpid()));
    fs::create_directories(dir);
    std::printf(
        "bench_say: default face; closures = p/b/m with inner-lip gap < 5 %% MNS0 within ±1 "
        "frame\n");
    std::printf("%5s %9s %9s %10s %9s %10s %9s\n", "voice", "speech s", "make s", "closures",
                "lag ms", "corr", "frames");
    for (auto [voice, sentence] : texts) {
      const std::string text = repeatTo(sentence, 88);
      speech::SpeechStreamOptions so;
      so.minValue = rig.minValue;
      so.maxValue = rig.maxValue;
      // Text → WAV (on disk) + phonemes + FAP stream, timed together.
      const auto t0 = Clock::now();
      std::vector<int16_t> pcm;
      speech::WavWriter wav(dir / "speech.wav", speech::sampleRate());
      speech::SynthOptions opts;
      opts.voice = voice;
      const speech::SynthResult r = speech::synthesize(text, opts, [&](const int16_t* p, size_t n) {
        wav.write(p, n);
        pcm.insert(pcm.end(), p, p + n);
      });
      wav.finish();
      const std::string json = speech::phonemesJson(r.utterance);
      std::ostringstream fap;
      speech::writeSpeechFap(fap, speech::SpeechStream(r.utterance, so));
      const double makeSeconds = since(t0);
      // Closures at 25 fps.
      const std::vector<double> gap = speech::innerLipGap(rig, upper, lower, lowLevel(fap.str()));
      int bilabials = 0, closed = 0;
      for (const auto& p : r.utterance.phonemes) {
        if (p.kind != speech::PhonemeClass::Bilabial) continue;
        ++bilabials;
        const int mid = static_cast<int>(std::lround(0.5 * (p.start + p.end) * so.fps));
        bool hit = false;
        for (int i = std::max(0, mid - 1);
             i <= std::min<int>(mid + 1, static_cast<int>(gap.size()) - 1); ++i)
          hit |= gap[static_cast<size_t>(i)] < 0.05;
        closed += hit;
      }
      // Lag at 100 Hz, without blinks and head motion (they move no lip).
      speech::SpeechStreamOptions fine = so;
      fine.fps = 100;
      fine.liveliness.blinks = fine.liveliness.headMotion = false;
      std::ostringstream fap100;
      speech::writeSpeechFap(fap100, speech::SpeechStream(r.utterance, fine));
      const std::vector<double> mouth =
          speech::innerLipGap(rig, upper, lower, lowLevel(fap100.str()));
      const speech::LagResult lag = speech::correlationLag(
          speech::rmsEnvelope(pcm, r.sampleRate, 100.0, mouth.size()), mouth, 30);
      std::printf("%5s %9.1f %9.2f %5d/%-4d %9d %10.2f %9zu\n", voice, r.utterance.duration,
                  makeSeconds, closed, bilabials, lag.lag * 10, lag.peak, gap.size());
      std::fflush(stdout);
      (void)json;
    }
    if (mp4) {
      std::FILE* f = std::fopen((dir / "en.txt").c_str(), "w");
      std::fputs(repeatTo(texts[0].second, 88).c_str(), f);
      std::fclose(f);
      const std::string cmd = std::string(TH_TALKINGHEAD_EXE) + " say --text-file '" +
                              (dir / "en.txt").string() + "' --out '" + (dir / "say").string() +
                              "' --mp4 '" + (dir / "say.mp4").string() +
                              "' --size 512x512 >/dev/null 2>&1";
      const auto t0 = Clock::now();
      const int status = std::system(cmd.c_str());
      std::printf("say --mp4 (en, 512², the built-in face): %.1f s end to end (exit %d)\n",
                  since(t0), status);
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_say: %s\n", e.what());
    return 1;
  }
  return 0;
}
