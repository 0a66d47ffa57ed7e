// `talkinghead say --text "…" | --text-file F | --phonemes F --wav A  --out DIR
//                  [--voice NAME] [--rate WPM] [--pitch P] [--fps 25] [--expression NAME:I]
//                  [--seed N] [--no-blinks] [--no-head-motion] [--model FACE]
//                  [--mp4 FILE [--size WxH] [--camera C]] [--play]`
// `talkinghead say --list-voices`
// Text → speech.wav (espeak-ng) + phonemes.json + speech.fap (coarticulated visemes, blinks,
// head motion; speech/), written into DIR as one transaction. --mp4 renders the stream with
// its audio through `render`; --play plays it in a window through `play`.
#include <unistd.h>
#include <memory>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "cli_checks.h"
#include "commands.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/staged_folder.h"
#include "face/face.h"
#include "faps/high_level.h"
#include "interrupt.h"
#include "speech/espeak_synth.h"
#include "speech/phonemes.h"
#include "speech/speech_stream.h"
#include "speech/wav_writer.h"
#include "wav_info.h"

namespace app {

namespace {

namespace fs = std::filesystem;

constexpr size_t kMaxTextBytes = 4u << 20;  // 4 MiB of text: about three days of speech

struct SayArgs {
  std::string text, textFile, phonemes, wav, out, voice = "en", expression, model, mp4,
                                                  size = "512x512", camera = "front";
  int rate = 175, pitch = 50, playFrames = 0;
  double fps = 25.0;
  unsigned long long seed = 1;
  bool noBlinks = false, noHead = false, play = false, listVoices = false;
};

// "joy:0.6" → (1, 0.6).
std::pair<int, double> parseExpression(const std::string& spec) {
  const size_t colon = spec.find(':');
  const std::string name = spec.substr(0, colon);
  int which = -1;
  for (int e = 1; e < faps::kExpressionCount; ++e)
    if (name == faps::expressionName(e)) which = e;
  if (which < 0)
    throw th::InputError(
        "--expression", 0,
        "unknown expression '" + name + "' (joy, sadness, anger, fear, disgust, surprise)");
  double intensity = 1.0;
  if (colon != std::string::npos) {
    char* end = nullptr;
    const std::string v = spec.substr(colon + 1);
    intensity = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(intensity) || intensity < 0 || intensity > 1)
      throw th::InputError("--expression", 0,
                           "intensity must be a number in [0, 1], got '" + v + "'");
  }
  return {which, intensity};
}

class Progress {
 public:
  explicit Progress(const char* what) : m_what(what), m_tty(::isatty(2) != 0) {}
  void update(double fraction) {
    const int percent = static_cast<int>(fraction * 100);
    if (percent / 10 == m_last / 10 && !(percent == 100 && m_last != 100)) return;
    m_last = percent;
    if (m_tty)
      std::fprintf(stderr, "\r%s %3d%%%s", m_what, percent, percent == 100 ? "\n" : "");
    else
      std::fprintf(stderr, "%s %d%%\n", m_what, percent);
  }

