// The default face's proposal table (face.json "proposal", content/README.md "Proposal points"):
// where automatic landmarks are carried from for the points the Standardize Me marks define only
// by the seed generic's proportions. The table must name exactly those points, lie on this
// face's skin near their own landmarks (a table learned for another mesh would not), round-trip
// through the manifest, and a missing or off-surface table is an error naming its file.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "calibrate/fit.h"
#include "calibrate/triangle_bvh.h"
#include "common/error.h"
#include "common/json_file.h"
#include "face/face.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
const fs::path kFace = TH_DEFAULT_FACE_DIR;

// A copy of the default face's manifest in `dir`, its paths pointing back at the real files.
void writeManifestCopy(const fs::path& dir, const std::optional<fs::path>& proposal) {
  face::FaceManifest m = face::readFaceManifest(kFace);
  m.proposal = proposal;
  face::writeFaceManifest(dir, m);
}

}  // namespace

TEST(DefaultFaceProposal, NamesTheConventionPointsAndLiesOnTheSkinNearThem) {
  const face::Face g = face::loadFace(kFace);
  ASSERT_TRUE(g.manifest.proposal.has_value());
  ASSERT_EQ(g.proposal.size(), g.landmarks.points.size());
  // The points every training head's file marks by the seed generic's fit alone (bench_landmarks
  // --learn derives the list from the files' "method" fields).
  const std::set<std::string> expected = {"2.11", "2.12", "5.1", "5.2",  "5.3",  "5.4", "9.1",
                                          "9.2",  "9.6",  "9.7", "11.1", "11.2", "11.3"};
  std::set<std::string> named;
  const double h = calibrate::headHeight(g.mesh.V, g.landmarks);
  const calibrate::TriangleBvh skin(g.mesh.V, g.mesh.F);
  for (size_t i = 0; i < g.proposal.size(); ++i) {
    if (!g.proposal[i]) continue;
    const std::string& name = g.landmarks.points[i].name;
    named.insert(name);
    EXPECT_LT(skin.closest(*g.proposal[i]).distance, 0.005 * h) << name;
    // Moved, but within a feature's reach of its own vertex (measured 1.5–9 % of the height).
    const double moved = (*g.proposal[i] - g.landmarks.points[i].position).norm();
    EXPECT_GT(moved, 0.002 * h) << name;
    EXPECT_LT(moved, 0.15 * h) << name;
  }
  EXPECT_EQ(named, expected);
  // The options carry the table as it is.
  const calibrate::ProposalOptions o = face::proposalOptions(g);
  ASSERT_EQ(o.carriedFrom.size(), g.proposal.size());
}

TEST(DefaultFaceProposal, TheManifestFieldRoundTripsAndBadTablesNameTheirFile) {
  const fs::path dir = th::test::freshTempDir("proposal_manifest");
  const fs::path table = kFace / "proposal.landmarks.json";
  writeManifestCopy(dir, table);
  EXPECT_EQ(fs::canonical(*face::readFaceManifest(dir).proposal), fs::canonical(table));
  writeManifestCopy(dir, std::nullopt);
  EXPECT_FALSE(face::readFaceManifest(dir).proposal.has_value());
  EXPECT_TRUE(face::loadFace(dir).proposal.empty());

  writeManifestCopy(dir, dir / "missing.json");
  try {
    face::readFaceManifest(dir);
    ADD_FAILURE() << "a missing proposal file was accepted";
  } catch (const th::InputError& e) {
    EXPECT_EQ(e.field(), "proposal") << e.what();
  }
  // A point far off this mesh (a table learned for another face): the table's file is named.
  nlohmann::json bad = th::readJsonFile(table);
  bad["landmarks"][0]["position"] = {100.0, 100.0, 100.0};
  const fs::path badTable = dir / "bad_proposal.json";
  th::writeJsonFile(badTable, bad);
  writeManifestCopy(dir, badTable);
  try {
    face::loadFace(dir);
    ADD_FAILURE() << "an off-surface proposal point was accepted";
  } catch (const th::InputError& e) {
    EXPECT_EQ(fs::path(e.file()).filename(), "bad_proposal.json") << e.what();
    EXPECT_NE(e.field().find("landmarks[0]"), std::string::npos) << e.field();
  }
}
