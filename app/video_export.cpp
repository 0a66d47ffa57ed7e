#include "video_export.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/error.h"

namespace app {

std::filesystem::path findExecutable(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    std::filesystem::path candidate = std::filesystem::path(dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0 && std::filesystem::is_regular_file(candidate))
      return candidate;
  }
  return {};
}

namespace {
std::string tailOf(const std::filesystem::path& log, size_t maxChars) {
  std::ifstream in(log);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return all.size() > maxChars ? "…" + all.substr(all.size() - maxChars) : all;
}
}  // namespace

void encodeMp4(const std::filesystem::path& ffmpeg, const Mp4Job& job) {
  namespace fs = std::filesystem;
  const fs::path tmp = job.output.parent_path() / (".tmp-" + std::to_string(::getpid()) + "-" +
                                                   job.output.filename().string());
  const fs::path log =
      fs::temp_directory_path() / ("talkinghead-ffmpeg-" + std::to_string(::getpid()) + ".log");
  char fps[32], duration[32], offset[32];
  std::snprintf(fps, sizeof fps, "%.6f", job.fps);
  std::snprintf(duration, sizeof duration, "%.6f", job.frameCount / job.fps);
  std::snprintf(offset, sizeof offset, "%.6f", job.audioOffsetSeconds);
  std::vector<std::string> args = {ffmpeg.string(),
                                   "-nostdin",
                                   "-y",
                                   "-loglevel",
                                   "error",
                                   "-framerate",
                                   fps,
                                   "-start_number",
                                   std::to_string(job.firstFrame),
                                   "-i",
                                   (job.framesDir / "frame_%05d.png").string()};
  if (job.wav) args.insert(args.end(), {"-ss", offset, "-i", job.wav->string()});
  args.insert(args.end(), {"-map", "0:v:0"});
  if (job.wav)
    args.insert(args.end(), {"-map", "1:a:0", "-c:a", "aac", "-b:a", "128k", "-af", "apad"});
  // yuv420p needs even sizes: pad by one pixel where needed.
  args.insert(args.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset",
                           "veryfast", "-crf", "18", "-pix_fmt", "yuv420p", "-r", fps, "-t",
                           duration, "-movflags", "+faststart", "-f", "mp4", tmp.string()});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  const pid_t pid = ::fork();
  if (pid < 0) throw th::EnvironmentError("cannot start ffmpeg (fork failed)");
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
  }
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(tmp);
  if (!ok) {
    std::error_code ec;
    fs::remove(tmp, ec);
    const std::string why = tailOf(log, 1500);
    fs::remove(log, ec);
    throw th::EnvironmentError("ffmpeg failed (" + ffmpeg.string() + ", status " +
                               std::to_string(status) + "); no MP4 written. ffmpeg said:\n" + why);
  }
  std::error_code ec;
  fs::remove(log, ec);
  fs::rename(tmp, job.output, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw th::EnvironmentError("cannot move the MP4 into place: " + job.output.string());
  }
}

}  // namespace app
