// Issue 22 (reliability): input budgets and the JSON contract of the common readers — regular
// files only, size caps checked before allocation, JSON nesting caps, every nlohmann exception
// turned into an InputError naming the file, invalid UTF-8 replaced on output, numbers that
// underflow read as 0, coordinates out of range refused where they are read.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <functional>
#include <string>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/obj_io.h"
#include "common/text_lines.h"
#include "test_support.h"

namespace {
namespace fs = std::filesystem;

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const th::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// Defect 7 / 20: /dev/zero (directly, or behind a symlink) was read for gigabytes; a directory
// or a file over the budget is refused before anything is read.
TEST(InputBudget, OnlyRegularFilesWithinTheSizeCapAreRead) {
  const fs::path dir = th::test::freshTempDir("input_budget");
  std::string m = messageOf([] { th::readWholeFile("/dev/zero"); });
  EXPECT_NE(m.find("/dev/zero: not a regular file"), std::string::npos) << m;
  fs::create_symlink("/dev/zero", dir / "zero.obj");
  m = messageOf([&] { th::readObj(dir / "zero.obj"); });
  EXPECT_NE(m.find("zero.obj: not a regular file"), std::string::npos) << m;
  m = messageOf([&] { th::readWholeFile(dir); });
  EXPECT_NE(m.find("is a directory"), std::string::npos) << m;
  m = messageOf([&] { th::readWholeFile(dir / "absent.json"); });
  EXPECT_NE(m.find("absent.json: file not found"), std::string::npos) << m;
  std::ofstream(dir / "big.txt") << std::string(4096, 'x');
  m = messageOf([&] { th::readWholeFile(dir / "big.txt", 1024); });
  EXPECT_NE(m.find("larger than"), std::string::npos) << m;
  EXPECT_EQ(th::readWholeFile(dir / "big.txt", 4096).size(), 4096u);
  EXPECT_EQ(th::readWholeFile(dir / "big.txt").size(), 4096u);
}

// Defects 4 and 22a: 1e400 escaped as json out_of_range.406 (exit 1, no file named), and the
// fuzzer's 33-byte landmarks input aborted through std::terminate.
TEST(JsonContract, NumberOverflowIsAnInputErrorWithFileAndLine) {
  const std::string m = messageOf([] { th::parseJson("{\n  \"x\": [1,\n 1e400]\n}", "a.json"); });
  EXPECT_NE(m.find("a.json:3: invalid JSON: number overflow"), std::string::npos) << m;
  EXPECT_EQ(m.find("[json.exception"), std::string::npos) << m;
  const std::string fuzz("299.129E9999.9999991918 ] }\n ]\xc2\n}", 33);
  const std::string f = messageOf([&] { th::parseJson(fuzz, "fuzz.json"); });
  EXPECT_NE(f.find("fuzz.json"), std::string::npos) << f;
  EXPECT_NE(f.find("invalid JSON"), std::string::npos) << f;
}

TEST(JsonContract, NestingIsCappedBeforeParsing) {
  const std::string deep = std::string(5000, '[') + std::string(5000, ']');
  const std::string m = messageOf([&] { th::parseJson(deep, "deep.json"); });
  EXPECT_NE(m.find("deep.json: invalid JSON: nesting 5000 levels deep"), std::string::npos) << m;
  // Brackets inside strings are text, not nesting.
  EXPECT_EQ(th::jsonNestingDepth(R"({"a": "[[[[\"[[[", "b": [1]})"), 2);
  const std::string ok = std::string(th::kMaxJsonDepth, '[') + std::string(th::kMaxJsonDepth, ']');
  EXPECT_NO_THROW(th::parseJson(ok, "ok.json"));
}

// Defect 5: a Latin-1 byte in a string broke every JSON output (type_error.316); it is replaced
// by U+FFFD deliberately, and valid UTF-8 is kept as it is.
TEST(JsonContract, InvalidUtf8IsReplacedOnOutput) {
  const nlohmann::json j = {{"name", std::string("caf\xe9")}, {"ok", "café"}};
  const std::string out = th::dumpJson(j, -1);
  EXPECT_EQ(out, "{\"name\":\"caf\xef\xbf\xbd\",\"ok\":\"café\"}");
  const fs::path dir = th::test::freshTempDir("json_utf8");
  th::writeJsonFile(dir / "x.json", j);
  EXPECT_EQ(th::readJsonFile(dir / "x.json")["name"], "caf\xef\xbf\xbd");
}

// Defect 14's JSON side: an integer beyond long long is refused, not wrapped; ranges are named.
TEST(JsonContract, IntegersAreRangeChecked) {
  const nlohmann::json huge = nlohmann::json::parse("18446744073709551615");
  EXPECT_THROW(th::requireInteger(huge, "f", "vertex"), th::InputError);
  const nlohmann::json big = nlohmann::json::parse("1099511627776");
  const std::string m = messageOf([&] { th::requireIntegerInRange(big, 0, 2147483647, "f", "v"); });
  EXPECT_NE(m.find("f: v: integer 1099511627776 is outside 0..2147483647"), std::string::npos) << m;
  EXPECT_THROW(th::requireIntegerInRange(nlohmann::json(-1), 0, 10, "f", "v"), th::InputError);
  EXPECT_EQ(th::requireIntegerInRange(nlohmann::json(10), 0, 10, "f", "v"), 10);
  EXPECT_THROW(th::requireNumberInRange(nlohmann::json(0.0), 0.2, 20, "f", "zoom"), th::InputError);
  EXPECT_DOUBLE_EQ(th::requireNumberInRange(nlohmann::json(1.5), 0.2, 20, "f", "zoom"), 1.5);
}

// Defect 20: "v 1e-400 0 0" was refused; it underflows to (almost) 0 as strtod does, while an
// overflow stays refused.
TEST(Numbers, UnderflowReadsAsZeroOverflowIsRefused) {
  ASSERT_TRUE(th::parseFiniteDouble("1e-400").has_value());
  EXPECT_EQ(*th::parseFiniteDouble("1e-400"), 0.0);
  EXPECT_EQ(*th::parseFiniteDouble("-1e-400"), 0.0);
  ASSERT_TRUE(th::parseFiniteDouble("4e-320").has_value());  // a subnormal
  EXPECT_GT(*th::parseFiniteDouble("4e-320"), 0.0);
  EXPECT_FALSE(th::parseFiniteDouble("1e400").has_value());
  EXPECT_FALSE(th::parseFiniteDouble("-1e400").has_value());
  const th::Mesh m = th::parseObj("v 1e-400 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "u.obj");
  EXPECT_EQ(m.V(0, 0), 0.0);
}

// Defect 20 (×1e300 coordinates led to "signed volume -nan" far downstream) and 19's OBJ side:
// coordinates beyond ±1e12 are refused with the line; all-degenerate faces say so.
TEST(ObjBudget, CoordinatesOutOfRangeAndAllDegenerateFacesAreNamed) {
  std::string m =
      messageOf([] { th::parseObj("v 0 0 0\nv 1e300 0 0\nv 0 1 0\nf 1 2 3\n", "x.obj"); });
  EXPECT_NE(m.find("x.obj:2: vertex coordinate '1e300' is out of range"), std::string::npos) << m;
  m = messageOf([] { th::parseObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 2\nf 2 3 3\n", "d.obj"); });
  EXPECT_NE(m.find("d.obj: no usable faces: all 2 triangles are degenerate"), std::string::npos)
      << m;
  m = messageOf([] { th::parseObj("v 0 0 0\n", "n.obj"); });
  EXPECT_NE(m.find("no faces"), std::string::npos) << m;
}

// The leftovers of killed writers (".NAME.tmp<pid>_…") are swept when their process is gone;
// a live process's are kept.
TEST(Leftovers, StaleTemporariesOfDeadProcessesAreSwept) {
  const fs::path dir = th::test::freshTempDir("sweep");
  // A pid that is not running: a child that has exited and been reaped.
  const th::test::CommandResult r = th::test::runCommand("sh -c 'echo $$'");
  const std::string dead = std::to_string(std::stol(r.output));
  std::ofstream(dir / (".binding-00ff.bin.tmp" + dead + "_0_1")) << "partial";
  std::ofstream(dir / (".binding-00ff.bin.tmp" + std::to_string(::getpid()) + "_0_1")) << "mine";
  std::ofstream(dir / "binding-00ff.bin") << "a cache";
  EXPECT_EQ(th::sweepStaleEntries(dir, ".binding-", ".tmp"), 1);
  EXPECT_FALSE(fs::exists(dir / (".binding-00ff.bin.tmp" + dead + "_0_1")));
  EXPECT_TRUE(fs::exists(dir / (".binding-00ff.bin.tmp" + std::to_string(::getpid()) + "_0_1")));
  EXPECT_TRUE(fs::exists(dir / "binding-00ff.bin"));
}

}  // namespace
