#pragma once
// MP4 export through the `ffmpeg` executable (Debian package ffmpeg): H.264 video from the
// rendered PNG sequence, AAC audio from a WAV, duration = frameCount / fps exactly (audio is
// padded with silence or cut to the video's length).
#include <filesystem>
#include <optional>
#include <string>

namespace app {

// The absolute path of `name` on PATH, or empty.
std::filesystem::path findExecutable(const std::string& name);

struct Mp4Job {
  std::filesystem::path framesDir;  // holds frame_%05d.png
  int firstFrame = 0;               // index in the PNG names
  int frameCount = 0;
  double fps = 25.0;
  std::optional<std::filesystem::path> wav;
  double audioOffsetSeconds = 0.0;  // where the first frame's audio starts in the WAV
  std::filesystem::path output;
};

// Runs ffmpeg (found beforehand with findExecutable) writing to a temporary file beside the
// output and renaming it on success, so a failure never leaves a corrupt MP4. Throws
// th::EnvironmentError with ffmpeg's last output lines on failure.
void encodeMp4(const std::filesystem::path& ffmpeg, const Mp4Job& job);

}  // namespace app
