#include "video_export.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "common/error.h"

namespace app {

namespace fs = std::filesystem;

fs::path findExecutable(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    fs::path candidate = fs::path(dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) return candidate;
  }
  return {};
}

namespace {

constexpr size_t kStderrTail = 1500;

std::string fixed(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

bool writeAll(int fd, const uint8_t* data, size_t size, std::string& error) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      error = std::strerror(errno);
      return false;
    }
    data += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

Mp4Encoder::Mp4Encoder(const fs::path& ffmpeg, const Mp4Settings& settings) : m_settings(settings) {
  if (settings.width <= 0 || settings.height <= 0 || settings.frameCount <= 0 ||
      !(settings.fps > 0))
    throw std::invalid_argument("Mp4Encoder: empty video");
  m_frameBytes = static_cast<size_t>(settings.width) * static_cast<size_t>(settings.height) * 4;
  m_tmp = settings.output.parent_path() /
          (".tmp-" + std::to_string(::getpid()) + "-" + settings.output.filename().string());
  // A write to a pipe whose reader died must fail with EPIPE, not kill talkinghead.
  std::signal(SIGPIPE, SIG_IGN);

  const std::string size = std::to_string(settings.width) + "x" + std::to_string(settings.height);
  const std::string fps = fixed(settings.fps);
  std::vector<std::string> args = {
      ffmpeg.string(), "-nostdin", "-xerror", "-y", "-loglevel",  "error", "-f", "rawvideo",
      "-pix_fmt",      "rgba",     "-s",      size, "-framerate", fps,     "-i", "pipe:0"};
  if (settings.wav)
    args.insert(args.end(),
                {"-ss", fixed(settings.audioOffsetSeconds), "-i", settings.wav->string()});
  args.insert(args.end(), {"-map", "0:v:0"});
  if (settings.wav)
    args.insert(args.end(), {"-map", "1:a:0", "-c:a", "aac", "-b:a", "128k", "-af", "apad"});
  // yuv420p needs even sizes: pad by one pixel where needed.
  args.insert(args.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset",
                           "veryfast", "-crf", "18", "-pix_fmt", "yuv420p", "-r", fps, "-t",
                           fixed(settings.frameCount / settings.fps), "-movflags", "+faststart",
                           "-f", "mp4", m_tmp.string()});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  int in[2], err[2];
  if (::pipe2(in, O_CLOEXEC) != 0) throw th::EnvironmentError("cannot create a pipe for ffmpeg");
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(in[0]);
    ::close(in[1]);
    throw th::EnvironmentError("cannot create a pipe for ffmpeg");
  }
  const pid_t parent = ::getpid();
  m_pid = ::fork();
  if (m_pid < 0) {
    for (int fd : {in[0], in[1], err[0], err[1]}) ::close(fd);
    throw th::EnvironmentError("cannot start ffmpeg (fork failed)");
  }
  if (m_pid == 0) {
    // Only async-signal-safe calls until exec. dup2 clears O_CLOEXEC on the copies.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) _exit(127);
    ::dup2(in[0], 0);
    ::dup2(err[1], 1);
    ::dup2(err[1], 2);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  ::close(in[0]);
  ::close(err[1]);
  m_stdin = in[1];
  m_stderr = err[0];
  for (int i = 0; i < std::max(1, settings.queueDepth); ++i) m_free.emplace_back(m_frameBytes);
  m_writer = std::thread([this] { writerLoop(); });
  m_stderrReader = std::thread([this] { stderrLoop(); });
}

Mp4Encoder::~Mp4Encoder() {
  if (!m_finished) abort();
}

void Mp4Encoder::writerLoop() {
  std::unique_lock lock(m_mutex);
  for (;;) {
    m_changed.wait(lock, [&] { return !m_queue.empty() || m_closing; });
    if (m_queue.empty()) break;
    std::vector<uint8_t> frame = std::move(m_queue.front());
    m_queue.pop_front();
    lock.unlock();
    std::string error;
    const bool ok = !m_pipeFailed && writeAll(m_stdin, frame.data(), frame.size(), error);
    lock.lock();
    if (!ok && !m_pipeFailed) {
      m_pipeFailed = true;
      m_pipeError = error;
    }
    m_free.push_back(std::move(frame));
    m_changed.notify_all();
  }
  lock.unlock();
  ::close(m_stdin);  // EOF: ffmpeg finishes the file
  m_stdin = -1;
}

