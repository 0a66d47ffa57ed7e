#include "render_job.h"

#include <chrono>
#include <cstdio>
#include <memory>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/staged_folder.h"
#include "engine/renderer.h"
#include "engine_face.h"
#include "faps/high_level.h"
#include "frame_writer.h"
#include "interrupt.h"
#include "video_export.h"

namespace app {

namespace fs = std::filesystem;

RenderResult renderStream(const RenderRequest& q) {
  if (!q.rig || !q.mesh || !q.frames || q.frames->empty() || q.first < 0 || q.last < q.first ||
      q.last >= static_cast<int>(q.frames->size()))
    throw std::invalid_argument("renderStream: empty or bad request");
  if (!q.pngDir && !q.mp4) throw std::invalid_argument("renderStream: no output asked for");
  const int count = static_cast<int>(q.frames->size());
  const int total = q.last - q.first + 1;

  // Outputs first: a folder that cannot be written fails before the GPU is touched. Beside
  // each output, what a killed render left there (an MP4 temporary) is swept.
  std::unique_ptr<th::StagedFolder> staged;
  // The folder may hold an earlier render (its frames.json says so) or nothing at all.
  if (q.pngDir) staged = std::make_unique<th::StagedFolder>(*q.pngDir, "frames.json", "--out");
  for (const auto& out : {q.pngDir, q.mp4}) {
    if (!out) continue;
    const fs::path dir = out->parent_path().empty() ? fs::path(".") : out->parent_path();
    std::error_code ec;
    fs::create_directories(dir, ec);
    th::sweepStaleEntries(dir, ".tmp-");  // Mp4Encoder's temporaries: .tmp-PID-NAME
  }

  engine::RendererOptions ro;
  ro.width = q.width;
  ro.height = q.height;
  ro.samples = q.samples;
  ro.validation = q.validation;
  engine::Renderer renderer(ro);
  RenderResult result;
  result.device = renderer.device().name + " (" + renderer.device().type + ")";
  if (q.started) q.started(result.device);
  renderer.setMesh(*q.mesh);
  const engine::Box box = faceBox(*q.rig);
  const float aspect = static_cast<float>(q.width) / static_cast<float>(q.height);

  std::unique_ptr<Mp4Encoder> encoder;
  if (q.mp4) {
    Mp4Settings s;
    s.width = q.width;
    s.height = q.height;
    s.frameCount = total;
    s.fps = q.fps;
    s.wav = q.wav;
    s.audioOffsetSeconds = q.first / q.fps;
    s.output = *q.mp4;
    encoder = std::make_unique<Mp4Encoder>(q.ffmpeg, s);
  }
  std::unique_ptr<FrameWriter> writer;
  if (staged) writer = std::make_unique<FrameWriter>(q.pngThreads);

  const auto start = std::chrono::steady_clock::now();
  // Double-buffered: frame i+1 is submitted before frame i is read back, so the device renders
  // it while the host copies frame i to the encoder and the PNG writers.
  // A lost or hung device: the outputs of earlier runs stay as they were.
  auto onDevice = [&](auto&& call) -> decltype(call()) {
    try {
      return call();
    } catch (const th::EnvironmentError& e) {
      throw th::EnvironmentError(std::string(e.what()) + "; nothing written" +
                                 (q.mp4 ? " (no MP4 written)" : ""));
    }
  };
  auto submit = [&](int i) {
    const engine::Camera cam = engine::presetCamera(q.camera, box, aspect, i, count);
    const auto values = faps::lowLevelValues((*q.frames)[static_cast<size_t>(i)]);
    onDevice([&] { renderer.submit(frameInput(*q.rig, values), cam); });
  };
  submit(q.first);
  for (int i = q.first; i <= q.last; ++i) {
    throwIfInterrupted();
    if (i < q.last) submit(i + 1);
    const engine::RgbaImage& image =
        onDevice([&]() -> const engine::RgbaImage& { return renderer.collect(); });
    if (encoder) encoder->push(image.pixels.data());  // a copy; the pipe is fed meanwhile
    if (writer) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", i);
      writer->push(staged->path() / name, image);  // encoded on the writer threads
    }
    if (q.progress) q.progress(i - q.first + 1, total);
  }
  throwIfInterrupted();
  if (writer) writer->finish();
  if (encoder) encoder->finish();
  if (staged) {
    // The completion marker: what the folder holds (read by nothing but people and the next
    // render, which replaces a folder only when it finds this file).
    th::writeJsonFile(staged->path() / "frames.json", {{"format", "talkinghead-frames"},
                                                       {"first", q.first},
                                                       {"last", q.last},
                                                       {"fps", q.fps},
                                                       {"width", q.width},
                                                       {"height", q.height},
                                                       {"pattern", "frame_%05d.png"}});
    staged->commit();
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.frames = total;
  result.validationMessages = renderer.validationMessageCount();
  return result;
}

}  // namespace app
