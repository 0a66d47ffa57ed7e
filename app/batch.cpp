#include "batch.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/text_lines.h"

namespace app {

namespace fs = std::filesystem;

const std::vector<JobKind>& jobKinds() {
  static const std::vector<JobKind> kinds = {
      {"fit", {"input", "landmarks", "generic", "cage-topology"}, {"out"}, {"cache-dir"}},
      {"render", {"model", "fap", "wav"}, {"out", "mp4"}, {}},
      {"animate", {"model", "fap"}, {"out"}, {}},
      {"say", {"text-file", "phonemes", "wav", "model"}, {"out", "mp4"}, {}},
      {"warp", {"model"}, {"out"}, {}},
      {"export", {"model", "fap"}, {"out"}, {}},
      {"landmarks", {"input", "generic"}, {"out"}, {}},
  };
  return kinds;
}

namespace {

constexpr size_t kMaxManifest = 64u << 20;
constexpr size_t kMaxJobs = 1000000;

const JobKind* findKind(const std::string& name) {
  for (const JobKind& k : jobKinds())
    if (name == k.name) return &k;
  return nullptr;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void add(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  void add(const std::string& s) {
    const uint64_t n = s.size();
    add(&n, sizeof n);
    add(s.data(), s.size());
  }
};

void hashFile(Fnv& f, const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw th::InputError(p.string(), 0, "cannot read this job input");
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) f.add(buf, static_cast<size_t>(in.gcount()));
}

}  // namespace

std::vector<Job> readBatchManifest(const fs::path& manifest) {
  const std::string file = manifest.string();
  std::error_code ec;
  const std::string text = th::readWholeFile(manifest, kMaxManifest);
  const fs::path base = manifest.parent_path().empty() ? fs::path(".") : manifest.parent_path();
  std::vector<Job> jobs;
  std::map<fs::path, int> writers;  // output → line
  for (const th::TextLine& line : th::splitLines(text)) {
    const std::string_view body = th::trim(line.text);
    if (body.empty() || body[0] == '#') continue;
    if (jobs.size() >= kMaxJobs)
      throw th::InputError(file, line.number, "more than 1 000 000 jobs");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(body);
    } catch (const nlohmann::json::exception& e) {
      throw th::InputError(file, line.number, std::string("not a JSON object: ") + e.what());
    }
    if (!j.is_object()) throw th::InputError(file, line.number, "expected a JSON object");
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "kind" && it.key() != "args" && it.key() != "id")
        throw th::InputError(file, line.number, "unknown field (kind, args, id)", it.key());
    if (!j.contains("kind") || !j["kind"].is_string())
      throw th::InputError(file, line.number, "a job needs a string \"kind\"", "kind");
    Job job;
    job.index = static_cast<int>(jobs.size());
    job.line = line.number;
    job.kind = j["kind"].get<std::string>();
    const JobKind* kind = findKind(job.kind);
    if (!kind) {
      std::string known;
      for (const JobKind& k : jobKinds()) known += std::string(known.empty() ? "" : ", ") + k.name;
      throw th::InputError(file, line.number, "unknown job kind '" + job.kind + "' (" + known + ")",
                           "kind");
    }
    const nlohmann::json args = j.contains("args") ? j["args"] : nlohmann::json::object();
    if (!args.is_object()) throw th::InputError(file, line.number, "expected an object", "args");
    job.argv.push_back(job.kind);
    for (auto it = args.begin(); it != args.end(); ++it) {
      const std::string& key = it.key();
      const std::string field = "args." + key;
      if (key.empty() || key[0] == '-' || key.find_first_of(" \t=") != std::string::npos)
        throw th::InputError(file, line.number,
                             "option names are bare words (\"out\", not \"--out\")", field);
      const bool isPath =
          contains(kind->inputs, key) || contains(kind->outputs, key) || contains(kind->paths, key);
      std::vector<nlohmann::json> values = it->is_array()
                                               ? std::vector<nlohmann::json>(it->begin(), it->end())
                                               : std::vector<nlohmann::json>{*it};
      for (const nlohmann::json& v : values) {
        if (v.is_boolean()) {
          if (isPath) throw th::InputError(file, line.number, "expected a path", field);
          if (v.get<bool>()) job.argv.push_back("--" + key);
          continue;
        }
        std::string value;
        if (v.is_string()) {
          value = v.get<std::string>();
        } else if (v.is_number()) {
          value = v.dump();
        } else {
          throw th::InputError(file, line.number, "expected a string, number or boolean", field);
        }
        if (isPath) {
          if (value.empty()) throw th::InputError(file, line.number, "empty path", field);
          fs::path p = fs::path(value).is_absolute() ? fs::path(value) : base / value;
          p = fs::absolute(p, ec).lexically_normal();
          value = p.string();
          if (contains(kind->outputs, key)) {
            const auto [at, fresh] = writers.emplace(p, line.number);
            if (!fresh)
              throw th::InputError(file, line.number,
                                   "writes " + value + ", which the job on line " +
                                       std::to_string(at->second) + " writes too",
                                   field);
            job.outputs.push_back(p);
          } else if (contains(kind->inputs, key)) {
            job.inputs.push_back(p);
          }
        }
        job.argv.push_back("--" + key);
        job.argv.push_back(value);
      }
    }
    if (job.outputs.empty())
      throw th::InputError(file, line.number,
                           "a " + job.kind + " job needs an output (" + kind->outputs.front() + ")",
                           "args");
    job.canonicalArgs = args.dump();
    jobs.push_back(std::move(job));
  }
  if (jobs.empty()) throw th::InputError(file, 0, "no jobs");
  return jobs;
}

