// `fdp build` / faps::buildFdp: zones by rule on the default face and on shared heads, and clear
// errors naming the point for bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <set>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/obj_io.h"
#include "faps/fdp.h"
#include "faps/zone_builder.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
const fs::path kFace = TH_DEFAULT_FACE_DIR;

const th::Mesh& mesh() {
  static const th::Mesh m = th::readObj(kFace / "generic_head.obj");
  return m;
}
faps::FeaturePointVertices points() {
  return faps::readFeaturePointVertices((kFace / "feature_points.json").string(), mesh());
}

// Runs f and returns the InputError's text (fails if none is thrown).
template <class Fn>
std::string errorOf(Fn f) {
  try {
    f();
  } catch (const th::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

TEST(FdpBuild, CoversEveryZoneFapOnTheDefaultFace) {
  faps::ZoneBuildReport report;
  const faps::Fdp fdp = faps::buildFdp(mesh(), points(), "generic_head.obj", "fp.json", &report);
  std::set<int> driven;
  for (const faps::FdpItem& item : fdp.items) {
    for (const faps::Influence& in : item.influences) driven.insert(in.fap);
    if (!item.influences.empty()) {
      EXPECT_TRUE(std::binary_search(item.indices.begin(), item.indices.end(), item.controlVertex))
          << item.name;
    }
  }
  // Every low-level FAP but the rigid ones (23–28 eyes, 48–50 head) has a zone.
  for (int n = 3; n <= 68; ++n) {
    const bool rigid = (n >= 23 && n <= 28) || (n >= 48 && n <= 50);
    EXPECT_EQ(driven.count(n) == 1, !rigid) << "FAP " << n;
  }
  EXPECT_NE(fdp.find("7.1"), nullptr);
  EXPECT_NE(fdp.find("9.15"), nullptr);
}

TEST(FdpBuild, CommandWritesAnFdpThatReadsBack) {
  const fs::path dir = th::test::freshTempDir("fdp_build_cmd");
  const std::string cmd = std::string(TH_TALKINGHEAD_EXE) + " fdp build --mesh " +
                          (kFace / "generic_head.obj").string() + " --landmarks " +
                          (kFace / "feature_points.json").string() + " --out " +
                          (dir / "out.fdp").string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const faps::Fdp built = faps::readFdp(dir / "out.fdp", mesh().vertexCount());
  const faps::Fdp shipped = faps::readFdp(kFace / "generic_head.fdp", mesh().vertexCount());
  ASSERT_EQ(built.items.size(), shipped.items.size());
  for (size_t i = 0; i < built.items.size(); ++i) {
    EXPECT_EQ(built.items[i].name, shipped.items[i].name);
    EXPECT_EQ(built.items[i].controlVertex, shipped.items[i].controlVertex);
    EXPECT_EQ(built.items[i].influences, shipped.items[i].influences);
    // Zones agree up to vertices on the radius (the OBJ rounds positions).
    const double a = static_cast<double>(built.items[i].indices.size()),
                 b = static_cast<double>(shipped.items[i].indices.size());
    EXPECT_LE(std::abs(a - b), 0.02 * std::max(a, b) + 1) << built.items[i].name;
  }
}

TEST(FdpBuild, MissingFapuPointIsNamed) {
  for (const char* name : {"3.5", "8.3", "2.2"}) {
    auto p = points();
    p.erase(name);
    const std::string msg = errorOf([&] { faps::buildFdp(mesh(), p, "m.obj", "fp.json"); });
    EXPECT_NE(msg.find(name), std::string::npos) << msg;
    EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
  }
}

TEST(FdpBuild, MissingSubnasaleIsEstimatedAndReported) {
  auto p = points();
  p.erase("9.15");
  faps::ZoneBuildReport report;
  const faps::Fdp fdp = faps::buildFdp(mesh(), p, "m.obj", "fp.json", &report);
  ASSERT_NE(fdp.find("9.15"), nullptr);
  bool noted = false;
  for (const auto& n : report.notes)
    noted |= n.find("9.15") != std::string::npos && n.find("estimated") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(FdpBuild, MisnamedPointIsNamed) {
  auto p = points();
  p["2.99"] = 5;
  std::string msg = errorOf([&] { faps::buildFdp(mesh(), p, "m.obj", "fp.json"); });
  EXPECT_NE(msg.find("2.99"), std::string::npos) << msg;
  const fs::path dir = th::test::freshTempDir("fdp_build_misnamed");
  th::writeFileAtomically(dir / "fp.json", R"({"landmarks": [{"name": "mouth", "vertex": 3}]})");
  msg = errorOf([&] { faps::readFeaturePointVertices((dir / "fp.json").string(), mesh()); });
  EXPECT_NE(msg.find("mouth"), std::string::npos) << msg;
}

TEST(FdpBuild, PointOffTheSurfaceOrOutsideTheMeshIsNamed) {
  const fs::path dir = th::test::freshTempDir("fdp_build_off_surface");
  th::writeFileAtomically(dir / "off.json",
                          R"({"landmarks": [{"name": "9.3", "position": [0, 0, 40]}]})");
  std::string msg =
      errorOf([&] { faps::readFeaturePointVertices((dir / "off.json").string(), mesh()); });
  EXPECT_NE(msg.find("9.3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not on the surface"), std::string::npos) << msg;
  th::writeFileAtomically(dir / "range.json",
                          R"({"landmarks": [{"name": "2.1", "vertex": 99999999}]})");
  msg = errorOf([&] { faps::readFeaturePointVertices((dir / "range.json").string(), mesh()); });
  EXPECT_NE(msg.find("2.1"), std::string::npos) << msg;
  // A position that sits on the surface snaps to the nearest vertex.
  const int v = points().at("9.3");
  th::writeFileAtomically(dir / "on.json", "{\"landmarks\": [{\"name\": \"9.3\", \"position\": [" +
                                               std::to_string(mesh().V(v, 0)) + ", " +
                                               std::to_string(mesh().V(v, 1)) + ", " +
                                               std::to_string(mesh().V(v, 2)) + "]}]}");
  EXPECT_EQ(faps::readFeaturePointVertices((dir / "on.json").string(), mesh()).at("9.3"), v);
}

TEST(FdpBuild, NonManifoldMeshIsRejected) {
  th::Mesh m = mesh();
  // A fin: a third triangle on an existing edge.
  const int a = m.F(0, 0), b = m.F(0, 1);
  m.V.conservativeResize(m.V.rows() + 1, 3);
  m.V.row(m.V.rows() - 1) = m.V.row(a) + Eigen::RowVector3d(0, 0, 1);
  m.F.conservativeResize(m.F.rows() + 1, 3);
  m.F.row(m.F.rows() - 1) << a, b, static_cast<int>(m.V.rows() - 1);
  const std::string msg = errorOf([&] { faps::buildFdp(m, points(), "fin.obj", "fp.json"); });
  EXPECT_NE(msg.find("non-manifold"), std::string::npos) << msg;
  EXPECT_NE(msg.find(std::to_string(std::min(a, b))), std::string::npos) << msg;
}

TEST(FdpBuild, WorksOnASharedHeadWithOnlyTheCageLandmarks) {
  TH_REQUIRE_SHARED(obj, "heads/makehuman_base.obj");
  TH_REQUIRE_SHARED(lm, "heads/makehuman_base.landmarks.json");
  const th::Mesh head = th::readObj(obj);
  faps::ZoneBuildReport report;
  const faps::Fdp fdp = faps::buildFdp(head, faps::readFeaturePointVertices(lm.string(), head),
                                       "makehuman_base.obj", lm.string(), &report);
  ASSERT_NE(fdp.find("2.2"), nullptr);
  EXPECT_FALSE(fdp.find("2.2")->indices.empty());
  EXPECT_FALSE(fdp.find("3.1")->indices.empty());
  EXPECT_EQ(fdp.find("3.3")->indices.size() > 0, true);
}

}  // namespace

// Every shared head gets an FDP that reads back and rigs — lee_perry_smith's closed eyes put
// 3.1 on 3.3, which once masked the lid's control vertex out of its own zone.
TEST(FdpBuild, EverySharedHeadsFdpReadsBack) {
  TH_REQUIRE_SHARED(heads, "heads/lee_perry_smith.obj");
  const fs::path dir = th::test::freshTempDir("fdp_build_shared");
  int built = 0;
  for (const auto& e : fs::directory_iterator(heads.parent_path())) {
    if (e.path().extension() != ".obj") continue;
    const fs::path lm = e.path().parent_path() / (e.path().stem().string() + ".landmarks.json");
    if (!fs::exists(lm)) continue;
    const fs::path out = dir / (e.path().stem().string() + ".fdp");
    const std::string cmd = std::string(TH_TALKINGHEAD_EXE) + " fdp build --mesh '" +
                            e.path().string() + "' --landmarks '" + lm.string() + "' --out '" +
                            out.string() + "' > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << e.path();
    EXPECT_NO_THROW(faps::readFdp(out)) << e.path();
    ++built;
  }
  EXPECT_GE(built, 6);
}
