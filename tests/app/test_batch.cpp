// `talkinghead batch`: the manifest is checked whole before any job runs (the line and field of
// each error), shards and indices select jobs, reruns skip what is done with the same inputs and
// redo what changed, a job killed mid-way is redone, failures report their class in the exit
// code, and concurrent fits on a cold shared binding cache all succeed.
#include <gtest/gtest.h>

#include <fstream>

#include "batch.h"
#include "common/error.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using th::test::CommandResult;
using th::test::runCommand;

using th::test::shellQuoted;
std::string exe() {
  return th::test::talkinghead();
}
std::string q(const fs::path& p) {
  return shellQuoted(p);
}
fs::path demoFap() {
  return th::test::sourceDir() / "content/faps/demo.fap";
}

fs::path writeManifest(const fs::path& dir, const std::string& name, const std::string& lines) {
  std::ofstream(dir / name) << lines;
  return dir / name;
}

std::string manifestError(const fs::path& m) {
  try {
    app::readBatchManifest(m);
  } catch (const th::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(BatchManifest, ErrorsNameTheLineAndField) {
  const fs::path dir = th::test::freshTempDir("batch_manifest");
  const std::string render = R"({"kind": "render", "args": {"fap": "a.fap", "out": "x"}})";
  struct Case {
    std::string lines, expect;
  };
  const Case cases[] = {
      {"# c\n" + render + "\n{not json\n", ":3"},
      {render + "\n" + R"({"kind": "dance", "args": {"out": "y"}})" + "\n",
       "unknown job kind 'dance'"},
      {render + "\n" + R"({"kind": "render", "args": {"fap": "b.fap", "out": "./x"}})" + "\n",
       "the job on line 1 writes too"},
      {R"({"kind": "render", "args": {"fap": "a.fap"}})"
       "\n",
       "needs an output"},
      {R"({"kind": "render", "args": {"fap": {"nested": 1}, "out": "z"}})"
       "\n",
       "args.fap"},
      {R"({"kind": "render", "args": {"--out": "z"}})"
       "\n",
       "bare words"},
      {R"({"kind": "render", "extra": 1, "args": {"out": "z"}})"
       "\n",
       "unknown field"},
      {R"([1, 2])"
       "\n",
       "JSON object"},
      {"# only comments\n\n", "no jobs"},
  };
  for (const Case& c : cases) {
    const std::string e = manifestError(writeManifest(dir, "m.jsonl", c.lines));
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.lines << "\n" << e;
    EXPECT_NE(e.find("m.jsonl"), std::string::npos) << e;
  }
  // Paths are relative to the manifest; options and flags become argv.
  const auto jobs = app::readBatchManifest(writeManifest(
      dir, "ok.jsonl",
      R"({"kind": "render", "args": {"fap": "a.fap", "out": "x", "msaa": 1, "validation": true, "loop": false}})"
      "\n"));
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].outputs[0], fs::absolute(dir / "x").lexically_normal());
  const std::vector<std::string> argv = {
      "render", "--fap", (fs::absolute(dir / "a.fap")).lexically_normal().string(), "--msaa",
      "1",      "--out", fs::absolute(dir / "x").lexically_normal().string(),       "--validation"};
  EXPECT_EQ(jobs[0].argv, argv);
  EXPECT_EQ(app::parseShard("1/3", 7), (std::vector<int>{1, 4}));
  for (const char* bad : {"3/2", "x/y", "1/0", "-1/2", "2"})
    EXPECT_THROW(app::parseShard(bad, 7), th::InputError) << bad;
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(Batch, ResumesSkipsRedoesAndReportsFailureClasses) {
  const fs::path dir = th::test::freshTempDir("batch_resume");
  std::ofstream(dir / "copy.fap") << std::ifstream(demoFap()).rdbuf();
  const fs::path m = writeManifest(
      dir, "jobs.jsonl",
      R"({"kind": "render", "args": {"fap": "copy.fap", "size": "48x48", "frames": "0:3", "out": "a"}})"
      "\n"
      R"({"kind": "render", "args": {"fap": "copy.fap", "size": "48x48", "frames": "4:5", "out": "b"}})"
      "\n"
      R"({"kind": "animate", "args": {"fap": "copy.fap", "frames": "0:1", "out": "c"}})"
      "\n");
  // A bad shard or index is refused before anything runs.
  CommandResult r = runCommand(exe() + " batch " + q(m) + " --shard 3/2");
  EXPECT_EQ(r.status, 2) << r.output;
  r = runCommand(exe() + " batch " + q(m) + " --index 3");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir / "a"));
  // --dry-run plans and runs nothing.
  r = runCommand(exe() + " batch " + q(m) + " --dry-run");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count(r.output, "\"skip\":false"), 3) << r.output;
  EXPECT_FALSE(fs::exists(dir / "a"));

  r = runCommand(exe() + " batch " + q(m) + " --jobs 2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count(r.output, "\"event\":\"done\""), 3) << r.output;
  EXPECT_TRUE(fs::exists(dir / "a" / "frame_00003.png"));
  EXPECT_TRUE(fs::exists(dir / "b" / "frame_00005.png"));
  r = runCommand(exe() + " batch " + q(m));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count(r.output, "\"event\":\"skip\""), 3) << r.output;
  // A changed input redoes the jobs that read it; shards split the rest.
  std::ofstream(dir / "copy.fap", std::ios::app) << "# changed\n";
  r = runCommand(exe() + " batch " + q(m) + " --shard 1/2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count(r.output, "\"event\":\"done\""), 1) << r.output;  // job 1 only
  EXPECT_NE(r.output.find("\"job\":1"), std::string::npos) << r.output;

  // A job killed mid-way is not taken as done: its stamp went before it started.
  fs::remove(app::stampPath(fs::absolute(dir / "a").lexically_normal()));
  const fs::path longFap = dir / "long.fap";
  ASSERT_EQ(runCommand(exe() + " fap demo --seconds 300 --out " + q(longFap)).status, 0);
  const fs::path km = writeManifest(
      dir, "kill.jsonl",
      R"({"kind": "render", "args": {"fap": "long.fap", "size": "64x64", "out": "k"}})"
      "\n");
  r = runCommand(exe() + " batch " + q(km) +
                 " >/dev/null 2>&1 & p=$!; sleep 3; kill -TERM $p; wait $p; echo status=$?");
  EXPECT_NE(r.output.find("status=143"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "k")) << "an interrupted render left its output";
  EXPECT_FALSE(fs::exists(app::stampPath(fs::absolute(dir / "k").lexically_normal())));
  EXPECT_FALSE(th::test::processMentions(dir / "k")) << "a job outlived the batch";

  // Failure classes: a missing input is bad input (2); an unwritable output is environment (3).
  const fs::path bad =
      writeManifest(dir, "bad.jsonl",
                    R"({"kind": "render", "args": {"fap": "none.fap", "out": "n"}})"
                    "\n");
  r = runCommand(exe() + " batch " + q(bad));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("\"class\":\"input\""), std::string::npos) << r.output;
  std::ofstream(dir / "blocker") << "a file where a folder must go";
  const fs::path env = writeManifest(
      dir, "env.jsonl",
      R"({"kind": "render", "args": {"fap": "copy.fap", "frames": "0:0", "out": "blocker/x"}})"
      "\n");
  r = runCommand(exe() + " batch " + q(env));
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("\"retry\":true"), std::string::npos) << r.output;
}