std::vector<int> parseShard(const std::string& spec, int jobCount) {
  const size_t slash = spec.find('/');
  const auto i =
      slash == std::string::npos ? std::nullopt : th::parseInteger(spec.substr(0, slash));
  const auto n =
      slash == std::string::npos ? std::nullopt : th::parseInteger(spec.substr(slash + 1));
  if (!i || !n || *n < 1 || *i < 0 || *i >= *n || *n > 1000000)
    throw th::InputError("--shard", 0, "expected I/N with 0 ≤ I < N, got '" + spec + "'");
  std::vector<int> out;
  for (int k = static_cast<int>(*i); k < jobCount; k += static_cast<int>(*n)) out.push_back(k);
  return out;
}

std::string jobInputHash(const Job& job, const std::string& version) {
  Fnv f;
  f.add(version);
  f.add(job.kind);
  f.add(job.canonicalArgs);
  for (const fs::path& in : job.inputs) {
    std::error_code ec;
    f.add(in.string());
    if (fs::is_directory(in, ec)) {
      std::vector<fs::path> files;
      for (fs::recursive_directory_iterator it(in, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_regular_file(ec)) files.push_back(it->path());
      std::sort(files.begin(), files.end());
      for (const fs::path& p : files) {
        f.add(fs::relative(p, in, ec).string());
        hashFile(f, p);
      }
    } else if (fs::is_regular_file(in, ec)) {
      hashFile(f, in);
    } else {
      throw th::InputError(in.string(), 0,
                           "job input not found (line " + std::to_string(job.line) + ")");
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(f.h));
  return hex;
}

fs::path stampPath(const fs::path& output) {
  return output.parent_path() / (output.filename().string() + ".job.json");
}

bool jobIsDone(const Job& job, const std::string& hash) {
  for (const fs::path& out : job.outputs) {
    std::error_code ec;
    if (!fs::exists(out, ec)) return false;
    try {
      const nlohmann::json s = th::readJsonFile(stampPath(out));
      if (!s.is_object() || s.value("hash", "") != hash) return false;
    } catch (const std::exception&) {
      return false;
    }
  }
  return true;
}

void writeStamps(const Job& job, const std::string& hash) {
  for (const fs::path& out : job.outputs)
    th::writeJsonFile(stampPath(out), {{"hash", hash}, {"kind", job.kind}, {"line", job.line}});
}

void removeStamps(const Job& job) {
  for (const fs::path& out : job.outputs) {
    std::error_code ec;
    fs::remove(stampPath(out), ec);
  }
}

int classifyExit(int status) {
  if (status == kExitOk) return kExitOk;
  if (status == kExitInput) return kExitInput;
  if (status == kExitEnvironment || status == 128 + 2 || status == 128 + 15 || status == 128 + 9)
    return kExitEnvironment;
  return kExitInternal;
}

}  // namespace app
