#pragma once
// `talkinghead batch`: a JSON-lines manifest of jobs, each one talkinghead command, run with
// resumable skips — for GNU parallel, Slurm job arrays and Kubernetes Indexed Jobs
// (docs/batch.md), not a scheduler of its own.
//
// A line: {"kind": "fit", "args": {"input": "a.obj", "landmarks": "a.json", "out": "fits/a"}}
//   kind   a command that reads files and writes outputs (kJobKinds below);
//   args   option → value: a string or number becomes `--option value`, true becomes the flag
//          `--option` (false: left out), an array repeats the option. Relative paths in the
//          kind's input and output options are relative to the manifest's folder.
// Blank lines and lines starting with `#` are skipped; job N is the N-th job line (0-based).
// Jobs are independent (a scheduler may run them in any order, at once): a stage that needs
// another's output goes in a later manifest.
//
// Resume: after a job succeeds, each output gets a stamp `OUTPUT.job.json` beside it with the
// job's input hash (FNV-1a 64 over the kind, the arguments, talkinghead's version and the bytes
// of every input file, folders file by file). A job whose outputs all exist with a matching
// stamp is skipped; a job's stamps are removed before it runs, so a job killed mid-way (whose
// outputs are atomic anyway) is never taken as done.
#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace app {

struct JobKind {
  const char* name;
  std::vector<std::string> inputs;   // options naming files or folders read
  std::vector<std::string> outputs;  // options naming files or folders written
  std::vector<std::string> paths;    // other path options (resolved, not hashed: caches)
};
const std::vector<JobKind>& jobKinds();

struct Job {
  int index = 0;  // among the manifest's jobs
  int line = 0;   // in the manifest (1-based)
  std::string kind;
  std::vector<std::string> argv;  // after the executable: kind, then the options
  std::vector<std::filesystem::path> inputs, outputs;
  std::string canonicalArgs;  // the args object, dumped with sorted keys
};

// Parses and checks the whole manifest: malformed lines, unknown kinds, non-object args,
// values of the wrong type, a job without outputs, two jobs writing the same output. Errors:
// th::InputError naming the manifest, the line and the field.
std::vector<Job> readBatchManifest(const std::filesystem::path& manifest);

// "I/N" → the jobs with index % N == I. th::InputError on "3/2", "x/y", N < 1.
std::vector<int> parseShard(const std::string& spec, int jobCount);

// The job's input hash (see above), as 16 hex digits. th::InputError when an input is missing.
std::string jobInputHash(const Job& job, const std::string& version);
std::filesystem::path stampPath(const std::filesystem::path& output);
// True when every output exists and carries a stamp with this hash.
bool jobIsDone(const Job& job, const std::string& hash);
void writeStamps(const Job& job, const std::string& hash);
void removeStamps(const Job& job);

// Exit codes, shared with every command (README "Exit codes").
constexpr int kExitOk = 0, kExitInternal = 1, kExitInput = 2, kExitEnvironment = 3;
// A child's exit status → the class batch reports: input (do not retry), environment (retry:
// also interrupts and kills), internal (anything else, e.g. a crash).
int classifyExit(int status);

// Thrown by the batch command when a job failed: main() exits with code() and prints nothing
// more (the progress events have said what failed).
class BatchFailed : public std::runtime_error {
 public:
  explicit BatchFailed(int code) : std::runtime_error("a batch job failed"), m_code(code) {}
  int code() const { return m_code; }

 private:
  int m_code;
};

}  // namespace app
