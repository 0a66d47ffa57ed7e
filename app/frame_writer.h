#pragma once
// Writes rendered frames as PNG files on a background thread, so PNG encoding (about a quarter
// of `render`'s CPU time at 512²) overlaps the GPU work of the next frame. Each file is written
// atomically (th::writeFileAtomically): a frame on disk is whole or absent.
//
// Ownership: push() copies the image (the renderer reuses its readback buffer). At most
// `queueDepth` frames wait; push() blocks beyond that, bounding memory to queueDepth images.
// Errors: the first write error is rethrown by the next push() or by finish(); frames queued
// before an error are still written.
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include "engine/image.h"

namespace app {

class FrameWriter {
 public:
  explicit FrameWriter(int queueDepth = 2);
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
  bool m_busy = false, m_stop = false;
  std::exception_ptr m_error;
  std::thread m_thread;
};

}  // namespace app