 private:
  const char* m_what;
  bool m_tty;
  int m_last = -10;
};

std::string self() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("talkinghead") : p.string();
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

int runChild(const std::string& command) {
  const int status = std::system(command.c_str());
  if (status == -1) throw th::EnvironmentError("cannot run " + command);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void runSay(const SayArgs& a) {
  if (a.listVoices) {
    for (const speech::VoiceInfo& v : speech::listVoices())
      std::cout << v.language << "\t" << v.identifier << "\t" << v.name << "\n";
    return;
  }
  // Everything is checked before anything is made.
  const int sources = !a.text.empty() + !a.textFile.empty() + !a.phonemes.empty();
  if (sources != 1)
    throw th::InputError("--text", 0, "give exactly one of --text, --text-file, --phonemes");
  if (!a.phonemes.empty() && a.wav.empty())
    throw th::InputError("--phonemes", 0, "--phonemes needs the audio it times: --wav AUDIO");
  if (a.phonemes.empty() && !a.wav.empty())
    throw th::InputError("--wav", 0, "--wav goes with --phonemes (the text path makes its own)");
  if (a.out.empty()) throw th::InputError("--out", 0, "an output folder is required");
  if (a.play && a.mp4.empty() && ::getenv("DISPLAY") == nullptr &&
      ::getenv("WAYLAND_DISPLAY") == nullptr)
    throw th::EnvironmentError("--play needs a display (DISPLAY is not set); try --mp4");
  speech::SpeechStreamOptions so;
  so.fps = a.fps;
  so.liveliness.seed = a.seed;
  so.liveliness.blinks = !a.noBlinks;
  so.liveliness.headMotion = !a.noHead;
  if (!a.expression.empty())
    std::tie(so.liveliness.expression, so.liveliness.intensity) = parseExpression(a.expression);
  std::string text = a.text;
  if (!a.textFile.empty()) text = th::readWholeFile(a.textFile, kMaxTextBytes);
  if (text.size() > kMaxTextBytes) throw th::InputError("--text", 0, "longer than 4 MiB");
  // The face's ranges of motion bound every FAP (the default face when --model is not given).
  const fs::path facePath = face::faceOrDefault(a.model, "--model");
  const faps::FaceRig rig = face::buildRig(face::loadFace(facePath));
  so.minValue = rig.minValue;
  so.maxValue = rig.maxValue;

  installInterruptHandlers();
  th::StagedFolder folder(a.out, "speech.fap", "--out");
  const fs::path wavOut = folder.path() / "speech.wav";
  speech::Utterance u;
  if (!a.phonemes.empty()) {
    const fs::path ph = a.phonemes;
    u = ph.extension() == ".json" ? speech::readPhonemesJson(ph) : speech::readPho(ph);
    const WavInfo info = readWavInfo(a.wav);
    const double audio = info.durationSeconds();
    if (audio + 1.0 / a.fps < u.duration)
      throw th::InputError(a.wav, 0,
                           "the audio lasts " + std::to_string(audio) + " s but the phonemes " +
                               std::to_string(u.duration) + " s");
    u.duration = audio;
    std::error_code ec;
    fs::copy_file(a.wav, wavOut, fs::copy_options::overwrite_existing, ec);
    if (ec) throw th::EnvironmentError("cannot copy " + a.wav + ": " + ec.message());
  } else {
    speech::SynthOptions opts;
    opts.voice = a.voice;
    opts.rate = a.rate;
    opts.pitch = a.pitch;
    opts.textName = a.textFile.empty() ? "--text" : a.textFile;
    Progress bar("say: speaking");
    opts.progress = [&bar](double f) {
      throwIfInterrupted();
      bar.update(f);
    };
    speech::WavWriter wav(wavOut, speech::sampleRate());
    speech::SynthResult r =
        speech::synthesize(text, opts, [&](const int16_t* s, size_t n) { wav.write(s, n); });
    wav.finish();
    bar.update(1.0);
    u = std::move(r.utterance);
  }
  throwIfInterrupted();
  {
    std::ofstream out(folder.path() / "phonemes.json", std::ios::binary);
    speech::writePhonemesJson(out, u);
    if (!out) throw th::EnvironmentError("cannot write phonemes.json in " + a.out);
  }
  const speech::SpeechStream stream(u, so);
  {
    std::ofstream out(folder.path() / "speech.fap", std::ios::binary);
    speech::writeSpeechFap(out, stream);
    out.close();
    if (!out) throw th::EnvironmentError("cannot write speech.fap in " + a.out + " (disk full?)");
  }
  throwIfInterrupted();
  folder.commit();
  int bilabials = 0;
  for (const auto& p : u.phonemes) bilabials += p.kind == speech::PhonemeClass::Bilabial;
  std::cout << "wrote " << a.out << ": speech.wav (" << u.duration << " s), phonemes.json ("
            << u.phonemes.size() << " phonemes, " << u.words.size() << " words, " << bilabials
            << " bilabial closures), speech.fap (" << stream.frameCount() << " frames at " << a.fps
            << " fps)\n";
  const fs::path dir = a.out;
  const std::string common = " --model " + quoted(facePath.string()) + " --fap " +
                             quoted((dir / "speech.fap").string()) + " --wav " +
                             quoted((dir / "speech.wav").string());
  if (!a.mp4.empty()) {
    const int status = runChild(quoted(self()) + " render" + common + " --size " + quoted(a.size) +
                                " --camera " + quoted(a.camera) + " --mp4 " + quoted(a.mp4));
    if (status != 0)
      throw th::EnvironmentError("render of the speech failed (exit " + std::to_string(status) +
                                 "); " + a.out + " is complete");
  }
  if (a.play) {
    const int status =
        runChild(quoted(self()) + " play" + common + " --camera " + quoted(a.camera) +
                 (a.playFrames > 0 ? " --exit-after-frames " + std::to_string(a.playFrames) : ""));
    if (status != 0)
      throw th::EnvironmentError("play failed (exit " + std::to_string(status) + ")");
  }
}

void registerSayCommand(CLI::App& cli) {
  CLI::App* cmd = cli.add_subcommand(
      "say", "Speak text (espeak-ng): speech.wav, phonemes.json and a lip-synchronised speech.fap");
  auto a = std::make_shared<SayArgs>();  // owned by the callback
  cmd->add_option("--text", a->text, "the text to speak (UTF-8)");
  cmd->add_option("--text-file", a->textFile, "a UTF-8 text file to speak (≤ 4 MiB)");
  cmd->add_option("--phonemes", a->phonemes,
                  "timed phonemes from another TTS: MBROLA .pho or phonemes.json (with --wav)");
  cmd->add_option("--wav", a->wav, "the audio the --phonemes time");
  cmd->add_option("--out", a->out, "output folder (replaced whole when done)");
  cmd->add_option("--voice", a->voice, "espeak-ng voice (say --list-voices)")
      ->capture_default_str();
  cmd->add_option("--rate", a->rate, "words per minute")
      ->check(CLI::Range(80, 450))
      ->capture_default_str();
  cmd->add_option("--pitch", a->pitch, "base pitch")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd->add_option("--fps", a->fps, "frame rate of speech.fap")
      ->check(FiniteRange(1, 240))
      ->capture_default_str();
  cmd->add_option(
      "--expression", a->expression,
      "blend an expression, NAME:INTENSITY (joy:0.6; joy sadness anger fear disgust surprise)");
  cmd->add_option("--seed", a->seed, "seed of blinks and head motion")->capture_default_str();
  cmd->add_flag("--no-blinks", a->noBlinks, "no blinks");
  cmd->add_flag("--no-head-motion", a->noHead, "no head motion");
  cmd->add_option("--model", a->model,
                  "face to bound the FAPs by and to render (default: built-in)");
  cmd->add_option("--mp4", a->mp4, "also render the speech with its audio to this MP4");
  cmd->add_option("--size", a->size, "MP4 size WxH")->capture_default_str();
  cmd->add_option("--camera", a->camera, "front | three-quarter | profile | orbit")
      ->capture_default_str();
  cmd->add_flag("--play", a->play, "play the speech in a window with its audio");
  cmd->add_flag("--list-voices", a->listVoices, "list espeak-ng's voices and exit");
  cmd->add_option("--play-frames", a->playFrames, "with --play: quit after N frames (tests)");
  cmd->callback([a] { runSay(*a); });
}

const CommandRegistrar kRegistrar(35, registerSayCommand);
}  // namespace

}  // namespace app
