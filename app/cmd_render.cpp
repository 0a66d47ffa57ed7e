// `talkinghead render [--model FACE] --fap STREAM [--wav AUDIO] --size WxH --out DIR
//                     [--mp4 FILE] [--camera front|three-quarter|profile|orbit] [--frames A:B]`
// Headless and deterministic: the GPU (or lavapipe) deforms the face by each FAP frame and
// renders it; one PNG per frame (frame_NNNNN.png, NNNNN = stream frame index), and optionally
// an MP4 (ffmpeg) with the WAV muxed so audio and video start together at the first frame.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "commands.h"
#include "common/error.h"
#include "engine/camera.h"
#include "engine/image.h"
#include "engine/renderer.h"
#include "engine_face.h"
#include "face_folder.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"
#include "frame_range.h"
#include "frame_writer.h"
#include "play_options.h"
#include "video_export.h"
#include "wav_info.h"

namespace app {

namespace {

std::pair<int, int> parseSize(const std::string& spec) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(spec.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w < 16 || h < 16 || w > 8192 || h > 8192)
    throw th::InputError("--size", 0, "expected WxH with 16 ≤ W, H ≤ 8192, got '" + spec + "'");
  return {w, h};
}

class ProgressBar {
 public:
  explicit ProgressBar(int total) : m_total(total), m_tty(::isatty(2) != 0) {}
  void update(int done) {
    const int percent = m_total ? done * 100 / m_total : 100;
    if (!m_tty) {
      if (percent / 10 != m_lastDecile || done == m_total) {
        m_lastDecile = percent / 10;
        std::fprintf(stderr, "render: %d/%d frames (%d%%)\n", done, m_total, percent);
      }
      return;
    }
    const int width = 30, filled = width * percent / 100;
    std::fprintf(stderr, "\rrender [%.*s%*s] %d/%d", filled, "##############################",
                 width - filled, "", done, m_total);
    if (done == m_total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  int m_total;
  bool m_tty;
  int m_lastDecile = -1;
};

void registerRenderCommand(CLI::App& cli) {
  CLI::App* cmd =
      cli.add_subcommand("render", "Render a FAP stream on a face headless: PNG frames and an MP4");
  static std::string model, fap, wav, size = "512x512", out, mp4, camera = "front", frames;
  static bool validation = false, allowAudioMismatch = false;
  static int samples = 4;
  static PlayOptions play;
  cmd->add_option("--model", model, "face folder (or its face.json); default: the built-in face");
  cmd->add_option("--fap", fap, "the .fap stream")->required();
  cmd->add_option("--wav", wav, "audio to mux into the MP4 (its length must match the stream)");
  cmd->add_option("--size", size, "image size WxH")->capture_default_str();
  cmd->add_option("--out", out, "output folder for frame_NNNNN.png")->required();
  cmd->add_option("--mp4", mp4, "also encode an MP4 (needs ffmpeg on PATH)");
  cmd->add_option("--camera", camera, "front | three-quarter | profile | orbit")
      ->capture_default_str();
  cmd->add_option("--frames", frames, "inclusive frame range A:B (0-based)");
  cmd->add_option("--msaa", samples, "samples per pixel (1 or 4)")
      ->check(CLI::IsMember({1, 4}))
      ->capture_default_str();
  cmd->add_flag("--validation", validation, "enable the Vulkan validation layer");
  cmd->add_flag("--allow-audio-mismatch", allowAudioMismatch,
                "pad or cut audio whose length differs from the stream");
  addPlayOptions(*cmd, play);
  cmd->callback([] {
    namespace fs = std::filesystem;
    // Everything is read and checked before anything is written or the GPU is touched.
    const auto [width, height] = parseSize(size);
    engine::CameraPreset preset;
    try {
      preset = engine::parseCameraPreset(camera.c_str());
    } catch (const std::invalid_argument& e) {
      throw th::InputError("--camera", 0, e.what());
    }
    const faps::FapStream stream = faps::readFap(fap, play.read);
    if (!(stream.fps > 0)) throw th::InputError(fap, 1, "frame rate must be positive", "FPS");
    const auto resolved = faps::resolveFrames(stream, play.resolve);
    const int count = static_cast<int>(resolved.size());
    const auto [first, last] = parseFrameRange(frames, count);
    std::optional<fs::path> wavPath;
    if (!wav.empty()) {
      wavPath = wav;
      const WavInfo info = readWavInfo(*wavPath);
      if (!allowAudioMismatch)
        checkAudioMatchesStream(*wavPath, info, count / stream.fps, stream.fps);
    }
    fs::path ffmpeg;
    if (!mp4.empty()) {
      ffmpeg = findExecutable("ffmpeg");
      if (ffmpeg.empty())
        throw th::EnvironmentError(
            "--mp4 needs the ffmpeg executable on PATH (Debian: apt-get install ffmpeg)");
    }
    const fs::path facePath = faceOrDefault(model, "--model");
    const Face face = loadFace(facePath);
    const faps::FaceRig rig = buildRig(face, play.rig);
    const engine::DeformableMesh mesh = toDeformableMesh(face, rig);
    const engine::Box box = faceBox(rig);

    engine::RendererOptions ro;
    ro.width = width;
    ro.height = height;
    ro.samples = samples;
    ro.validation = validation;
    engine::Renderer renderer(ro);
    std::fprintf(stderr, "render: %s on %s (%s), %d×%d, frames %d..%d of %d at %g fps\n",
                 facePath.string().c_str(), renderer.device().name.c_str(),
                 renderer.device().type.c_str(), width, height, first, last, count, stream.fps);
    renderer.setMesh(mesh);

    std::error_code ec;
    fs::create_directories(out, ec);
    if (!fs::is_directory(out))
      throw th::EnvironmentError("cannot create the output folder " + out);
    const float aspect = static_cast<float>(width) / static_cast<float>(height);
    ProgressBar bar(last - first + 1);
    FrameWriter writer;  // atomic PNG writes on a worker thread; its destructor drains the queue
    const auto start = std::chrono::steady_clock::now();
    for (int i = first; i <= last; ++i) {
      const auto values = faps::lowLevelValues(resolved[static_cast<size_t>(i)]);
      const engine::Camera cam = engine::presetCamera(preset, box, aspect, i, count);
      const engine::RgbaImage* image = nullptr;
      try {
        image = &renderer.render(frameInput(rig, values), cam);
      } catch (const th::EnvironmentError& e) {
        // A lost or hung device: what is on disk stays valid, and no MP4 is started.
        throw th::EnvironmentError(std::string(e.what()) + "; stopped at frame " +
                                   std::to_string(i) + ", " + std::to_string(i - first) +
                                   " complete frames are in " + out +
                                   (mp4.empty() ? "" : ", no MP4 written"));
      }
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", i);
      writer.push(fs::path(out) / name, *image);  // encoded while the next frame renders
      bar.update(i - first + 1);
    }
    writer.finish();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (validation && renderer.validationMessageCount() > 0)
      std::fprintf(stderr, "render: %d Vulkan validation messages\n",
                   renderer.validationMessageCount());
    std::cout << "wrote " << (last - first + 1) << " frames to " << out << " (" << seconds
              << " s)\n";
    if (!mp4.empty()) {
      Mp4Job job;
      job.framesDir = out;
      job.firstFrame = first;
      job.frameCount = last - first + 1;
      job.fps = stream.fps;
      job.wav = wavPath;
      job.audioOffsetSeconds = first / stream.fps;
      job.output = mp4;
      encodeMp4(ffmpeg, job);
      std::cout << "wrote " << mp4 << " (" << job.frameCount / stream.fps << " s)\n";
    }
  });
}

const CommandRegistrar kRegistrar(30, registerRenderCommand);
}  // namespace

}  // namespace app
