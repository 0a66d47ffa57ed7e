// `talkinghead edit` on the GPU: the scene's frames against goldens (the built-in face as the
// head: no ../shared needed), the GPU's fitted positions against EditSession::fitted(), a drag
// that visibly moves the face near the dragged cage vertex only (also while in progress, in the
// very next frame), and the window under Xvfb driven by synthetic mouse and key events.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "common/obj_io.h"
#include "edit_actions.h"
#include "edit_scene.h"
#include "edit_session.h"
#include "edit_test_support.h"
#include "engine/pick.h"
#include "engine_test_support.h"
#include "face/face.h"

namespace {
namespace fs = std::filesystem;
using th::test::runCommand;

fs::path cacheDir() {
  return th::test::binaryDir() / "test_tmp" / "edit_cache";
}

using th::test::DefaultHead;

app::EditConfig configFor(const DefaultHead& d, const fs::path& out,
                          const std::optional<fs::path>& landmarks) {
  app::EditConfig c;
  c.input = d.head;
  c.landmarks = landmarks;
  c.generic = face::defaultFacePath();
  c.out = out;
  c.cacheDir = cacheDir();
  return c;
}

// The cage vertex with the strongest pull on the face and an outward drag of 8 % of the height.
std::pair<int, Eigen::Vector3d> strongDrag(const app::EditSession& s) {
  Eigen::Index j = 0;
  s.binding().H.colwise().maxCoeff().maxCoeff(&j);
  const th::MatX3d C = s.cage();
  const Eigen::Vector3d out = (C.row(j).transpose() - s.inputCage()->centroid).normalized();
  return {static_cast<int>(j), 0.08 * s.headHeight() * out};
}

const engine::RgbaImage& draw(engine::Renderer& r, const app::EditScene& scene,
                              const app::EditSession& s, const app::EditView& v,
                              const app::DragPreview& preview = {}) {
  r.setMesh(scene.mesh(s, v.scene));
  r.setMarkedVertices(scene.markedVertices(s, v.scene));
  r.setControlPoints(scene.cagePositions(s, v.scene, preview));
  return r.render(engine::FrameInput{}, app::editCamera(scene, s, v));
}

TEST(EngineGoldenEdit, MarkingFittedAndDraggedFrames) {
  TH_MAKE_RENDERER(renderer, 256, 256);
  const DefaultHead d;
  const fs::path tmp = th::test::freshTempDir("edit_golden");
  // Marking: the first 20 points placed; the guide beside the head shows the next one.
  th::test::writeLandmarkSubset(d.landmarks, tmp / "partial.json",
                                [](const nlohmann::json&, size_t i) { return i < 20; });
  {
    app::EditSession marking(configFor(d, tmp / "a", tmp / "partial.json"));
    app::EditScene scene(marking);
    app::EditView view;
    view.width = view.height = 256;
    view.scene.currentPoint = marking.nextUnplaced();
    th::test::expectMatchesGolden(draw(*renderer, scene, marking, view), "edit_marking");
  }
  app::EditSession s(configFor(d, tmp / "b", d.landmarks));
  ASSERT_TRUE(s.hasFit());
  app::EditScene scene(s);
  app::EditView view;
  view.width = view.height = 256;
  view.scene.head = false;
  th::test::expectMatchesGolden(draw(*renderer, scene, s, view), "edit_fitted");

  // GPU == CPU: the fitted part of the combined mesh is EditSession::fitted().
  const std::vector<float> gpu = renderer->deform(engine::FrameInput{});
  const th::MatX3d cpu = s.fitted();
  double worst = 0;
  for (Eigen::Index i = 0; i < cpu.rows(); ++i)
    for (int c = 0; c < 3; ++c)
      worst = std::max(
          worst, std::abs(gpu[3 * static_cast<size_t>(i) + static_cast<size_t>(c)] - cpu(i, c)));
  EXPECT_LT(worst, 1e-5 * s.headHeight());

  // A drag, plain colours, no cage: the face moves near the dragged vertex only.
  view.scene.cage = false;
  view.scene.distanceColours = false;
  const engine::RgbaImage before = draw(*renderer, scene, s, view);
  const auto [j, delta] = strongDrag(s);
  // In progress (DragPreview): the next frame already shows it ...
  const engine::RgbaImage during = draw(*renderer, scene, s, view, {j, delta, false});
  ASSERT_TRUE(s.dragCage(j, delta, false).ok);
  // ... and the committed drag draws (almost) the same picture.
  const engine::RgbaImage after = draw(*renderer, scene, s, view);
  th::test::expectMatchesGolden(after, "edit_dragged");
  EXPECT_LE(engine::compareImages(during, after, 24).fractionAbove, 0.002);
  const engine::ImageDiff moved = engine::compareImages(before, after, 24);
  EXPECT_GT(moved.fractionAbove, 0.002) << "the drag must visibly move the face";
  // Pixels that changed lie around the dragged vertex's projection.
  const th::MatX3d C = s.cage();
  const auto at = engine::projectToScreen(app::editCamera(scene, s, view),
                                          {C(j, 0), C(j, 1), C(j, 2)}, 256, 256);
  int near = 0, far = 0;
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      const size_t p = 4 * (static_cast<size_t>(y) * 256 + static_cast<size_t>(x));
      int diff = 0;
      for (int c = 0; c < 3; ++c)
        diff = std::max(diff, std::abs(before.pixels[p + c] - after.pixels[p + c]));
      if (diff <= 24) continue;
      (std::hypot(x - at[0], y - at[1]) < 80 ? near : far) += 1;
    }
  EXPECT_GT(near, 10 * std::max(far, 1))
      << near << " changed pixels near the vertex, " << far << " far";
  EXPECT_EQ(renderer->validationMessageCount(), 0);
}

