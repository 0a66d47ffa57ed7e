// Viseme and expression tables (FAPU counts at full intensity). Authored for talkinghead from
// the standard's descriptions (reference mpeg4-fa.md §2.1, §2.2): mouth shapes for the 14
// visemes and the six primary expressions.
#include "faps/high_level.h"

#include <initializer_list>
#include <utility>

namespace faps {
namespace {

using Row = std::array<double, kFapCount>;

Row row(std::initializer_list<std::pair<int, double>> entries) {
  Row r{};
  for (auto [fap, value] : entries) r[static_cast<size_t>(fap - 1)] = value;
  return r;
}

// Symmetric helpers: inner and outer corner stretch / raise on both sides.
#define STRETCH(v)           \
  {6, v}, {7, v}, {53, v}, { \
    54, v                    \
  }
#define RAISE_CORNERS(v)       \
  {12, v}, {13, v}, {59, v}, { \
    60, v                      \
  }
#define PUSH_LIPS(v) \
  {16, v}, {         \
    17, v            \
  }
#define BROWS_INNER(v) \
  {31, v}, {           \
    32, v              \
  }
#define BROWS_MID(v) \
  {33, v}, {         \
    34, v            \
  }
#define BROWS_OUTER(v) \
  {35, v}, {           \
    36, v              \
  }
#define UPPER_LIDS(v) \
  {19, v}, {          \
    20, v             \
  }
#define LOWER_LIDS(v) \
  {21, v}, {          \
    22, v             \
  }

const std::array<Row, kVisemeCount> kVisemes = {
    row({}),                                                     // 0 none
    row({{4, 60}, {5, 80}, {51, 60}, {52, 80}}),                 // 1 p, b, m: lips pressed
    row({{3, 120}, {5, 260}, {52, 200}, {16, -120}, {4, -60}}),  // 2 f, v: lip to teeth
    // 3 th: tongue between the teeth (a thrust of 150 MW: the default face's tongue folds past
    // ~200)
    row({{3, 180}, {45, 150}, {5, -40}}), row({{3, 170}, {44, 300}, STRETCH(40)}),  // 4 t, d
    row({{3, 260}, {46, 300}}),                                                     // 5 k, g
    row({{3, 150}, PUSH_LIPS(260), STRETCH(-160), {4, -100}, {5, -100}}),           // 6 tS, dZ, S
    row({{3, 90}, STRETCH(120)}),                                                   // 7 s, z
    row({{3, 160}, {44, 260}}),                                                     // 8 n, l
    row({{3, 160}, PUSH_LIPS(160), STRETCH(-110)}),                                 // 9 r
    row({{3, 720}, {4, -100}, {5, -150}, STRETCH(60)}),                             // 10 A: (car)
    row({{3, 360}, STRETCH(200), RAISE_CORNERS(60)}),                               // 11 e (bed)
    row({{3, 210}, STRETCH(300), RAISE_CORNERS(80)}),                               // 12 I (tip)
    row({{3, 520}, STRETCH(-260), PUSH_LIPS(200)}),                                 // 13 Q (top)
    row({{3, 260}, STRETCH(-360), PUSH_LIPS(360)}),                                 // 14 U (book)
};

const std::array<Row, kExpressionCount> kExpressions = {
    row({}),
    // 1 joy: corners back and up, mouth slightly open, cheeks lifted, lower lids up
    row({{3, 150}, STRETCH(250), RAISE_CORNERS(300), {41, 300}, {42, 300}, LOWER_LIDS(150)}),
    // 2 sadness: inner brows up, outer down, lids lowered, corners down
    row({BROWS_INNER(220), BROWS_OUTER(-100), UPPER_LIDS(250), RAISE_CORNERS(-200)}),
    // 3 anger: inner brows down and together, eyes wide, lips pressed
    row({BROWS_INNER(-300),
         BROWS_MID(-100),
         {37, 200},
         {38, 200},
         UPPER_LIDS(-150),
         {4, 100},
         {5, 100},
         {51, 100},
         {52, 100},
         STRETCH(-100)}),
    // 4 fear: brows raised and together, eyes wide, mouth stretched open
    row({BROWS_INNER(350),
         BROWS_MID(250),
         BROWS_OUTER(150),
         {37, 150},
         {38, 150},
         UPPER_LIDS(-250),
         {3, 200},
         STRETCH(150)}),
    // 5 disgust: upper lip raised, nose wrinkled, brows lowered, corners down
    row({{4, -250},
         {51, -250},
         {8, -200},
         {9, -200},
         {55, -200},
         {56, -200},
         {63, 150},
         {61, 100},
         {62, 100},
         BROWS_INNER(-100),
         RAISE_CORNERS(-100)}),
    // 6 surprise: brows up, lids wide, jaw dropped
    row({BROWS_INNER(400),
         BROWS_MID(400),
         BROWS_OUTER(400),
         UPPER_LIDS(-300),
         {3, 700},
         STRETCH(-100)}),
};

#undef STRETCH
#undef RAISE_CORNERS
#undef PUSH_LIPS
#undef BROWS_INNER
#undef BROWS_MID
#undef BROWS_OUTER
#undef UPPER_LIDS
#undef LOWER_LIDS

const char* kVisemeNames[kVisemeCount] = {"none", "p,b,m",   "f,v", "T,D", "t,d",
                                          "k,g",  "tS,dZ,S", "s,z", "n,l", "r",
                                          "A:",   "e",       "I",   "Q",   "U"};
const char* kExpressionNames[kExpressionCount] = {"neutral", "joy",     "sadness", "anger",
                                                  "fear",    "disgust", "surprise"};

int clampIndex(int v, int count) {
  return v < 0 ? 0 : (v >= count ? 0 : v);
}

}  // namespace

const Row& visemeTable(int v) {
  return kVisemes[static_cast<size_t>(clampIndex(v, kVisemeCount))];
}
const Row& expressionTable(int e) {
  return kExpressions[static_cast<size_t>(clampIndex(e, kExpressionCount))];
}
const char* visemeName(int v) {
  return kVisemeNames[clampIndex(v, kVisemeCount)];
}
const char* expressionName(int e) {
  return kExpressionNames[clampIndex(e, kExpressionCount)];
}

Row lowLevelValues(const ResolvedFrame& frame) {
  Row out = frame.values;
  out[0] = out[1] = 0.0;
  if (frame.hasViseme && frame.viseme.define == 0) {
    const double a = frame.viseme.blend / 63.0;
    const Row& v1 = visemeTable(frame.viseme.select1);
    const Row& v2 = visemeTable(frame.viseme.select2);
    for (int k = 2; k < kFapCount; ++k) out[k] += a * v1[k] + (1.0 - a) * v2[k];
  }
  if (frame.hasExpression && frame.expression.define == 0) {
    const Row& e1 = expressionTable(frame.expression.select1);
    const Row& e2 = expressionTable(frame.expression.select2);
    const double i1 = frame.expression.intensity1 / 63.0, i2 = frame.expression.intensity2 / 63.0;
    for (int k = 2; k < kFapCount; ++k) out[k] += i1 * e1[k] + i2 * e2[k];
  }
  return out;
}

}  // namespace faps
