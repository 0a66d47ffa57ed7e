// `talkinghead edit` in scripted mode and its EditSession: a replay of a shared head's landmarks
// reproduces `fit --method paper` byte for byte; two cage drags and an undo leave fit's face
// plus the effect of the remaining drag (local to that cage vertex); bad input gives clear
// errors and keeps the autosave. The built-in face serves as a head where ../shared is not
// needed.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/obj_io.h"
#include "edit_session.h"
#include "edit_test_support.h"
#include "face/face.h"
#include "face/fit_face.h"
#include "test_support.h"

namespace {
namespace fs = std::filesystem;
using th::test::runCommand;

const std::string kExe = TH_TALKINGHEAD_EXE;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// One binding cache for the whole suite (the harmonic solve is the slow part).
fs::path cacheDir() {
  return th::test::binaryDir() / "test_tmp" / "edit_cache";
}

// The landmarks file as "place" actions (vertex when given, as readLandmarks reads them).
nlohmann::json placeActions(const fs::path& landmarks) {
  nlohmann::json doc;
  std::ifstream(landmarks) >> doc;
  nlohmann::json actions = nlohmann::json::array();
  for (const auto& l : doc["landmarks"]) {
    nlohmann::json a = {{"action", "place"}, {"name", l["name"]}};
    if (l.contains("vertex"))
      a["vertex"] = l["vertex"];
    else
      a["position"] = l["position"];
    actions.push_back(a);
  }
  return actions;
}

void writeScript(const fs::path& path, const nlohmann::json& actions) {
  std::ofstream(path) << nlohmann::json{{"actions", actions}}.dump(1);
}

// Without --landmarks edit starts from the automatic proposal; these tests place the points
// themselves, so they start empty ("none") unless they name a file.
std::string editCommand(const fs::path& head, const fs::path& out, const fs::path& script,
                        const std::string& extra = "") {
  const std::string start =
      extra.find("--landmarks") == std::string::npos ? " --landmarks none " : " ";
  return "timeout 300 " + kExe + " edit --input '" + head.string() + "' --out '" + out.string() +
         "' --script '" + script.string() + "' --headless --quiet --cache-dir '" +
         cacheDir().string() + "'" + start + extra;
}

const char* kFolderFiles[] = {"mesh.obj",         "face.fdp",       "landmarks.json",
                              "generic_cage.obj", "input_cage.obj", "face.json"};

// Replays ict_neutral's landmarks as place actions and saves: the folder must equal `fit`'s with
// the same method flag ("" = both commands' defaults, i.e. refined) byte for byte.
void expectReplayEqualsFit(const fs::path& head, const fs::path& landmarks, const fs::path& tmp,
                           const std::string& methodFlag) {
  // Both runs take the binding from the same cache: a freshly solved H (double) and the cached
  // one (float, binding_cache.h) differ by ~1e-7, so a warm-up fit fills the cache first.
  const std::string fitCommand = "timeout 300 " + kExe + " fit " + methodFlag +
                                 " --quiet --no-measure --input '" + head.string() +
                                 "' --landmarks '" + landmarks.string() + "' --cache-dir '" +
                                 cacheDir().string() + "' --out ";
  const auto warm = runCommand(fitCommand + "'" + (tmp / "warm").string() + "'");
  ASSERT_EQ(warm.status, 0) << warm.output;
  const auto fit = runCommand(fitCommand + "'" + (tmp / "fit").string() + "'");
  ASSERT_EQ(fit.status, 0) << fit.output;
  nlohmann::json actions = placeActions(landmarks);
  actions.push_back({{"action", "save"}});
  writeScript(tmp / "replay.json", actions);
  const auto r = runCommand(editCommand(head, tmp / "edit", tmp / "replay.json", methodFlag));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : kFolderFiles) {
    ASSERT_TRUE(fs::exists(tmp / "edit" / f)) << f;
    EXPECT_TRUE(slurp(tmp / "fit" / f) == slurp(tmp / "edit" / f)) << f << " differs from fit's";
  }
}

TEST(EditScript, ReplayWithTheDefaultRefinedMethodEqualsFitByteForByte) {
  TH_REQUIRE_SHARED(head, "heads/ict_neutral.obj");
  TH_REQUIRE_SHARED(landmarks, "heads/ict_neutral.landmarks.json");
  expectReplayEqualsFit(head, landmarks, th::test::freshTempDir("edit_replay_refined"), "");
}

