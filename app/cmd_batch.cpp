// `talkinghead batch JOBS.jsonl [--index N | --shard I/N] [--jobs K] [--dry-run]`
// Runs the manifest's jobs (app/batch.h) as child talkinghead processes, K at a time, skipping
// those already done with the same inputs. Progress goes to stderr as JSON lines:
//   {"event":"start"|"skip"|"done"|"fail", "job":N, "line":L, "kind":…, …}
// Exit: 0 all done; 2 a job had bad input (do not retry); 3 a job hit its environment or was
// interrupted (retry); 1 anything else. Manifest errors exit 2 before any job starts.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <memory>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "batch.h"
#include "commands.h"
#include "common/error.h"
#include "interrupt.h"

namespace app {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kVersion = "talkinghead 0.1.0";

struct BatchArgs {
  std::string manifest, shard;
  int index = -1, jobs = 1;
  bool dryRun = false;
};

void event(nlohmann::json e) {
  std::fprintf(stderr, "%s\n",
               e.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  std::fflush(stderr);
}

std::string tail(const fs::path& log, size_t n) {
  std::ifstream in(log, std::ios::binary);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s.size() > n ? s.substr(s.size() - n) : s;
}

struct Running {
  const Job* job;
  std::string hash;
  fs::path log;
  Clock::time_point start;
};

pid_t spawn(const Job& job, const fs::path& log) {
  std::error_code ec;
  const std::string exe = fs::read_symlink("/proc/self/exe", ec).string();
  std::vector<std::string> args = {exe};
  args.insert(args.end(), job.argv.begin(), job.argv.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw th::EnvironmentError("cannot start a job (fork failed)");
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int runBatch(const BatchArgs& a) {
  if (a.jobs < 1 || a.jobs > 256) throw th::InputError("--jobs", 0, "must be within 1..256");
  if (a.index >= 0 && !a.shard.empty())
    throw th::InputError("--index", 0, "give --index or --shard, not both");
  const std::vector<Job> jobs = readBatchManifest(a.manifest);
  std::vector<int> selected;
  if (a.index >= 0) {
    if (a.index >= static_cast<int>(jobs.size()))
      throw th::InputError("--index", 0,
                           "job " + std::to_string(a.index) + " does not exist (" +
                               std::to_string(jobs.size()) + " jobs)");
    selected = {a.index};
  } else if (!a.shard.empty()) {
    selected = parseShard(a.shard, static_cast<int>(jobs.size()));
  } else {
    for (int i = 0; i < static_cast<int>(jobs.size()); ++i) selected.push_back(i);
  }
  if (a.dryRun) {
    for (int i : selected) {
      const Job& job = jobs[static_cast<size_t>(i)];
      std::string hash;
      bool done = false;
      try {
        hash = jobInputHash(job, kVersion);
        done = jobIsDone(job, hash);
      } catch (const th::InputError&) {
        hash = "inputs missing";
      }
      std::cout << nlohmann::json{{"job", i},         {"line", job.line}, {"kind", job.kind},
                                  {"argv", job.argv}, {"hash", hash},     {"skip", done}}
                       .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
                << "\n";
    }
    return kExitOk;
  }
  installInterruptHandlers();
  const fs::path logs = fs::temp_directory_path();
  std::map<pid_t, Running> running;
  int worst = kExitOk, done = 0, skipped = 0, failed = 0;
  auto note = [&worst](int cls) {
    if (cls == kExitEnvironment || (cls == kExitInput && worst != kExitEnvironment) ||
        (cls == kExitInternal && worst == kExitOk))
      worst = cls;
  };
  bool forwarded = false;
  auto reap = [&](bool block) {
    int status = 0;
    pid_t pid = ::waitpid(-1, &status, block ? 0 : WNOHANG);
    while (pid < 0 && errno == EINTR) {
      // An interrupt: pass it on once (the jobs clean up their outputs), then wait for them.
      if (pendingInterrupt() && !forwarded) {
        for (const auto& [child, r] : running) ::kill(child, SIGTERM);
        forwarded = true;
      }
      pid = ::waitpid(-1, &status, block ? 0 : WNOHANG);
    }
    if (pid <= 0) return false;
    const auto it = running.find(pid);
    if (it == running.end()) return true;
    const Running r = it->second;
    running.erase(it);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const int cls = classifyExit(code);
    const double seconds = std::chrono::duration<double>(Clock::now() - r.start).count();
    if (cls == kExitOk) {
      writeStamps(*r.job, r.hash);
      ++done;
      event({{"event", "done"},
             {"job", r.job->index},
             {"line", r.job->line},
             {"kind", r.job->kind},
             {"seconds", seconds}});
    } else {
      ++failed;
      note(cls);
      event({{"event", "fail"},
             {"job", r.job->index},
             {"line", r.job->line},
             {"kind", r.job->kind},
             {"exit", code},
             {"class", cls == kExitInput         ? "input"
                       : cls == kExitEnvironment ? "environment"
                                                 : "internal"},
             {"retry", cls != kExitInput},
             {"seconds", seconds},
             {"message", tail(r.log, 600)}});
    }
    std::error_code ec;
    fs::remove(r.log, ec);
    return true;
  };
  for (int i : selected) {
    if (pendingInterrupt()) break;
    const Job& job = jobs[static_cast<size_t>(i)];
    std::string hash;
    try {
      hash = jobInputHash(job, kVersion);
    } catch (const th::InputError& e) {
      ++failed;
      note(kExitInput);
      event({{"event", "fail"},
             {"job", i},
             {"line", job.line},
             {"kind", job.kind},
             {"exit", kExitInput},
             {"class", "input"},
             {"retry", false},
             {"message", e.what()}});
      continue;
    }
    if (jobIsDone(job, hash)) {
      ++skipped;
      event(
          {{"event", "skip"}, {"job", i}, {"line", job.line}, {"kind", job.kind}, {"hash", hash}});
      continue;
    }
    while (static_cast<int>(running.size()) >= a.jobs && reap(true)) {
    }
    if (pendingInterrupt()) break;
    removeStamps(job);
    const fs::path log = logs / ("talkinghead-batch-" + std::to_string(::getpid()) + "-" +
                                 std::to_string(i) + ".log");
    const pid_t pid = spawn(job, log);
    running[pid] = {&job, hash, log, Clock::now()};
    event({{"event", "start"}, {"job", i}, {"line", job.line}, {"kind", job.kind}, {"hash", hash}});
  }
  if (pendingInterrupt() && !forwarded)
    for (const auto& [pid, r] : running) ::kill(pid, SIGTERM);  // they clean up their outputs
  while (!running.empty())
    if (!reap(true) && errno == ECHILD) break;
  event({{"event", "end"}, {"done", done}, {"skipped", skipped}, {"failed", failed}});
  throwIfInterrupted();
  return worst;
}

void registerBatchCommand(CLI::App& cli) {
  CLI::App* cmd = cli.add_subcommand(
      "batch",
      "Run a JSON-lines manifest of jobs (fit, render, say, …), resumable; see docs/batch.md");
  auto a = std::make_shared<BatchArgs>();  // owned by the callback
  cmd->add_option("manifest", a->manifest, "JOBS.jsonl")->required();
  cmd->add_option("--index", a->index,
                  "run only job N (0-based; SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX)");
  cmd->add_option("--shard", a->shard, "run the jobs with index % N == I (I/N)");
  cmd->add_option("--jobs", a->jobs, "jobs at a time")->capture_default_str();
  cmd->add_flag("--dry-run", a->dryRun, "print the planned jobs as JSON lines; run nothing");
  cmd->callback([a] {
    const int code = runBatch(*a);
    if (code != kExitOk) throw BatchFailed(code);
  });
}

const CommandRegistrar kRegistrar(90, registerBatchCommand);
}  // namespace

}  // namespace app