void Mp4Encoder::stderrLoop() {
  char buf[512];
  for (;;) {
    const ssize_t n = ::read(m_stderr, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    std::lock_guard lock(m_mutex);
    m_ffmpegSaid.append(buf, static_cast<size_t>(n));
    if (m_ffmpegSaid.size() > 4 * kStderrTail)
      m_ffmpegSaid.erase(0, m_ffmpegSaid.size() - kStderrTail);
  }
  ::close(m_stderr);
  m_stderr = -1;
}

void Mp4Encoder::push(const uint8_t* rgba) {
  std::unique_lock lock(m_mutex);
  m_changed.wait(lock, [&] { return !m_free.empty() || m_pipeFailed; });
  if (m_pipeFailed) {
    const std::string why = m_pipeError;
    lock.unlock();
    abort();
    throw failure("ffmpeg stopped reading frames (" + why + ")");
  }
  std::vector<uint8_t> frame = std::move(m_free.back());
  m_free.pop_back();
  lock.unlock();
  std::memcpy(frame.data(), rgba, m_frameBytes);  // outside the lock: the writer keeps going
  lock.lock();
  m_queue.push_back(std::move(frame));
  m_changed.notify_all();
}

th::EnvironmentError Mp4Encoder::failure(const std::string& what) {
  std::string said;
  {
    std::lock_guard lock(m_mutex);
    said = m_ffmpegSaid.size() > kStderrTail
               ? "…" + m_ffmpegSaid.substr(m_ffmpegSaid.size() - kStderrTail)
               : m_ffmpegSaid;
  }
  return th::EnvironmentError(what + "; no MP4 written" +
                              (said.empty() ? std::string() : ". ffmpeg said:\n" + said));
}

void Mp4Encoder::abort() noexcept {
  if (m_finished) return;
  m_finished = true;
  if (m_pid > 0) ::kill(m_pid, SIGKILL);  // also unblocks a writer stuck in write()
  {
    std::lock_guard lock(m_mutex);
    m_closing = true;
    m_queue.clear();
  }
  m_changed.notify_all();
  if (m_writer.joinable()) m_writer.join();
  if (m_stderrReader.joinable()) m_stderrReader.join();
  if (m_pid > 0) {
    int status = 0;
    while (::waitpid(m_pid, &status, 0) < 0 && errno == EINTR) {
    }
    m_pid = -1;
  }
  std::error_code ec;
  fs::remove(m_tmp, ec);
}

void Mp4Encoder::finish() {
  if (m_finished) throw std::logic_error("Mp4Encoder::finish called twice");
  {
    std::lock_guard lock(m_mutex);
    m_closing = true;
  }
  m_changed.notify_all();
  m_writer.join();
  m_stderrReader.join();
  int status = 0;
  while (::waitpid(m_pid, &status, 0) < 0 && errno == EINTR) {
  }
  m_pid = -1;
  m_finished = true;
  std::error_code ec;
  // At -loglevel error ffmpeg says nothing unless something went wrong; it can exit 0 after a
  // failed write of the file (disk full), so anything it said fails the encode too.
  bool quiet = false;
  {
    std::lock_guard lock(m_mutex);
    quiet = m_ffmpegSaid.find_first_not_of(" \t\r\n") == std::string::npos;
  }
  const bool ok = !m_pipeFailed && quiet && WIFEXITED(status) && WEXITSTATUS(status) == 0 &&
                  fs::exists(m_tmp, ec) && fs::file_size(m_tmp, ec) > 0;
  if (!ok) {
    fs::remove(m_tmp, ec);
    throw failure("ffmpeg failed (status " + std::to_string(status) +
                  (m_pipeFailed ? ", pipe: " + m_pipeError : std::string()) + ")");
  }
  fs::rename(m_tmp, m_settings.output, ec);
  if (ec) {
    fs::remove(m_tmp, ec);
    throw th::EnvironmentError("cannot move the MP4 into place: " + m_settings.output.string() +
                               " (" + ec.message() + ")");
  }
}

}  // namespace app
