// bench_render_video: how close `render --mp4` comes to the speed its two stages allow.
//   bench_render_video [--frames N] [--sizes 512,1024] [--fap STREAM] [--face FACE]
// On the same frames of the default face (content/faps/demo.fap, looped to N frames), in one run:
//   loop      the GPU loop alone: deform + render + readback (engine::Renderer), frames kept;
//   encoder   ffmpeg alone encoding those kept frames from raw RGBA (app::Mp4Encoder, the same
//             settings as render);
//   e2e       app::renderStream with --mp4 (what `render --mp4` runs after loading the face);
//   e2e+png   the same with PNG frames written too (--out);
//   before    the previous pipeline: PNG frames first, then ffmpeg reading the PNG files.
// On a CPU device (lavapipe) both stages share the cores, so the limit is the two back to back,
// 1 / (1/loop + 1/encoder); e2e is printed as a fraction of it (target ≥ 0.8).
// Not a test: prints figures. Peak memory: this process (maxrss) and its children (ffmpeg).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/renderer.h"
#include "engine_face.h"
#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"
#include "render_job.h"
#include "video_export.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

long maxRssMiB(int who) {
  rusage ru{};
  getrusage(who, &ru);
  return ru.ru_maxrss / 1024;
}

}  // namespace

int main(int argc, char** argv) {
  int frameCount = 150;
  std::vector<int> sizes = {512, 1024};
  std::string fapPath = std::string(TH_SOURCE_DIR) + "/content/faps/demo.fap", facePath;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--frames")) {
      frameCount = std::max(10, std::atoi(argv[i + 1]));
    } else if (!std::strcmp(argv[i], "--fap")) {
      fapPath = argv[i + 1];
    } else if (!std::strcmp(argv[i], "--face")) {
      facePath = argv[i + 1];
    } else if (!std::strcmp(argv[i], "--sizes")) {
      sizes.clear();
      for (const char* p = argv[i + 1]; *p;) {
        sizes.push_back(std::atoi(p));
        while (*p && *p != ',') ++p;
        if (*p == ',') ++p;
      }
    }
  }
  try {
    const fs::path ffmpeg = app::findExecutable("ffmpeg");
    if (ffmpeg.empty()) {
      std::fprintf(stderr, "bench_render_video: ffmpeg not on PATH\n");
      return 1;
    }
    const face::Face face = face::loadFace(face::faceOrDefault(facePath, "--face"));
    const faps::FaceRig rig = face::buildRig(face);
    const engine::DeformableMesh mesh = app::toDeformableMesh(face, rig);
    const faps::FapStream stream = faps::readFap(fapPath);
    const auto resolved = faps::resolveFrames(stream);
    std::vector<faps::ResolvedFrame> frames;  // the stream, looped to frameCount
    for (int i = 0; i < frameCount; ++i)
      frames.push_back(resolved[static_cast<size_t>(i) % resolved.size()]);
    const fs::path dir =
        fs::temp_directory_path() / ("bench_render_video_" + std::to_string(getpid()));
    fs::create_directories(dir);
    std::printf("bench_render_video: %d frames of %s on %s, %s\n", frameCount, fapPath.c_str(),
                face.manifest.manifestPath.string().c_str(),
                "loop = deform+render+readback, encoder = ffmpeg libx264 veryfast from raw RGBA");
    std::printf("%6s %9s %9s %9s %11s %9s %9s %11s\n", "size", "loop fps", "enc fps", "limit",
                "e2e fps", "e2e/limit", "+png fps", "before fps");
    for (const int side : sizes) {
      // The GPU loop alone, frames kept for the encoder stage.
      std::vector<std::vector<uint8_t>> kept(static_cast<size_t>(frameCount));
      std::string device;
      double loopSeconds = 0;
      {
        engine::RendererOptions ro;
        ro.width = ro.height = side;
        engine::Renderer renderer(ro);
        device = renderer.device().name;
        renderer.setMesh(mesh);
        const engine::Box box = app::faceBox(rig);
        renderer.render(
            app::frameInput(rig, faps::lowLevelValues(frames[0])),
            engine::presetCamera(engine::CameraPreset::Front, box, 1.0f, 0, frameCount));
        const auto t0 = Clock::now();
        for (int i = 0; i < frameCount; ++i) {
          const engine::RgbaImage& image = renderer.render(
              app::frameInput(rig, faps::lowLevelValues(frames[static_cast<size_t>(i)])),
              engine::presetCamera(engine::CameraPreset::Front, box, 1.0f, i, frameCount));
          kept[static_cast<size_t>(i)] = image.pixels;
        }
        loopSeconds = since(t0);
      }
      // ffmpeg alone on the same frames, the same settings.
      double encSeconds = 0;
      {
        app::Mp4Settings s;
        s.width = s.height = side;
        s.frameCount = frameCount;
        s.fps = stream.fps;
        s.output = dir / "encoder.mp4";
        const auto t0 = Clock::now();
        app::Mp4Encoder encoder(ffmpeg, s);
        for (const auto& f : kept) encoder.push(f.data());
        encoder.finish();
        encSeconds = since(t0);
      }
      kept.clear();
      kept.shrink_to_fit();
      app::RenderRequest q;
      q.rig = &rig;
      q.mesh = &mesh;
      q.frames = &frames;
      q.fps = stream.fps;
      q.first = 0;
      q.last = frameCount - 1;
      q.width = q.height = side;
      q.ffmpeg = ffmpeg;
      // End to end, PNG off.
      q.mp4 = dir / "e2e.mp4";
      const auto t1 = Clock::now();
      app::renderStream(q);
      const double e2eSeconds = since(t1);
      // End to end with PNG frames too.
      q.pngDir = dir / "frames";
      const auto t2 = Clock::now();
      app::renderStream(q);
      const double pngSeconds = since(t2);
      // Before: PNG frames, then ffmpeg on the PNG files (the previous `render --mp4`).
      q.mp4.reset();
      const auto t3 = Clock::now();
      app::renderStream(q);
      char fps[32];
      std::snprintf(fps, sizeof fps, "%.6f", stream.fps);
      const std::string cmd = "'" + ffmpeg.string() + "' -nostdin -y -loglevel error -framerate " +
                              fps + " -i '" + (dir / "frames" / "frame_%05d.png").string() +
                              "' -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -preset veryfast "
                              "-crf 18 -pix_fmt yuv420p -movflags +faststart '" +
                              (dir / "before.mp4").string() + "'";
      if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "ffmpeg on PNGs failed\n");
      const double beforeSeconds = since(t3);

      const double loopFps = frameCount / loopSeconds, encFps = frameCount / encSeconds;
      const double limit = 1.0 / (1.0 / loopFps + 1.0 / encFps);
      const double e2eFps = frameCount / e2eSeconds;
      std::printf("%5d² %9.1f %9.1f %9.1f %11.1f %9.2f %9.1f %11.1f\n", side, loopFps, encFps,
                  limit, e2eFps, e2eFps / limit, frameCount / pngSeconds,
                  frameCount / beforeSeconds);
      std::fflush(stdout);
      if (side == sizes.back())
        std::printf("device: %s; peak memory: this process %ld MiB, children (ffmpeg) %ld MiB\n",
                    device.c_str(), maxRssMiB(RUSAGE_SELF), maxRssMiB(RUSAGE_CHILDREN));
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_render_video: %s\n", e.what());
    return 1;
  }
  return 0;
}
