#pragma once
// Writes rendered frames as PNG files on worker threads, so PNG encoding never blocks the GPU
// loop. Frames go into a staging folder (th::StagedFolder), which makes the sequence atomic as
// a whole; a single file is therefore written plainly (no per-file fsync + rename).
//
// Ownership: push() copies the image (the renderer reuses its readback buffer). At most
// `queueDepth` frames wait; push() blocks beyond that, bounding memory to
// queueDepth + threads images.
// Errors: the first write error is rethrown by the next push() or by finish().
// Determinism: the bytes of a frame depend on its pixels only (fast PNG: no filter search).
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/image.h"

namespace app {

class FrameWriter {
 public:
  explicit FrameWriter(int threads = 2, int queueDepth = 4);
  ~FrameWriter();  // finishes the queue; errors at that point are dropped (call finish())
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  void push(std::filesystem::path path, const engine::RgbaImage& image);
  // Waits until every queued frame is written; rethrows the first error.
  void finish();

 private:
  struct Job {
    std::filesystem::path path;
    engine::RgbaImage image;
  };
  void run();
  void rethrowError();

  const size_t m_depth;
  std::mutex m_mutex;
  std::condition_variable m_changed;
  std::deque<Job> m_queue;
  int m_busy = 0;
  bool m_stop = false;
  std::exception_ptr m_error;
  std::vector<std::thread> m_threads;
};

}  // namespace app
