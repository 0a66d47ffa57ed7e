#pragma once
// Renders a resolved FAP stream on a face, headless: the GPU loop (deform + shade + readback,
// engine::Renderer) feeds raw frames straight to ffmpeg (Mp4Encoder, through a pipe) and/or
// PNG frames to worker threads (FrameWriter) — neither blocks the loop for longer than a copy.
// Shared by `render`, `say --mp4` and bench_render_video.
//
// Outputs are transactional: PNG frames go to a staging folder swapped into place at the end
// (th::StagedFolder; a folder of older, longer runs is replaced whole, never mixed), the MP4
// to a temporary renamed at the end. An exception or an interrupt (SIGINT/SIGTERM, see
// interrupt.h) leaves the previous outputs as they were and nothing else behind.
#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "engine/deformable_mesh.h"
#include "faps/face_rig.h"
#include "faps/fap_stream.h"
#include "faps/fap_table.h"

namespace app {

struct RenderRequest {
  const faps::FaceRig* rig = nullptr;            // the CPU rig (FAP values → coefficients, bones)
  const engine::DeformableMesh* mesh = nullptr;  // toDeformableMesh(face, *rig)
  // The stream's resolved frames (faps::resolveFrames); each rendered one's low-level values
  // are taken as it is submitted.
  const std::vector<faps::ResolvedFrame>* frames = nullptr;
  double fps = 25.0;
  int first = 0, last = -1;  // inclusive range of stream frames to render
  int width = 512, height = 512, samples = 4;
  bool validation = false;
  engine::CameraPreset camera = engine::CameraPreset::Front;
  // frame_NNNNN.png (NNNNN = stream frame index) and frames.json (the range, fps, size); the
  // folder must be absent, empty or an earlier render's (holding frames.json).
  std::optional<std::filesystem::path> pngDir;
  std::optional<std::filesystem::path> mp4;  // needs ffmpeg
  std::filesystem::path ffmpeg;              // found beforehand (findExecutable)
  std::optional<std::filesystem::path> wav;  // muxed into the MP4
  int pngThreads = 2;
  std::function<void(int done, int total)> progress;           // may be empty
  std::function<void(const std::string& deviceLine)> started;  // after the device is up
};

struct RenderResult {
  int frames = 0;
  double seconds = 0;  // the loop and the outputs' completion, not the device start
  std::string device;
  int validationMessages = 0;
};

// Throws th::EnvironmentError (device, ffmpeg, disk), app::Interrupted (interrupt.h).
RenderResult renderStream(const RenderRequest& request);

}  // namespace app