// Two fits at once on a cold, shared binding cache: both finish, and a third fit reads the
// cache they left.
TEST(Batch, ConcurrentFitsShareAColdCache) {
  const fs::path dir = th::test::freshTempDir("batch_cache");
  const fs::path face = th::test::binaryDir() / "content" / "default-face";
  if (!fs::exists(face / "face.json")) GTEST_SKIP() << "no default face built";
  ASSERT_EQ(runCommand(exe() + " warp --model " + q(face) + " --out " + q(dir / "p")).status, 0);
  std::string lines;
  for (const char* out : {"f1", "f2", "f3"})
    lines +=
        std::string(
            R"({"kind": "fit", "args": {"input": "p/head.obj", "landmarks": "p/head.landmarks.json", "cache-dir": "cache", "out": ")") +
        out + "\"}}\n";
  const fs::path m = writeManifest(dir, "fits.jsonl", lines);
  CommandResult r = runCommand(exe() + " batch " + q(m) + " --jobs 3");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count(r.output, "\"event\":\"done\""), 3) << r.output;
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir / "cache"))
    entries += e.path().filename().string().rfind("binding-", 0) == 0 ? 1 : 0;
  EXPECT_GE(entries, 1);
  for (const auto& e : fs::directory_iterator(dir / "cache"))
    EXPECT_EQ(e.path().extension(), ".bin") << "left-over temporary " << e.path();
  r = runCommand(exe() + " fit --input " + q(dir / "p/head.obj") + " --landmarks " +
                 q(dir / "p/head.landmarks.json") + " --cache-dir " + q(dir / "cache") + " --out " +
                 q(dir / "f4"));
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream report(dir / "f4" / "report.json");
  const std::string text((std::istreambuf_iterator<char>(report)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"used\": true"), std::string::npos) << "the cache was not read back";
}

}  // namespace
