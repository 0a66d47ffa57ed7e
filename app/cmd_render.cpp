// `talkinghead render [--model FACE] --fap STREAM [--wav AUDIO] --size WxH [--out DIR]
//                     [--mp4 FILE] [--camera front|three-quarter|profile|orbit] [--frames A:B]`
// Headless and deterministic: the GPU (or lavapipe) deforms the face by each FAP frame and
// renders it (render_job.h); frames go straight to ffmpeg for the MP4 (the WAV muxed so audio
// and video start together at the first frame) and, when --out is given, to PNG files
// (frame_NNNNN.png, NNNNN = stream frame index).
#include <unistd.h>
#include <memory>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "camera_option.h"
#include "cli_values.h"
#include "commands.h"
#include "common/error.h"
#include "engine/camera.h"
#include "engine/image.h"
#include "engine_face.h"
#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"
#include "interrupt.h"
#include "play_options.h"
#include "render_job.h"
#include "video_export.h"
#include "wav_info.h"

namespace app {

namespace {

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

struct RenderArgs {
  std::string model, fap, wav, size = "512x512", out, mp4, camera = "front", frames;
  bool validation = false, allowAudioMismatch = false;
  int samples = 4;
  PlayOptions play;
};

void registerRenderCommand(CLI::App& cli) {
  auto a = std::make_shared<RenderArgs>();  // owned by the callback
  CLI::App* cmd = cli.add_subcommand(
      "render", "Render a FAP stream on a face headless: an MP4 and/or PNG frames");
  cmd->add_option("--model", a->model,
                  "face folder (or its face.json); default: the built-in face");
  cmd->add_option("--fap", a->fap, "the .fap stream")->required();
  cmd->add_option("--wav", a->wav, "audio to mux into the MP4 (its length must match the stream)");
  cmd->add_option("--size", a->size, "image size WxH")->capture_default_str();
  cmd->add_option("--out", a->out,
                  "write frame_NNNNN.png into this folder (replaced whole when the render ends)");
  cmd->add_option("--mp4", a->mp4, "encode an MP4, frames piped straight to ffmpeg");
  cmd->add_option("--camera", a->camera, "front | three-quarter | profile | orbit")
      ->capture_default_str();
  cmd->add_option("--frames", a->frames, "inclusive frame range A:B (0-based)");
  cmd->add_option("--msaa", a->samples, "samples per pixel (1 or 4)")
      ->check(CLI::IsMember({1, 4}))
      ->capture_default_str();
  cmd->add_flag("--validation", a->validation, "enable the Vulkan validation layer");
  cmd->add_flag("--allow-audio-mismatch", a->allowAudioMismatch,
                "pad or cut audio whose length differs from the stream");
  addPlayOptions(*cmd, a->play);
  cmd->callback([a] {
    namespace fs = std::filesystem;
    // Everything is read and checked before anything is written or the GPU is touched.
    if (a->out.empty() && a->mp4.empty())
      throw th::InputError("--out", 0,
                           "nothing to write: give --out DIR (PNG frames) and/or --mp4 FILE");
    const auto [width, height] = parseSize(a->size);
    const engine::CameraPreset preset = parseCameraOption(a->camera);
    const faps::FapStream stream = faps::readFap(a->fap, a->play.read);
    if (!(stream.fps > 0)) throw th::InputError(a->fap, 1, "frame rate must be positive", "FPS");
    const auto resolved = faps::resolveFrames(stream, a->play.resolve);
    const int count = static_cast<int>(resolved.size());
    const auto [first, last] = parseFrameRange(a->frames, count);
    std::optional<fs::path> wavPath;
    if (!a->wav.empty()) {
      wavPath = a->wav;
      const WavInfo info = readWavInfo(*wavPath);
      if (!a->allowAudioMismatch)
        checkAudioMatchesStream(*wavPath, info, count / stream.fps, stream.fps);
    }
    RenderRequest request;
    if (!a->mp4.empty()) {
      request.ffmpeg = findExecutable("ffmpeg");
      if (request.ffmpeg.empty())
        throw th::EnvironmentError(
            "--mp4 needs the ffmpeg executable on PATH (Debian: apt-get install ffmpeg)");
      request.mp4 = fs::path(a->mp4);
    }
    if (!a->out.empty()) request.pngDir = fs::path(a->out);
    const fs::path facePath = face::faceOrDefault(a->model, "--model");
    const face::Face face = face::loadFace(facePath);
    const faps::FaceRig rig = face::buildRig(face, a->play.rig);
    const engine::DeformableMesh mesh = toDeformableMesh(face, rig);

    request.rig = &rig;
    request.mesh = &mesh;
    request.frames = &resolved;
    request.fps = stream.fps;
    request.first = first;
    request.last = last;
    request.width = width;
    request.height = height;
    request.samples = a->samples;
    request.validation = a->validation;
    request.camera = preset;
    request.wav = wavPath;
    ProgressBar bar(last - first + 1);
    request.progress = [&bar](int done, int) { bar.update(done); };
    request.started = [&](const std::string& device) {
      std::fprintf(stderr, "render: %s on %s, %d×%d, frames %d..%d of %d at %g fps\n",
                   facePath.string().c_str(), device.c_str(), width, height, first, last, count,
                   stream.fps);
    };
    installInterruptHandlers();
    const RenderResult result = renderStream(request);
    if (a->validation && result.validationMessages > 0)
      std::fprintf(stderr, "render: %d Vulkan validation messages\n", result.validationMessages);
    if (!a->out.empty())
      std::cout << "wrote " << result.frames << " frames to " << a->out << " (" << result.seconds
                << " s)\n";
    if (!a->mp4.empty())
      std::cout << "wrote " << a->mp4 << " (" << result.frames / stream.fps << " s of video, "
                << result.seconds << " s, " << result.frames / result.seconds << " fps)\n";
  });
}

const CommandRegistrar kRegistrar(30, registerRenderCommand);
}  // namespace

}  // namespace app