TEST(EditScript, ReplayOfSharedLandmarksEqualsFitByteForByte) {
  TH_REQUIRE_SHARED(head, "heads/ict_neutral.obj");
  TH_REQUIRE_SHARED(landmarks, "heads/ict_neutral.landmarks.json");
  const fs::path tmp = th::test::freshTempDir("edit_replay");
  expectReplayEqualsFit(head, landmarks, tmp, "--method paper");
  // The marks saved are the file's (same vertices, same positions).
  const th::Mesh mesh = th::readObj(head);
  const calibrate::Landmarks a = calibrate::readLandmarks(landmarks, mesh);
  const calibrate::Landmarks b =
      calibrate::readLandmarks(tmp / "edit" / "input_landmarks.json", mesh);
  for (size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].vertex, b.points[i].vertex) << a.points[i].name;
    EXPECT_EQ(a.points[i].position, b.points[i].position) << a.points[i].name;
  }
  EXPECT_TRUE(fs::exists(tmp / "edit" / "landmarks.autosave.json"));
}

TEST(EditScript, TwoDragsAndAnUndoLeaveFitPlusTheRemainingDrag) {
  TH_REQUIRE_SHARED(head, "heads/ict_neutral.obj");
  TH_REQUIRE_SHARED(landmarks, "heads/ict_neutral.landmarks.json");
  const fs::path tmp = th::test::freshTempDir("edit_drags");
  // The session in-process (for H, the cage and the rescale) — the command is checked against it.
  app::EditConfig config;
  config.input = head;
  config.landmarks = landmarks;
  config.generic = face::defaultFacePath();
  config.out = tmp / "session";
  config.cacheDir = cacheDir();
  config.options.method = calibrate::FitMethod::Paper;  // drags then act exactly as S·H·D
  app::EditSession session(config);
  ASSERT_TRUE(session.hasFit());
  const th::MatX3d fitV = session.fitted();
  const th::MatX3d cage = session.cage();
  const Eigen::Vector3d centroid = session.inputCage()->centroid;
  const auto& H = session.binding().H;
  // The cage vertex with the strongest pull on the face, dragged outwards by 5 % of the height;
  // a second one on the other side, whose drag is undone.
  Eigen::Index kept = 0, undone = 0;
  H.colwise().maxCoeff().maxCoeff(&kept);
  Eigen::VectorXd pull = H.colwise().maxCoeff().transpose();
  for (Eigen::Index j = 0; j < pull.size(); ++j)
    if ((cage.row(j) - cage.row(kept)).norm() < 0.5 * session.headHeight()) pull[j] = -1;
  pull.maxCoeff(&undone);
  const double h = session.headHeight();
  const Eigen::Vector3d d1 = 0.05 * h * (cage.row(undone).transpose() - centroid).normalized();
  const Eigen::Vector3d d2 = 0.05 * h * (cage.row(kept).transpose() - centroid).normalized();
  nlohmann::json actions = placeActions(landmarks);
  actions.push_back({{"action", "drag"}, {"vertex", kept}, {"delta", {d2.x(), d2.y(), d2.z()}}});
  actions.push_back({{"action", "drag"}, {"vertex", undone}, {"delta", {d1.x(), d1.y(), d1.z()}}});
  actions.push_back({{"action", "undo"}});
  actions.push_back({{"action", "save"}});
  writeScript(tmp / "drags.json", actions);
  const auto r = runCommand(editCommand(head, tmp / "edit", tmp / "drags.json", "--method paper"));
  ASSERT_EQ(r.status, 0) << r.output;

  // Landmarks identical to the file's.
  const th::Mesh mesh = th::readObj(head);
  const calibrate::Landmarks a = calibrate::readLandmarks(landmarks, mesh);
  const calibrate::Landmarks b =
      calibrate::readLandmarks(tmp / "edit" / "input_landmarks.json", mesh);
  for (size_t i = 0; i < a.points.size(); ++i) EXPECT_EQ(a.points[i].vertex, b.points[i].vertex);
  // The edited cage: only `kept` moved, by d2.
  const th::Mesh edited = th::readObj(tmp / "edit" / "edited_cage.obj");
  ASSERT_EQ(edited.V.rows(), cage.rows());
  th::MatX3d expectCage = cage;
  expectCage.row(kept) += d2.transpose();
  EXPECT_LT((edited.V - expectCage).cwiseAbs().maxCoeff(), 1e-6 * h);
  // The fitted face: fit's plus S·H·δ (OBJ text keeps ~1e-9 relative).
  const th::Mesh saved = th::readObj(tmp / "edit" / "mesh.obj");
  th::MatX3d delta = th::MatX3d::Zero(cage.rows(), 3);
  delta.row(kept) = d2.transpose();
  const th::MatX3d expected = fitV + (H * delta) * session.rescaleFactor().asDiagonal();
  EXPECT_LT((saved.V - expected).cwiseAbs().maxCoeff(), 1e-6 * h);
  // The drag moves the face near that cage vertex, and hardly anywhere far from it.
  const Eigen::VectorXd moved = (saved.V - fitV).rowwise().norm();
  EXPECT_GT(moved.maxCoeff(), 0.02 * d2.norm()) << "the drag must visibly move the face";
  Eigen::Index most = 0;
  moved.maxCoeff(&most);
  EXPECT_LT((fitV.row(most) - cage.row(kept)).norm(), 0.3 * h);
  double far = 0;
  for (Eigen::Index i = 0; i < fitV.rows(); ++i)
    if ((fitV.row(i) - cage.row(kept)).norm() > 0.6 * h) far = std::max(far, moved[i]);
  EXPECT_LT(far, 0.1 * moved.maxCoeff()) << "the drag moved the face far from the cage vertex";
}

