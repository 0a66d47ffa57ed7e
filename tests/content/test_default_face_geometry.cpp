// The generated default face (content/generator): a closed, self-intersection-free, symmetric
// head with separate eyeballs in their sockets, separated lips and lids, teeth and tongue.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "calibrate/landmarks.h"
#include "common/atomic_file.h"
#include "common/json_file.h"
#include "common/point_triangle.h"
#include "face/face.h"
#include "faps/fap_table.h"
#include "mesh_checks.h"
#include "test_support.h"

namespace {

const face::Face& face() {
  static const face::Face f = face::loadFace(TH_DEFAULT_FACE_DIR);
  return f;
}
Eigen::Vector3d fp(const char* name) {
  return face().points.at(name);
}
int fpVertex(const char* name) {
  return face().fdp.find(name)->controlVertex;
}

struct Components {
  std::vector<int> label;
  int count = 0;
};
const Components& components() {
  static const Components c = [] {
    Components r;
    r.label = th::connectedComponents(face().mesh.vertexCount(), face().mesh.F, &r.count);
    return r;
  }();
  return c;
}
int componentOf(const char* name) {
  return components().label[static_cast<size_t>(fpVertex(name))];
}

TEST(DefaultFace, SizeAndPartsMatchTheManifest) {
  const th::Mesh& m = face().mesh;
  EXPECT_GE(m.vertexCount(), 5000);
  EXPECT_LE(m.vertexCount(), 15000);
  EXPECT_TRUE(m.hasUV());
  const nlohmann::json manifest = th::readJsonFile(std::string(TH_DEFAULT_FACE_DIR) + "/face.json");
  const auto& parts = manifest.at("parts");
  ASSERT_EQ(static_cast<int>(parts.size()), components().count)
      << "each part is one connected component";
  int total = 0;
  for (const auto& p : parts) {
    const int first = p.at("first_vertex").get<int>(), n = p.at("vertex_count").get<int>();
    std::set<int> labels;
    for (int v = first; v < first + n; ++v)
      labels.insert(components().label[static_cast<size_t>(v)]);
    EXPECT_EQ(labels.size(), 1u) << p.at("name");
    total += n;
  }
  EXPECT_EQ(total, m.vertexCount());
  // The skin is the largest part; eyes, teeth, tongue are their own parts.
  EXPECT_EQ(componentOf("9.3"), 0);
  std::set<int> separate = {componentOf("3.5"), componentOf("3.6"), componentOf("9.8"),
                            componentOf("9.9"), componentOf("6.1")};
  EXPECT_EQ(separate.size(), 5u);
  EXPECT_EQ(separate.count(0), 0u);
}

TEST(DefaultFace, EveryPartIsClosedAndOutwardOriented) {
  const th::Mesh& m = face().mesh;
  EXPECT_EQ(th::countUnmatchedEdges(m.F), 0);
  for (int c = 0; c < components().count; ++c)
    EXPECT_GT(th::test::signedVolume(m.V, m.F, components().label, c), 0.0) << "component " << c;
}

TEST(DefaultFace, HasNoSelfIntersections) {
  EXPECT_EQ(th::test::intersectingTrianglePairs(face().mesh.V, face().mesh.F), 0);
}

TEST(DefaultFace, LipsAreSeparatedAndTouching) {
  const th::Mesh& m = face().mesh;
  const Eigen::Vector3d up = fp("2.2"), low = fp("2.3");
  EXPECT_GT(up.y(), low.y());
  EXPECT_LT((up - low).norm(), 0.1 * face().fapu.MW0) << "neutral lips nearly touch";
  // Over the surface the way from one lip to the other goes round the mouth corners.
  const std::vector<double> d = th::test::edgeGeodesic(m.V, m.F, fpVertex("2.2"));
  EXPECT_GT(d[static_cast<size_t>(fpVertex("2.3"))], 0.8 * face().fapu.MW0);
}

TEST(DefaultFace, EyelidsAreSeparated) {
  const th::Mesh& m = face().mesh;
  for (auto [top, bottom] : {std::pair{"3.1", "3.3"}, std::pair{"3.2", "3.4"}}) {
    const double gap = (fp(top) - fp(bottom)).norm();
    const std::vector<double> d = th::test::edgeGeodesic(m.V, m.F, fpVertex(top));
    EXPECT_GT(d[static_cast<size_t>(fpVertex(bottom))], 2.0 * gap) << top << "–" << bottom;
  }
}

TEST(DefaultFace, EyeballsSitInTheirSocketsBehindTheLids) {
  const th::Mesh& m = face().mesh;
  for (const char* pupil : {"3.5", "3.6"}) {
    const int label = componentOf(pupil);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (int v = 0; v < m.vertexCount(); ++v)
      if (components().label[static_cast<size_t>(v)] == label) {
        lo = lo.cwiseMin(m.V.row(v).transpose());
        hi = hi.cwiseMax(m.V.row(v).transpose());
      }
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    // Looking out through the aperture the pupil sees nothing of the skin …
    EXPECT_EQ(
        th::test::rayHit(m.V, m.F, components().label, 0, fp(pupil), Eigen::Vector3d::UnitZ()),
        std::numeric_limits<double>::infinity())
        << pupil;
    // … while every direction more than 60° off the gaze meets the socket within a few cm.
    int open = 0;
    for (int i = 0; i < 200; ++i) {
      const double z = -1.0 + 2.0 * (i + 0.5) / 200, phi = 2.39996 * i;
      const Eigen::Vector3d dir(std::sqrt(1 - z * z) * std::cos(phi),
                                std::sqrt(1 - z * z) * std::sin(phi), z);
      if (dir.z() > 0.5) continue;
      if (th::test::rayHit(m.V, m.F, components().label, 0, centre, dir) > 0.5 * face().fapu.ES0)
        ++open;
    }
    EXPECT_EQ(open, 0) << pupil;
  }
}

TEST(DefaultFace, IsLeftRightSymmetric) {
  const th::Mesh& m = face().mesh;
  // Mirror a sample of skin vertices and measure how far they land from the skin.
  th::MatX3i skinF(0, 3);
  std::vector<Eigen::Vector3i> faces;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    if (components().label[static_cast<size_t>(m.F(f, 0))] == 0)
      faces.push_back(m.F.row(f).transpose());
  skinF.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i)
    skinF.row(static_cast<Eigen::Index>(i)) = faces[i].transpose();
  double worst = 0;
  for (int v = 0; v < m.vertexCount(); v += 37) {
    if (components().label[static_cast<size_t>(v)] != 0) continue;
    Eigen::Vector3d q = m.V.row(v).transpose();
    q.x() = -q.x();
    worst = std::max(worst, th::distanceToMesh(m.V, skinF, q));
  }
  EXPECT_LT(worst, 0.015 * face().fapu.ES0) << "worst mirrored distance";
  // Paired feature points mirror each other.
  for (auto [l, r] : {std::pair{"3.5", "3.6"}, std::pair{"8.3", "8.4"}, std::pair{"10.1", "10.2"},
                      std::pair{"4.3", "4.4"}}) {
    Eigen::Vector3d a = fp(l), b = fp(r);
    b.x() = -b.x();
    EXPECT_LT((a - b).norm(), 0.05 * face().fapu.ES0) << l << " / " << r;
  }
}

