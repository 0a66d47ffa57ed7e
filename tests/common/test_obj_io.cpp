#include <gtest/gtest.h>

#include "common/error.h"
#include "common/obj_io.h"
#include "test_support.h"

namespace {

using th::InputError;

std::string expectError(const std::string& text) {
  try {
    th::parseObj(text, "bad.obj");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

TEST(ObjIo, ParsesVerticesUvsAndFaceForms) {
  const std::string text =
      "# comment\nmtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\nvt 0 0\nvt 1 0\nvt 1 1\nvt "
      "0 1\n"
      "vn 0 0 1\nusemtl skin\ng group\nf 1/1/1 2/2/1 3/3/1 4/4/1\n";
  th::ObjReadStats stats;
  th::Mesh m = th::parseObj(text, "quad.obj", &stats);
  EXPECT_EQ(m.vertexCount(), 4);
  EXPECT_EQ(m.faceCount(), 2);  // quad fan-triangulated
  EXPECT_EQ(stats.polygonsTriangulated, 1);
  ASSERT_TRUE(m.hasUV());
  EXPECT_EQ(m.FUV(1, 2), 3);
  EXPECT_EQ(m.materialLibrary, "m.mtl");
  EXPECT_EQ(m.materialName, "skin");
  EXPECT_EQ(m.F(1, 0), 0);
  EXPECT_EQ(m.F(1, 1), 2);
  EXPECT_EQ(m.F(1, 2), 3);
}

TEST(ObjIo, NegativeIndicesAndDegenerateFaces) {
  th::ObjReadStats stats;
  th::Mesh m = th::parseObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nf 1 1 2\n", "n.obj", &stats);
  EXPECT_EQ(m.faceCount(), 1);
  EXPECT_EQ(stats.degenerateFacesDropped, 1);
  EXPECT_EQ(m.F(0, 2), 2);
}

TEST(ObjIo, RoundTripKeepsVertexOrderAndUvs) {
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0.25 0.5\nvt 1 0\nvt 0.125 1\nf 3/1 1/2 2/3\n";
  th::Mesh a = th::parseObj(text, "a.obj");
  th::Mesh b = th::parseObj(th::formatObj(a), "b.obj");
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.F, b.F);
  EXPECT_EQ(a.UV, b.UV);
  EXPECT_EQ(a.FUV, b.FUV);
}

TEST(ObjIo, BadInputNamesFileAndLine) {
  EXPECT_NE(expectError("v 0 0 0\nv 1 0 nan\n").find("bad.obj:2"), std::string::npos);
  EXPECT_NE(expectError("v 0 0 0\nv 1 0 inf\nv 0 0 1\nf 1 2 3\n").find("bad.obj:2"),
            std::string::npos);
  EXPECT_NE(expectError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").find("bad.obj:4"),
            std::string::npos);
  EXPECT_NE(expectError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n").find("bad.obj:4"), std::string::npos);
  EXPECT_NE(expectError("v 0 0\n").find("bad.obj:1"), std::string::npos);
  EXPECT_NE(expectError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n").find("1-based"), std::string::npos);
  EXPECT_NE(expectError("v 0 0 0\nv 1 0 0\nv 0 1 0\n").find("no faces"), std::string::npos);
  EXPECT_NE(expectError("").find("no vertices"), std::string::npos);
  EXPECT_NE(expectError("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/9 2/1 3/1\n").find("texture index"),
            std::string::npos);
}

TEST(Mesh, UnmatchedEdgesFindOpenFlippedAndNonManifoldEdges) {
  th::MatX3i tetra(4, 3);
  tetra << 0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2;
  EXPECT_EQ(th::countUnmatchedEdges(tetra), 0);
  th::MatX3i open = tetra.topRows(3);
  EXPECT_EQ(th::countUnmatchedEdges(open), 3);  // the removed face's three edges
  th::MatX3i flipped = tetra;
  flipped.row(3) << 0, 2, 3;
  EXPECT_EQ(th::countUnmatchedEdges(flipped), 3);  // its three edges now run twice one way
}

TEST(ObjIo, ReadsTheSharedHeads) {
  TH_REQUIRE_SHARED(path, "heads/makehuman_base.obj");
  th::Mesh m = th::readObj(path);
  EXPECT_EQ(m.vertexCount(), 4515);
  EXPECT_EQ(m.faceCount(), 8932);
  int components = 0;
  th::connectedComponents(m.vertexCount(), m.F, &components);
  EXPECT_EQ(components, 3);  // skin + two eyeballs, as the data README says
}

}  // namespace
