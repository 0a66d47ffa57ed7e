// The one landmarks JSON reader (common/landmarks_json.h): syntax and per-point checks.
#include <gtest/gtest.h>

#include "common/error.h"
#include "common/landmarks_json.h"

namespace {

std::string errorOf(const std::string& text, const th::LandmarksFormat& format = {}) {
  try {
    th::parseLandmarksJson(text, "lm.json", 10, format);
  } catch (const th::InputError& e) {
    return e.field() + ": " + e.message();
  }
  return "";
}

TEST(LandmarksJson, ReadsVerticesAndPositionsInFileOrder) {
  const auto points = th::parseLandmarksJson(
      R"({"landmarks": [{"name": "9.3", "position": [1, 2, 3]},
                        {"name": "2.1", "vertex": 4, "position": null},
                        {"name": "12.1", "position": [0, 0, 0]}]})",
      "lm.json", 10);
  ASSERT_EQ(points.size(), 2u);  // 12.x is Standardize Me's computed helper: skipped
  EXPECT_EQ(points[0].name, "9.3");
  EXPECT_EQ(points[0].vertex, -1);
  ASSERT_TRUE(points[0].position);
  EXPECT_EQ(*points[0].position, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(points[1].name, "2.1");
  EXPECT_EQ(points[1].vertex, 4);
  EXPECT_FALSE(points[1].position);
  EXPECT_EQ(points[1].field, "landmarks[1]");
}

TEST(LandmarksJson, FeaturePointsListWhenAsked) {
  const std::string text = R"({"feature_points": [{"name": "3.5", "vertex": 1}], "landmarks": []})";
  EXPECT_TRUE(th::parseLandmarksJson(text, "fp.json", 10).empty());
  th::LandmarksFormat format;
  format.featurePointsKey = true;
  const auto points = th::parseLandmarksJson(text, "fp.json", 10, format);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0].field, "feature_points[0]");
}

TEST(LandmarksJson, RefusesWhatNoPointCanBe) {
  EXPECT_EQ(errorOf(R"({"landmarks": {}})"), "landmarks: expected an array");
  EXPECT_EQ(errorOf(R"({"landmarks": [{"vertex": 1}]})").substr(0, 12), "landmarks[0]");
  EXPECT_EQ(errorOf(R"({"landmarks": [{"name": "2.1"}]})"),
            "landmarks[0]: landmark '2.1' has neither a vertex nor a position");
  EXPECT_EQ(
      errorOf(R"({"landmarks": [{"name": "2.1", "vertex": 1}, {"name": "2.1", "vertex": 2}]})"),
      "landmarks[1].name: duplicate landmark '2.1'");
  EXPECT_EQ(errorOf(R"({"landmarks": [{"name": "2.1", "vertex": 10}]})"),
            "landmarks[0].vertex: vertex 10 of '2.1' is out of range for a mesh of 10 vertices");
  EXPECT_EQ(errorOf(R"({"landmarks": [{"name": "2.1", "position": [1, 2]}]})"),
            "landmarks[0].position: position must be [x, y, z]");
  EXPECT_NE(errorOf(R"({"landmarks": [{"name": "2.1", "position": [1, 2, 1e300]}]})"), "");
}

TEST(LandmarksJson, AsksTheCallerAboutNames) {
  th::LandmarksFormat format;
  format.refuseName = [](const std::string& n) -> std::string {
    return n == "2.1" ? "" : "is not wanted";
  };
  EXPECT_EQ(errorOf(R"({"landmarks": [{"name": "2.1", "vertex": 1}, {"name": "x", "vertex": 2}]})",
                    format),
            "landmarks[1].name: 'x' is not wanted");
}

}  // namespace