TEST(DefaultFace, CarriesAllFeaturePointsButDocumentedOnes) {
  const nlohmann::json fps =
      th::readJsonFile(std::string(TH_DEFAULT_FACE_DIR) + "/feature_points.json");
  std::set<std::string> have;
  for (const auto& p : fps.at("feature_points")) have.insert(p.at("name").get<std::string>());
  for (const faps::FeaturePointInfo& info : faps::featurePointTable()) {
    const std::string name(info.name);
    if (have.count(name)) {
      EXPECT_NE(face().fdp.find(name), nullptr) << name << " is in the FDP";
    } else {
      EXPECT_TRUE(fps.at("absent").contains(name))
          << name << " is neither placed nor documented as absent";
    }
  }
  EXPECT_LE(fps.at("absent").size(), 2u);
  // The cage landmarks are the same vertices as the feature points.
  for (const calibrate::Landmark& l : face().landmarks.points)
    if (const faps::FdpItem* item = face().fdp.find(l.name)) {
      EXPECT_EQ(item->controlVertex, l.vertex) << l.name;
    }
}

TEST(DefaultFace, GenerationIsDeterministic) {
  const auto dir = th::test::freshTempDir("default_face_regenerated");
  const std::string cmd = std::string(TH_MAKE_DEFAULT_FACE_EXE) + " " + dir.string() + " " +
                          TH_DEFAULT_FACE_PROPOSAL + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  for (const char* f : {"generic_head.obj", "generic_head.fdp", "generic_head.landmarks.json",
                        "skin.png", "face.json", "proposal.landmarks.json"})
    EXPECT_EQ(th::readWholeFile(dir / f),
              th::readWholeFile(std::filesystem::path(TH_DEFAULT_FACE_DIR) / f))
        << f;
}

}  // namespace
