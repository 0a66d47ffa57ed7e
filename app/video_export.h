#pragma once
// MP4 export through the `ffmpeg` executable (Debian package ffmpeg): raw RGBA frames are
// streamed to ffmpeg's standard input through a pipe (no PNG in between), encoded as H.264
// (libx264 veryfast, CRF 18, yuv420p), with an optional WAV muxed as AAC; duration =
// frameCount / fps exactly (audio padded with silence or cut to the video's length).
//
// Concurrency: push() copies a frame into one of `queueDepth` buffers and returns; a writer
// thread feeds the pipe, so the caller's GPU work overlaps the write and ffmpeg's encoding
// (which runs in its own process). Memory is bounded by queueDepth frames.
//
// Atomicity: ffmpeg writes `.tmp-PID-NAME` beside the output; finish() renames it into place.
// Destroying an unfinished encoder (an exception, an interrupt) kills ffmpeg and removes the
// temporary. ffmpeg is started with PR_SET_PDEATHSIG, so it dies with talkinghead even on
// SIGKILL; th::sweepStaleEntries(dir, ".tmp-") removes what such a kill left.
#include <sys/types.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"

namespace app {

// The absolute path of `name` on PATH, or empty.
std::filesystem::path findExecutable(const std::string& name);

struct Mp4Settings {
  int width = 0, height = 0;  // of the frames pushed (RGBA8, rows top to bottom)
  int frameCount = 0;         // frames that will be pushed (sets the duration)
  double fps = 25.0;
  std::optional<std::filesystem::path> wav;
  double audioOffsetSeconds = 0.0;  // where the first frame's audio starts in the WAV
  std::filesystem::path output;
  int queueDepth = 3;
};

class Mp4Encoder {
 public:
  // Starts ffmpeg (found beforehand with findExecutable). th::EnvironmentError if it cannot.
  Mp4Encoder(const std::filesystem::path& ffmpeg, const Mp4Settings& settings);
  ~Mp4Encoder();  // unfinished: kills ffmpeg, removes the temporary, writes nothing
  Mp4Encoder(const Mp4Encoder&) = delete;
  Mp4Encoder& operator=(const Mp4Encoder&) = delete;

  // Queues one frame (width·height·4 bytes). Blocks while queueDepth frames wait. Throws
  // th::EnvironmentError (with ffmpeg's last words) once the pipe has failed.
  void push(const uint8_t* rgba);
  // Closes the pipe, waits for ffmpeg and renames the MP4 into place. Throws
  // th::EnvironmentError on any failure (and nothing is written).
  void finish();

  const std::filesystem::path& temporaryPath() const { return m_tmp; }

 private:
  void writerLoop();
  void stderrLoop();
  void abort() noexcept;
  // The error to throw: `what` and the end of what ffmpeg said.
  th::EnvironmentError failure(const std::string& what);

  Mp4Settings m_settings;
  std::filesystem::path m_tmp;
  size_t m_frameBytes = 0;
  pid_t m_pid = -1;
  int m_stdin = -1, m_stderr = -1;
  bool m_finished = false;

  std::mutex m_mutex;
  std::condition_variable m_changed;
  std::vector<std::vector<uint8_t>> m_free;  // buffers ready for push()
  std::deque<std::vector<uint8_t>> m_queue;  // frames waiting for the pipe
  bool m_closing = false, m_pipeFailed = false;
  std::string m_pipeError;
  std::string m_ffmpegSaid;  // the tail of ffmpeg's stderr
  std::thread m_writer, m_stderrReader;
};

}  // namespace app
