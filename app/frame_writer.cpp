#include "frame_writer.h"

#include <fstream>

#include "common/error.h"

namespace app {

FrameWriter::FrameWriter(int threads, int queueDepth)
    : m_depth(static_cast<size_t>(queueDepth < 1 ? 1 : queueDepth)) {
  for (int i = 0; i < (threads < 1 ? 1 : threads); ++i) m_threads.emplace_back([this] { run(); });
}

FrameWriter::~FrameWriter() {
  {
    std::lock_guard lock(m_mutex);
    m_stop = true;
  }
  m_changed.notify_all();
  for (std::thread& t : m_threads) t.join();
}

void FrameWriter::rethrowError() {
  if (m_error) {
    std::exception_ptr e = m_error;
    m_error = nullptr;
    std::rethrow_exception(e);
  }
}

void FrameWriter::push(std::filesystem::path path, const engine::RgbaImage& image) {
  std::unique_lock lock(m_mutex);
  m_changed.wait(lock, [&] { return m_queue.size() < m_depth || m_error; });
  rethrowError();
  m_queue.push_back({std::move(path), image});
  m_changed.notify_all();
}

void FrameWriter::finish() {
  std::unique_lock lock(m_mutex);
  m_changed.wait(lock, [&] { return (m_queue.empty() && m_busy == 0) || m_error; });
  rethrowError();
}

void FrameWriter::run() {
  std::unique_lock lock(m_mutex);
  for (;;) {
    m_changed.wait(lock, [&] { return !m_queue.empty() || m_stop; });
    if (m_queue.empty()) return;  // stopped, nothing left
    Job job = std::move(m_queue.front());
    m_queue.pop_front();
    ++m_busy;
    lock.unlock();
    std::exception_ptr error;
    try {
      const std::string png = engine::encodePng(job.image, true);
      std::ofstream out(job.path, std::ios::binary | std::ios::trunc);
      out.write(png.data(), static_cast<std::streamsize>(png.size()));
      out.close();
      if (!out) throw th::EnvironmentError("cannot write " + job.path.string() + " (disk full?)");
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    --m_busy;
    if (error && !m_error) m_error = error;
    m_changed.notify_all();
  }
}

}  // namespace app
