#include <gtest/gtest.h>

#include <limits>

#include "common/error.h"
#include "faps/fdp.h"
#include "test_support.h"

namespace {

const char* kXfaceStyle = R"(<?xml version="1.0"?>
<xfdp>
  <head>
    <file version="0.2" />
    <fapu ES0="69.9" IRISD0="16.5" ENS0="49.1" MNS0="30.3" MW0="53.5" />
    <translation x="0" y="-1" z="-659" />
    <rotation axis_angle="0.4" axis_x="-1" axis_y="0" axis_z="0" />
  </head>
  <source>
    <entity alias="Rest" category="Expression">
      <mesh file="face.obj" format="obj" />
      <bind submesh="eyeL" item="LeftEye" pivotX="1.5" pivotY="2" pivotZ="-3" />
    </entity>
  </source>
  <fdp affects="face.obj" index="2" name="2.1">
    <indices>3 1 2 2 0</indices>
    <influence fap="2" type="RaisedCosInfluenceSph" weight="0.3" />
    <influence fap="3" type="RaisedCosInfluenceWaveY" weight="-0.1" />
  </fdp>
  <fdp affects="face.obj" index="1" name="3.5">
    <indices>1</indices>
  </fdp>
</xfdp>
)";

std::string errorOf(const std::string& text, int vertexCount = 10) {
  try {
    faps::parseFdp(text, "bad.fdp", vertexCount);
  } catch (const th::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return {};
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

TEST(Fdp, ReadsXfaceStyleWithSource) {
  faps::Fdp f = faps::parseFdp(kXfaceStyle, "x.fdp", 4);
  ASSERT_TRUE(f.headerFapu);
  EXPECT_DOUBLE_EQ(f.headerFapu->MNS0, 30.3);
  ASSERT_TRUE(f.hasSource);
  ASSERT_EQ(f.source.size(), 1u);
  ASSERT_TRUE(f.source[0].binds[0].pivot);
  EXPECT_EQ((*f.source[0].binds[0].pivot)[2], -3);
  ASSERT_EQ(f.items.size(), 2u);
  EXPECT_EQ(f.items[0].indices, (std::vector<int>{0, 1, 2, 3}));  // sorted, unique
  EXPECT_EQ(f.items[0].influences[0].fap, 3);  // 0-based attribute → FAP number
  EXPECT_EQ(f.items[0].influences[1].type, faps::InfluenceType::WaveY);
  EXPECT_DOUBLE_EQ(f.items[0].influences[1].weight, -0.1);
}

TEST(Fdp, RoundTripIsExact) {
  faps::Fdp a = faps::parseFdp(kXfaceStyle, "x.fdp");
  const std::string once = faps::formatFdp(a);
  faps::Fdp b = faps::parseFdp(once, "y.fdp");
  EXPECT_EQ(a, b);
  EXPECT_EQ(faps::formatFdp(b), once);
}

TEST(Fdp, MalformedInputNamesElement) {
  EXPECT_NE(errorOf("<xfdp><head>").find("malformed XML"), std::string::npos);
  EXPECT_NE(errorOf("<foo/>").find("<xfdp>"), std::string::npos);
  EXPECT_NE(errorOf(replaced(kXfaceStyle, "version=\"0.2\"", "version=\"0.3\"")).find("0.3"),
            std::string::npos);
  EXPECT_NE(errorOf(kXfaceStyle, 3).find("fdp[name=2.1]/indices"), std::string::npos);
  EXPECT_NE(errorOf(kXfaceStyle, 2).find("fdp[name=2.1]@index"), std::string::npos);
  EXPECT_NE(errorOf(replaced(kXfaceStyle, "fap=\"2\"", "fap=\"68\"")).find("outside 0..67"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(kXfaceStyle, "RaisedCosInfluenceSph", "Cubic"))
                .find("unknown influence type"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(kXfaceStyle, "weight=\"0.3\"", "weight=\"inf\"")).find("finite"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(kXfaceStyle, "<indices>3 1 2 2 0</indices>", "<indices></indices>"))
                .find("empty zone"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(kXfaceStyle, "<indices>3 1", "<indices>3 x")).find("bad vertex index"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(kXfaceStyle, "name=\"3.5\"", "name=\"2.1\"")).find("duplicate"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(kXfaceStyle, "name=\"3.5\"", "name=\"13.5\"")).find("not an MPEG-4"),
            std::string::npos);
  // Line numbers are reported for element errors.
  EXPECT_NE(errorOf(replaced(kXfaceStyle, "RaisedCosInfluenceSph", "Cubic")).find("bad.fdp:17"),
            std::string::npos);
}

TEST(Fdp, ReadsTheStandardizeMeVariant) {
  TH_REQUIRE_SHARED(path, "standardizeme/generic_model.fdp");
  faps::Fdp f = faps::readFdp(path, 5570);
  EXPECT_FALSE(f.hasSource);
  EXPECT_EQ(f.items.size(), 33u);
  const faps::FdpItem* chin = f.find("2.1");
  ASSERT_NE(chin, nullptr);
  EXPECT_EQ(chin->controlVertex, 1617);
  EXPECT_EQ(chin->influences.at(0).fap, 3);
  EXPECT_EQ(f.find("8.2")->influences.size(), 0u);
  faps::Fdp again = faps::parseFdp(faps::formatFdp(f), "again.fdp", 5570);
  EXPECT_EQ(f, again);
  EXPECT_THROW(faps::readFdp(path, 1000), th::InputError);
}

// talkinghead's extension: a zone may carry one weight per index (zone_builder.h).
const char* kWeighted = R"(<?xml version="1.0"?>
<xfdp>
  <head>
    <file version="0.2" />
  </head>
  <fdp affects="face.obj" index="1" name="2.1">
    <indices>3 1 2 0</indices>
    <weights>0.25 1 0.5 0</weights>
    <influence fap="2" type="RaisedCosInfluenceSph" weight="0.5" />
  </fdp>
</xfdp>
)";

TEST(Fdp, PerVertexWeightsFollowTheirIndicesAndRoundTrip) {
  const faps::Fdp f = faps::parseFdp(kWeighted, "w.fdp", 4);
  ASSERT_EQ(f.items.size(), 1u);
  EXPECT_EQ(f.items[0].indices, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(f.items[0].weights, (std::vector<double>{0, 1, 0.5, 0.25}));  // sorted with them
  const std::string once = faps::formatFdp(f);
  EXPECT_NE(once.find("<weights>0 1 0.5 0.25 </weights>"), std::string::npos) << once;
  const faps::Fdp again = faps::parseFdp(once, "again.fdp", 4);
  EXPECT_EQ(f, again);
  EXPECT_EQ(faps::formatFdp(again), once);
  // Files without the element read as before: no weights.
  EXPECT_TRUE(faps::parseFdp(kXfaceStyle, "x.fdp").items[0].weights.empty());
  EXPECT_EQ(faps::formatFdp(faps::parseFdp(kXfaceStyle, "x.fdp")).find("<weights>"),
            std::string::npos);
}

TEST(Fdp, BadPerVertexWeightsAreNamed) {
  auto err = [](const std::string& text) { return errorOf(text, 4); };
  EXPECT_NE(
      err(replaced(kWeighted, "0.25 1 0.5 0<", "0.25 1 0.5<")).find("3 weights for 4 zone indices"),
      std::string::npos);
  EXPECT_NE(
      err(replaced(kWeighted, "0.25 1 0.5 0<", "0.25 1 1.5 0<")).find("fdp[name=2.1]/weights"),
      std::string::npos);
  EXPECT_NE(err(replaced(kWeighted, "0.25 1 0.5 0<", "0.25 1 nan 0<")).find("bad weight 'nan'"),
            std::string::npos);
  EXPECT_NE(err(replaced(kWeighted, "<indices>3 1 2 0", "<indices>3 1 2 2")).find("given twice"),
            std::string::npos);
  EXPECT_NE(err(replaced(kWeighted, "0.25 1 0.5 0<", "0.25 0 0.5 0<"))
                .find("control vertex 1 needs a weight"),
            std::string::npos);
  EXPECT_NE(err(replaced(kWeighted, "0.25 1 0.5 0<", "0.25 1 -1 0<")).find("bad.fdp:8"),
            std::string::npos);
}

TEST(Fdp, RangesOfMotionRoundTripAndBadOnesAreNamed) {
  const std::string text = replaced(kWeighted, "</xfdp>",
                                    "  <range fap=\"36\" max=\"100\" />\n  <range fap=\"13\" "
                                    "min=\"-407\" max=\"407\" />\n</xfdp>");
  const faps::Fdp f = faps::parseFdp(text, "r.fdp", 4);
  ASSERT_EQ(f.ranges.size(), 2u);
  EXPECT_EQ(f.ranges[0].fap, 37);  // 0-based attribute → FAP number
  EXPECT_EQ(f.ranges[0].min, -std::numeric_limits<double>::infinity());  // absent bound: none
  EXPECT_EQ(f.ranges[0].max, 100);
  EXPECT_EQ(f.ranges[1].min, -407);
  const faps::Fdp again = faps::parseFdp(faps::formatFdp(f), "again.fdp", 4);
  EXPECT_EQ(f, again);
  EXPECT_TRUE(faps::parseFdp(kXfaceStyle, "x.fdp").ranges.empty());
  auto err = [](const std::string& t) { return errorOf(t, 4); };
  EXPECT_NE(err(replaced(text, "max=\"100\"", "min=\"10\"")).find("must contain 0"),
            std::string::npos);
  EXPECT_NE(err(replaced(text, "fap=\"13\"", "fap=\"36\"")).find("a second range"),
            std::string::npos);
  EXPECT_NE(err(replaced(text, "fap=\"13\"", "fap=\"68\"")).find("outside 0..67"),
            std::string::npos);
  EXPECT_NE(err(replaced(text, "max=\"100\"", "max=\"x\"")).find("range[fap=36]"),
            std::string::npos);
}

// Issue 22, defect 12: the influence weight attribute was unchecked (1e300 or -5 accepted;
// with --gain xface vertices went to 1e299). Xface's FDPs use -0.1..0.9: |w| ≤ 1 is accepted.
TEST(Fdp, InfluenceWeightsOutsideMinusOneToOneAreNamed) {
  for (const char* w : {"1e300", "-5", "1.5"}) {
    std::string text = kXfaceStyle;
    text.replace(text.find("weight=\"0.3\""), 12, std::string("weight=\"") + w + "\"");
    const std::string e = errorOf(text);
    EXPECT_NE(e.find("bad.fdp:17: fdp[name=2.1]/influence@weight: influence weight " +
                     std::string(w) + " outside -1..1"),
              std::string::npos)
        << e;
  }
  std::string edge = kXfaceStyle;
  edge.replace(edge.find("weight=\"0.3\""), 12, "weight=\"-1\"");
  EXPECT_DOUBLE_EQ(faps::parseFdp(edge, "e.fdp", 4).items[0].influences[0].weight, -1.0);
}

// Defect 20: a control vertex past the mesh's end said "needs a weight > 0"; it says what it is.
TEST(Fdp, AControlVertexPastTheMeshIsOutOfRangeNotAWeightProblem) {
  const std::string text = R"(<?xml version="1.0"?>
<xfdp>
  <head><file version="0.2" /></head>
  <fdp affects="face.obj" index="999999" name="2.1">
    <indices>0 1</indices>
    <weights>1 0.5</weights>
    <influence fap="2" type="RaisedCosInfluenceSph" weight="0.3" />
  </fdp>
</xfdp>
)";
  const std::string e = errorOf(text, 4);
  EXPECT_NE(e.find("bad.fdp:4: fdp[name=2.1]@index: control vertex 999999 out of range for a mesh "
                   "of 4 vertices"),
            std::string::npos)
      << e;
}

}  // namespace