TEST(EditWindow, SyntheticClicksPlaceDragAndSaveUnderXvfb) {
  if (runCommand("command -v xvfb-run").status != 0) {
    if (th::test::vulkanRequired()) FAIL() << "xvfb-run is not installed (Debian: xvfb)";
    GTEST_SKIP() << "xvfb-run not installed";
  }
  const DefaultHead d;
  const fs::path tmp = th::test::freshTempDir("edit_window");
  // All points but the chin 2.1.
  const auto dropped = th::test::writeLandmarkSubset(
      d.landmarks, tmp / "partial.json",
      [](const nlohmann::json& l, size_t) { return l["name"] != "2.1"; });
  ASSERT_EQ(dropped.size(), 1u);
  Eigen::Vector3d chin = Eigen::Vector3d::Zero();
  for (int c = 0; c < 3; ++c)
    chin[c] = dropped[0]["position"][static_cast<size_t>(c)].get<double>();

  // Where the chin and the dragged cage vertex appear in the 640×480 window (as the command
  // computes its camera: the scene before the fit frames the head and the guide).
  app::EditSession before(configFor(d, tmp / "probe", tmp / "partial.json"));
  app::EditScene scene(before);
  app::EditView view;
  view.width = 640;
  view.height = 480;
  const auto click = engine::projectToScreen(app::editCamera(scene, before, view),
                                             {chin.x(), chin.y(), chin.z()}, 640, 480);
  app::EditSession full(configFor(d, tmp / "probe2", d.landmarks));
  int j = 0;
  th::MatX3d C = full.cage();
  C.col(0).maxCoeff(&j);  // the right-most cage vertex: dragged outwards, it folds nothing
  const auto grab = engine::projectToScreen(app::editCamera(scene, full, view),
                                            {C(j, 0), C(j, 1), C(j, 2)}, 640, 480);

  nlohmann::json events = nlohmann::json::array();
  auto wait = [&](int n) {
    for (int i = 0; i < n; ++i) events.push_back({{"kind", "wait"}});
  };
  wait(2);
  events.push_back({{"kind", "button"}, {"pressed", true}, {"x", click[0]}, {"y", click[1]}});
  events.push_back({{"kind", "button"}, {"pressed", false}, {"x", click[0]}, {"y", click[1]}});
  wait(2);
  events.push_back({{"kind", "button"}, {"pressed", true}, {"x", grab[0]}, {"y", grab[1]}});
  for (int k = 1; k <= 3; ++k)
    events.push_back({{"kind", "cursor"}, {"x", grab[0] + 8 * k}, {"y", grab[1]}});
  events.push_back({{"kind", "button"}, {"pressed", false}, {"x", grab[0] + 24}, {"y", grab[1]}});
  wait(1);
  events.push_back({{"kind", "key"}, {"key", "S"}});
  events.push_back({{"kind", "key"}, {"key", "Q"}});
  std::ofstream(tmp / "events.json") << nlohmann::json{{"events", events}}.dump();

  const auto r = runCommand(
      "timeout 300 xvfb-run -a -s '-screen 0 1024x768x24' " + std::string(TH_TALKINGHEAD_EXE) +
      " edit --input '" + d.head.string() + "' --landmarks '" + (tmp / "partial.json").string() +
      "' --out '" + (tmp / "out").string() + "' --cache-dir '" + cacheDir().string() +
      "' --size 640x480 --validation --synthetic-input '" + (tmp / "events.json").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("0 Vulkan validation messages"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("56/56 points placed"), std::string::npos) << r.output;
  // The click placed the chin on the head near its true place; the drag moved one cage vertex
  // (and only it: mirror mode is off) to the right, in the screen plane (the window says why
  // when a drag is refused).
  const th::Mesh head = th::readObj(d.head);
  const calibrate::Landmarks saved =
      calibrate::readLandmarks(tmp / "out" / "input_landmarks.json", head);
  EXPECT_LT((saved.find("2.1")->position - chin).norm(), 0.02 * full.headHeight());
  const th::Mesh edited = th::readObj(tmp / "out" / "edited_cage.obj");
  ASSERT_EQ(edited.V.rows(), C.rows());
  app::EditSession replayed(configFor(d, tmp / "probe3", tmp / "out" / "input_landmarks.json"));
  const th::MatX3d motion = edited.V - replayed.cage();
  int movedCount = 0;
  Eigen::Index movedVertex = 0;
  for (Eigen::Index v = 0; v < motion.rows(); ++v)
    if (motion.row(v).norm() > 1e-4 * full.headHeight()) ++movedCount, movedVertex = v;
  EXPECT_EQ(movedCount, 1);
  EXPECT_GT(motion(movedVertex, 0), 0.0);
  EXPECT_GT(std::abs(motion(movedVertex, 0)), 5 * std::abs(motion(movedVertex, 1)));
  EXPECT_TRUE(fs::exists(tmp / "out" / "mesh.obj"));
}

}  // namespace