// The built-in face as the head (its own 56 landmarks): no ../shared needed.
using th::test::DefaultHead;

TEST(EditScript, UnknownPointNameFailsClearlyAndKeepsTheAutosave) {
  const DefaultHead d;
  const fs::path tmp = th::test::freshTempDir("edit_unknown");
  nlohmann::json actions = placeActions(d.landmarks);
  actions = nlohmann::json::array(
      {actions[0], actions[1], {{"action", "place"}, {"name", "99.9"}, {"vertex", 3}}});
  writeScript(tmp / "bad.json", actions);
  const auto r = runCommand(editCommand(d.head, tmp / "out", tmp / "bad.json"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(
      r.output.find("actions[2] (place): '99.9' is not one of the 56 required feature points"),
      std::string::npos)
      << r.output;
  nlohmann::json autosave;
  std::ifstream(tmp / "out" / "landmarks.autosave.json") >> autosave;
  ASSERT_EQ(autosave["landmarks"].size(), 2u) << "the two points placed before the error are kept";
  EXPECT_EQ(autosave["landmarks"][0]["name"], actions[0]["name"]);
}

TEST(EditScript, ClickThatMissesTheHeadFailsClearly) {
  const DefaultHead d;
  const fs::path tmp = th::test::freshTempDir("edit_miss");
  writeScript(tmp / "miss.json", {{{"action", "place"}, {"name", "2.1"}, {"pixel", {2, 2}}}});
  const auto r = runCommand(editCommand(d.head, tmp / "out", tmp / "miss.json", "--size 320x240"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("the click missed the head"), std::string::npos) << r.output;
}

TEST(EditScript, MirroredLandmarksThatFoldTheCageAreRejected) {
  const DefaultHead d;
  const fs::path tmp = th::test::freshTempDir("edit_fold");
  // Every point on its mirror partner's vertex: the base cage turns inside out.
  nlohmann::json doc;
  std::ifstream(d.landmarks) >> doc;
  nlohmann::json actions = nlohmann::json::array();
  for (const auto& l : doc["landmarks"]) {
    const nlohmann::json* best = nullptr;
    double bestD = 1e300;
    for (const auto& m : doc["landmarks"]) {
      const double dx = m["position"][0].get<double>() + l["position"][0].get<double>();
      const double dy = m["position"][1].get<double>() - l["position"][1].get<double>();
      const double dz = m["position"][2].get<double>() - l["position"][2].get<double>();
      if (dx * dx + dy * dy + dz * dz < bestD) bestD = dx * dx + dy * dy + dz * dz, best = &m;
    }
    actions.push_back({{"action", "place"}, {"name", l["name"]}, {"vertex", (*best)["vertex"]}});
  }
  actions.push_back({{"action", "save"}});
  writeScript(tmp / "fold.json", actions);
  const auto r = runCommand(editCommand(d.head, tmp / "out", tmp / "fold.json"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("cannot build the input cage"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("inside out"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "out" / "mesh.obj"));
  nlohmann::json autosave;
  std::ifstream(tmp / "out" / "landmarks.autosave.json") >> autosave;
  EXPECT_EQ(autosave["landmarks"].size(), 55u) << "the 55 accepted marks are kept";
}

TEST(EditScript, UnreadableFilesGiveClearErrors) {
  const DefaultHead d;
  const fs::path tmp = th::test::freshTempDir("edit_unreadable");
  std::ofstream(tmp / "broken.json") << "{\"actions\": [ {\"action\": ";
  auto r = runCommand(editCommand(d.head, tmp / "out", tmp / "broken.json"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("broken.json"), std::string::npos) << r.output;
  writeScript(tmp / "ok.json", nlohmann::json::array());
  r = runCommand(editCommand(tmp / "missing.obj", tmp / "out", tmp / "ok.json"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("missing.obj"), std::string::npos) << r.output;
  std::ofstream(tmp / "partial.json") << R"({"landmarks": [{"name": "2.1", "vertex": -4}]})";
  r = runCommand(editCommand(d.head, tmp / "out", tmp / "ok.json",
                             "--landmarks '" + (tmp / "partial.json").string() + "'"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("landmarks[0].vertex"), std::string::npos) << r.output;
}

// Without --landmarks the session starts from the proposal: all 56 placed as "auto" with their
// confidence, offered least confident first; a point the user moves is saved as "manual", the
// others keep "auto" and their confidence, and a resumed autosave keeps both.
TEST(EditScript, StartsFromTheProposalAndMarksMovedPointsManual) {
  const DefaultHead d;
  const fs::path tmp = th::test::freshTempDir("edit_proposal");
  // Move 10.6 onto the generic's own 10.6 vertex (the head is the generic itself).
  nlohmann::json doc;
  std::ifstream(d.landmarks) >> doc;
  int vertex = -1;
  for (const auto& l : doc["landmarks"])
    if (l["name"] == "10.6") vertex = l["vertex"].get<int>();
  ASSERT_GE(vertex, 0);
  writeScript(tmp / "move.json",
              nlohmann::json::array({{{"action", "place"}, {"name", "10.6"}, {"vertex", vertex}},
                                     {{"action", "save"}}}));
  const std::string cmd =
      "timeout 300 " + kExe + " edit --input '" + d.head.string() + "' --out '" +
      (tmp / "out").string() + "' --script '" + (tmp / "move.json").string() +
      "' --headless --quiet --method paper --cache-dir '" + cacheDir().string() + "'";
  const auto r = runCommand(cmd);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("started from the automatic proposal"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("least confident:"), std::string::npos) << r.output;
  nlohmann::json saved;
  std::ifstream(tmp / "out" / "input_landmarks.json") >> saved;
  ASSERT_EQ(saved["landmarks"].size(), 56u);
  int manual = 0;
  for (const auto& l : saved["landmarks"]) {
    if (l["name"] == "10.6") {
      EXPECT_EQ(l["method"], "manual");
      EXPECT_FALSE(l.contains("confidence"));
      EXPECT_EQ(l["vertex"], vertex);
      ++manual;
    } else {
      EXPECT_EQ(l["method"], "auto") << l["name"];
      ASSERT_TRUE(l.contains("confidence")) << l["name"];
      EXPECT_GE(l["confidence"].get<double>(), 0.0);
      EXPECT_LE(l["confidence"].get<double>(), 1.0);
    }
  }
  EXPECT_EQ(manual, 1);

  // In-process, resumed from that save: 55 left to review, in rising confidence.
  app::EditConfig config;
  config.input = d.head;
  config.landmarks = tmp / "out" / "input_landmarks.json";
  config.generic = face::defaultFacePath();
  config.out = tmp / "resumed";
  config.cacheDir = cacheDir();
  config.options.method = calibrate::FitMethod::Paper;
  app::EditSession s(config);
  const std::vector<std::string> order = s.reviewOrder();
  ASSERT_EQ(order.size(), 55u);
  EXPECT_EQ(std::find(order.begin(), order.end(), "10.6"), order.end());
  double previous = -1;
  for (const std::string& n : order) {
    const auto names = calibrate::requiredLandmarkNames();
    const size_t i = static_cast<size_t>(std::find(names.begin(), names.end(), n) - names.begin());
    EXPECT_GE(s.marks()[i]->confidence, previous) << n;
    previous = s.marks()[i]->confidence;
  }
  // Moving the least confident one takes it off the list.
  const size_t first =
      static_cast<size_t>(std::find(calibrate::requiredLandmarkNames().begin(),
                                    calibrate::requiredLandmarkNames().end(), order.front()) -
                          calibrate::requiredLandmarkNames().begin());
  Eigen::Vector3d moved = s.marks()[first]->position;
  ASSERT_TRUE(s.place(order.front(), {-1, moved}).ok);
  EXPECT_EQ(s.reviewOrder().size(), 54u);
  EXPECT_TRUE(s.marks()[first]->method.empty());
}

TEST(EditSession, ResumesPartialMarksUndoRedoAndRejectsBadDrags) {
  const DefaultHead d;
  const fs::path tmp = th::test::freshTempDir("edit_session");
  // A partial file: all but 3.5.
  const auto dropped = th::test::writeLandmarkSubset(
      d.landmarks, tmp / "partial.json",
      [](const nlohmann::json& l, size_t) { return l["name"] != "3.5"; });
  ASSERT_EQ(dropped.size(), 1u);
  const int missingVertex = dropped[0]["vertex"].get<int>();
  app::EditConfig config;
  config.input = d.head;
  config.landmarks = tmp / "partial.json";
  config.generic = face::defaultFacePath();
  config.out = tmp / "out";
  config.cacheDir = cacheDir();
  app::EditSession s(config);
  EXPECT_EQ(s.placedCount(), 55);
  EXPECT_EQ(s.nextUnplaced(), "3.5");
  EXPECT_FALSE(s.hasFit());
  EXPECT_FALSE(s.save().ok);
  EXPECT_FALSE(s.dragCage(0, Eigen::Vector3d(0, 0, 1), false).ok);
  // Two points on one vertex are refused.
  const app::ActionResult dup = s.place("3.5", {s.marks()[0]->vertex, Eigen::Vector3d::Zero()});
  EXPECT_FALSE(dup.ok);
  EXPECT_NE(dup.message.find("share vertex"), std::string::npos) << dup.message;
  ASSERT_TRUE(s.place("", {missingVertex, Eigen::Vector3d::Zero()}).ok);
  ASSERT_TRUE(s.hasFit());
  const th::MatX3d fitted0 = s.fitted();
  // A drag that pulls a cage vertex through the head folds the cage: refused, nothing changes.
  const th::MatX3d C = s.cage();
  const Eigen::Vector3d c = s.inputCage()->centroid;
  const Eigen::Vector3d inward = 1.8 * (c - C.row(0).transpose());
  const app::ActionResult bad = s.dragCage(0, inward, false);
  EXPECT_FALSE(bad.ok);
  EXPECT_EQ((s.fitted() - fitted0).cwiseAbs().maxCoeff(), 0.0);
  // A small outward drag with its mirror partner, then undo and redo.
  const int j = 0, partner = s.mirrorCageVertex(0);
  ASSERT_GE(partner, 0);
  const Eigen::Vector3d out = 0.02 * s.headHeight() * (C.row(j).transpose() - c).normalized();
  ASSERT_TRUE(s.dragCage(j, out, true).ok);
  const th::MatX3d C1 = s.cage();
  EXPECT_LT((C1.row(j) - C.row(j) - out.transpose()).norm(), 1e-12);
  if (partner != j) {
    EXPECT_LT(
        (C1.row(partner) - C.row(partner) - Eigen::RowVector3d(-out.x(), out.y(), out.z())).norm(),
        1e-12);
  }
  ASSERT_TRUE(s.undo().ok);
  EXPECT_EQ((s.fitted() - fitted0).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_TRUE(s.redo().ok);
  EXPECT_EQ((s.cage() - C1).cwiseAbs().maxCoeff(), 0.0);
  // The GPU's cage reproduces fitted() through H (harmonic coordinates sum to one).
  const th::MatX3d viaGpuCage = s.binding().H * s.gpuCage();
  EXPECT_LT((viaGpuCage - s.fitted()).cwiseAbs().maxCoeff(), 1e-4 * s.headHeight());
  // Mirror mode: clearing 3.5 and placing it as the mirror image of its partner lands it next
  // to where the file has it (the built-in face is symmetric).
  const std::string partnerName = s.mirrorOf("3.5");
  ASSERT_FALSE(partnerName.empty());
  ASSERT_TRUE(s.clear("3.5").ok);
  ASSERT_TRUE(s.placeMirror(partnerName).ok);
  const int k35 = 31;  // 3.5 in canonical order
  ASSERT_EQ(std::string(calibrate::requiredLandmarkNames()[k35]), "3.5");
  ASSERT_TRUE(s.marks()[k35].has_value());
  const th::Mesh head = th::readObj(d.head);
  EXPECT_LT((s.marks()[k35]->position - head.V.row(missingVertex).transpose()).norm(),
            0.01 * s.headHeight());
  EXPECT_TRUE(s.hasFit());
  // Clearing a point drops the fit; the autosave follows every change.
  ASSERT_TRUE(s.clear("2.1").ok);
  EXPECT_FALSE(s.hasFit());
  nlohmann::json autosave;
  std::ifstream(tmp / "out" / "landmarks.autosave.json") >> autosave;
  EXPECT_EQ(autosave["landmarks"].size(), 55u);
}

// Issue 22, defect 14: vertex 1099511627776 (2^40) silently became vertex 0 (integer
// truncation), and view zoom 0 or -1 drew blank frames. A script is now decoded whole before
// the session starts: each is an input error (exit 2) naming the file and the action's field,
// and nothing is placed. Defect 4: 1e400 in a script is an input error naming the line.
TEST(EditScript, OutOfRangeNumbersAreRefusedBeforeAnyWork) {
  const DefaultHead d;
  const fs::path tmp = th::test::freshTempDir("edit_ranges");
  writeScript(
      tmp / "vertex.json",
      {{{"action", "undo"}}, {{"action", "place"}, {"name", "2.1"}, {"vertex", 1099511627776LL}}});
  auto r = runCommand(editCommand(d.head, tmp / "out", tmp / "vertex.json"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("vertex.json: actions[1].vertex: integer 1099511627776 is outside "
                          "0..2147483647"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(tmp / "out" / "landmarks.autosave.json")) << "the session started";
  for (double zoom : {0.0, -1.0, 1e30}) {
    writeScript(tmp / "zoom.json", {{{"action", "view"}, {"zoom", zoom}}});
    r = runCommand(editCommand(d.head, tmp / "out", tmp / "zoom.json"));
    EXPECT_EQ(r.status, 2) << zoom << ": " << r.output;
    EXPECT_NE(r.output.find("actions[0].zoom"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("is outside 0.2..20"), std::string::npos) << r.output;
  }
  // Two place targets at once were resolved silently by precedence; now they are refused.
  writeScript(tmp / "two.json",
              {{{"action", "place"}, {"name", "2.1"}, {"vertex", 3}, {"position", {0, 0, 0}}}});
  r = runCommand(editCommand(d.head, tmp / "out", tmp / "two.json"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("place needs exactly one of vertex, position, pixel"), std::string::npos)
      << r.output;
  writeScript(tmp / "zoom_ok.json", {{{"action", "view"}, {"zoom", 2.0}, {"yaw", 30}}});
  r = runCommand(editCommand(d.head, tmp / "out", tmp / "zoom_ok.json"));
  EXPECT_EQ(r.status, 0) << r.output;
  std::ofstream(tmp / "overflow.json")
      << "{\"actions\": [\n {\"action\": \"view\",\n \"yaw\": 1e400}]}";
  r = runCommand(editCommand(d.head, tmp / "out", tmp / "overflow.json"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("overflow.json:3: invalid JSON: number overflow"), std::string::npos)
      << r.output;
}

// Issue 22, defect 10 in edit: a head with a stray unreferenced vertex and a small far-away
// triangle is fitted as `fit` fits it (both leave the stray geometry out), byte for byte.
TEST(EditScript, ReplayOfAHeadWithStrayGeometryEqualsFitByteForByte) {
  const DefaultHead d;
  const fs::path tmp = th::test::freshTempDir("edit_replay_stray");
  const th::Mesh head = th::readObj(d.head);
  const double h = th::boundingBox(head.V).extent().y();
  th::Mesh stray = head;
  stray.V.conservativeResize(head.V.rows() + 4, 3);
  stray.V.row(head.V.rows()) << 0, 2.5 * h, 0;  // no triangle uses it
  stray.V.row(head.V.rows() + 1) << 20 * h, 0, 0;
  stray.V.row(head.V.rows() + 2) << 20 * h + 0.01 * h, 0, 0;
  stray.V.row(head.V.rows() + 3) << 20 * h, 0.01 * h, 0;
  stray.F.conservativeResize(head.F.rows() + 1, 3);
  const int n = static_cast<int>(head.V.rows());
  stray.F.row(head.F.rows()) << n + 1, n + 2, n + 3;
  stray.UV.resize(0, 2);
  stray.FUV.resize(0, 3);
  th::writeObj(tmp / "stray.obj", stray);
  expectReplayEqualsFit(tmp / "stray.obj", d.landmarks, tmp, "");
}

}  // namespace
