// fit --method refined on a real head: closer to the input than the paper's method, feature
// points on their landmarks, input→fit never worse (issue: fit accuracy beyond the paper).
#include <gtest/gtest.h>

#include "fit_face.h"
#include "test_support.h"

namespace {

TEST(FitRefined, BeatsThePaperOnASharedHead) {
  TH_REQUIRE_SHARED(head, "heads/lee_perry_smith.obj");
  TH_REQUIRE_SHARED(marks, "heads/lee_perry_smith.landmarks.json");
  TH_REQUIRE_SHARED(generic, "standardizeme/generic_model.obj");
  app::FitRequest r;
  r.generic = th::test::sourceDir() / "content/standardizeme";
  r.input = head;
  r.landmarks = marks;
  r.out = th::test::freshTempDir("fit_refined") / "face";
  r.options.method = calibrate::FitMethod::Refined;
  r.compare = true;
  const nlohmann::json rep = app::fitFace(r);
  const auto& q = rep["quality"];
  const auto& paper = rep["quality_paper"];
  const double refinedMean = q["a_to_b"]["percent_of_height"]["mean"].get<double>();
  const double paperMean = paper["a_to_b"]["percent_of_height"]["mean"].get<double>();
  EXPECT_LT(refinedMean, 0.5 * paperMean);
  EXPECT_LT(q["a_to_b"]["percent_of_height"]["max"].get<double>(),
            paper["a_to_b"]["percent_of_height"]["max"].get<double>());
  EXPECT_LE(q["b_to_a"]["percent_of_height"]["mean"].get<double>(),
            paper["b_to_a"]["percent_of_height"]["mean"].get<double>());
  EXPECT_LT(q["landmark_max_percent_of_height"].get<double>(), 0.5);
  EXPECT_EQ(rep["method"], "refined");
  ASSERT_FALSE(rep["refine"]["iterations"].empty());
}

}  // namespace
