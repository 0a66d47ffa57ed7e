#pragma once
// The MPEG-4 facial animation parameters (ISO/IEC 14496-2 Annex C, FAP table) and the 84
// feature points (FDP feature point set) as data. FAPs are numbered 1..68 as in the standard.
//
// Axes (reference mpeg4-fa.md §0): right-handed, +y up, +z out of the face, +x the face's own
// left. `direction` is the unit vector of the standard's positive motion for translational FAPs;
// it is zero for FAP 1/2 and for the rotations.
#include <Eigen/Core>
#include <array>
#include <span>
#include <string_view>

namespace faps {

constexpr int kFapCount = 68;

enum class FapUnit { None, IRISD, ES, ENS, MNS, MW, AU };
std::string_view unitName(FapUnit unit);

enum class FapKind {
  HighLevel,     // FAP 1 (viseme), 2 (expression)
  Translation,   // displaces its zone along `direction`
  Radial,        // pupil dilation: grows the pupil within its plane
  EyeRotation,   // FAPs 23–26: rigid rotation of an eyeball about its centre
  HeadRotation,  // FAPs 48–50: rotation about FP 7.1
  TongueRoll,    // FAP 47: curls the tongue sides up (linearised rotation)
};

struct FapInfo {
  int number;             // 1..68
  std::string_view name;  // e.g. "open_jaw"
  FapUnit unit;
  bool bidirectional;               // false: only positive values are meaningful
  std::string_view positiveMotion;  // the standard's words: "down", "left", ...
  int group;                        // FAP group 1..10
  std::string_view featurePoint;    // FP moved, e.g. "2.1"; "6.3 6.4" for tongue roll; "" for 1/2
  FapKind kind;
  Eigen::Vector3d direction;  // unit positive direction (translations only)
};

// All 68 FAPs in order; fapTable()[n - 1] is FAP n.
std::span<const FapInfo> fapTable();
// Throws std::out_of_range for n outside 1..68 (a programmer error: validate input first).
const FapInfo& fapInfo(int number);
// 0 if no FAP has that name.
int fapNumberByName(std::string_view name);

struct FeaturePointInfo {
  std::string_view name;  // "2.1" .. "11.6"
  int group;              // 2..11
  std::string_view description;
  bool animated;  // moved by some FAP
};

constexpr int kFeaturePointCount = 84;
std::span<const FeaturePointInfo> featurePointTable();
// nullptr when the name is not one of the 84 standard points.
const FeaturePointInfo* findFeaturePoint(std::string_view name);

}  // namespace faps
