#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "common/text_lines.h"
#include "faps/fap_table.h"
#include "test_support.h"

namespace {

// Minimal CSV row splitter that honours double quotes (the shared tables quote a few fields).
std::vector<std::string> csvRow(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r')
      cur += c;
  }
  out.push_back(cur);
  return out;
}

TEST(FapTable, NumberedOneToSixtyEight) {
  auto table = faps::fapTable();
  ASSERT_EQ(table.size(), 68u);
  for (size_t i = 0; i < table.size(); ++i) EXPECT_EQ(table[i].number, static_cast<int>(i) + 1);
  EXPECT_EQ(faps::fapNumberByName("open_jaw"), 3);
  EXPECT_EQ(faps::fapNumberByName("nope"), 0);
  EXPECT_THROW(faps::fapInfo(69), std::out_of_range);
}

TEST(FapTable, DirectionsMatchTheirWords) {
  const std::map<std::string, Eigen::Vector3d> words = {{"up", {0, 1, 0}},
                                                        {"down", {0, -1, 0}},
                                                        {"left", {1, 0, 0}},
                                                        {"right", {-1, 0, 0}},
                                                        {"forward", {0, 0, 1}}};
  for (const faps::FapInfo& f : faps::fapTable()) {
    if (f.kind != faps::FapKind::Translation) continue;
    auto it = words.find(std::string(f.positiveMotion));
    ASSERT_NE(it, words.end()) << f.name;
    EXPECT_EQ(f.direction, it->second) << f.name;
  }
}

TEST(FapTable, AgreesWithSharedCsv) {
  TH_REQUIRE_SHARED(path, "mpeg4/fap_table.csv");
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    auto r = csvRow(line);
    ASSERT_GE(r.size(), 7u);
    const faps::FapInfo& f = faps::fapInfo(std::stoi(r[0]));
    EXPECT_EQ(f.name, r[1]);
    EXPECT_EQ(faps::unitName(f.unit), r[2]) << f.name;
    if (r[3] != "-") {
      EXPECT_EQ(f.bidirectional, r[3] == "B") << f.name;
    }
    if (f.number > 2) {
      EXPECT_EQ(f.positiveMotion, r[4]) << f.name;
    }
    EXPECT_EQ(f.group, std::stoi(r[5])) << f.name;
    if (r[6] != "-") {
      EXPECT_EQ(f.featurePoint, r[6]) << f.name;
    }
    ++rows;
  }
  EXPECT_EQ(rows, 68);
}

TEST(FeaturePoints, EightyFourInTenGroups) {
  auto pts = faps::featurePointTable();
  ASSERT_EQ(pts.size(), 84u);
  std::map<int, int> perGroup;
  for (const auto& p : pts) perGroup[p.group]++;
  const std::map<int, int> expected = {{2, 14}, {3, 14}, {4, 6},  {5, 4},   {6, 4},
                                       {7, 1},  {8, 10}, {9, 15}, {10, 10}, {11, 6}};
  EXPECT_EQ(perGroup, expected);
  // Every FP a FAP names exists and is marked animated.
  for (const faps::FapInfo& f : faps::fapTable())
    for (auto tok : th::splitTokens(f.featurePoint)) {
      const auto* p = faps::findFeaturePoint(tok);
      ASSERT_NE(p, nullptr) << tok;
      EXPECT_TRUE(p->animated) << tok;
    }
}

TEST(FeaturePoints, AgreesWithSharedCsv) {
  TH_REQUIRE_SHARED(path, "mpeg4/feature_points.csv");
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    auto r = csvRow(line);
    const auto* p = faps::findFeaturePoint(r[1]);
    ASSERT_NE(p, nullptr) << r[1];
    EXPECT_EQ(p->group, std::stoi(r[0]));
    ++rows;
  }
  EXPECT_EQ(rows, 84);
}

}  // namespace
