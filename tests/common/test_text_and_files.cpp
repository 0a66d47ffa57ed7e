#include <gtest/gtest.h>

#include <fstream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/text_lines.h"
#include "test_support.h"

namespace {

TEST(TextLines, SplitsCrlfAndCountsLines) {
  auto lines = th::splitLines("a\r\nb\n\nc");
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].text, "a");
  EXPECT_EQ(lines[2].text, "");
  EXPECT_EQ(lines[3].number, 4);
  EXPECT_EQ(th::splitLines("x\n").size(), 1u);
}

TEST(TextLines, TokensSplitOnTabsAndSpaces) {
  auto t = th::splitTokens(" 1\t2  3\r");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[2], "3");
}

TEST(TextLines, StrictNumbers) {
  EXPECT_EQ(th::parseFiniteDouble("1.5"), 1.5);
  EXPECT_EQ(th::parseFiniteDouble("+2"), 2.0);
  EXPECT_FALSE(th::parseFiniteDouble("nan"));
  EXPECT_FALSE(th::parseFiniteDouble("inf"));
  EXPECT_FALSE(th::parseFiniteDouble("-inf"));
  EXPECT_FALSE(th::parseFiniteDouble("1e999"));
  EXPECT_FALSE(th::parseFiniteDouble("1.5x"));
  EXPECT_EQ(th::parseInteger("-42"), -42);
  EXPECT_FALSE(th::parseInteger("4.2"));
  EXPECT_FALSE(th::parseInteger("99999999999999999999999"));
}

TEST(AtomicFile, FailedWriterLeavesOldContent) {
  auto dir = th::test::freshTempDir("atomic");
  auto target = dir / "out.txt";
  th::writeFileAtomically(target, std::string_view("old"));
  EXPECT_THROW(th::writeFileAtomically(target,
                                       [](std::ostream& out) {
                                         out << "partial";
                                         throw std::runtime_error("boom");
                                       }),
               std::runtime_error);
  EXPECT_EQ(th::readWholeFile(target), "old");
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1) << "temporary file left behind";
}

TEST(JsonFile, SyntaxErrorNamesLine) {
  try {
    th::parseJson("{\n \"a\": 1,\n \"b\": ]\n}", "x.json");
    FAIL();
  } catch (const th::InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("x.json:3"), std::string::npos);
  }
}

TEST(JsonFile, MissingFieldNamesPath) {
  nlohmann::json j = nlohmann::json::parse("{\"a\": {}}");
  try {
    th::requireField(j["a"], "mesh", "m.json", "a");
    FAIL();
  } catch (const th::InputError& e) {
    EXPECT_EQ(e.field(), "a.mesh");
  }
}

}  // namespace
