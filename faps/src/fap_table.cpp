// FAP and feature-point tables, ISO/IEC 14496-2 Annex C, written from
// ../shared/reference/mpeg4-fa.md §1–§2 (which reconstructs the standard's tables).
#include "faps/fap_table.h"

#include <stdexcept>
#include <string>

namespace faps {
namespace {

using U = FapUnit;
using K = FapKind;
const Eigen::Vector3d kNone(0, 0, 0), kUp(0, 1, 0), kDown(0, -1, 0), kLeft(1, 0, 0),
    kRight(-1, 0, 0), kForward(0, 0, 1);

const std::array<FapInfo, kFapCount> kFaps = {{
    {1, "viseme", U::None, false, "", 1, "", K::HighLevel, kNone},
    {2, "expression", U::None, false, "", 1, "", K::HighLevel, kNone},
    {3, "open_jaw", U::MNS, false, "down", 2, "2.1", K::Translation, kDown},
    {4, "lower_t_midlip", U::MNS, true, "down", 2, "2.2", K::Translation, kDown},
    {5, "raise_b_midlip", U::MNS, true, "up", 2, "2.3", K::Translation, kUp},
    {6, "stretch_l_cornerlip", U::MW, true, "left", 2, "2.4", K::Translation, kLeft},
    {7, "stretch_r_cornerlip", U::MW, true, "right", 2, "2.5", K::Translation, kRight},
    {8, "lower_t_lip_lm", U::MNS, true, "down", 2, "2.6", K::Translation, kDown},
    {9, "lower_t_lip_rm", U::MNS, true, "down", 2, "2.7", K::Translation, kDown},
    {10, "raise_b_lip_lm", U::MNS, true, "up", 2, "2.8", K::Translation, kUp},
    {11, "raise_b_lip_rm", U::MNS, true, "up", 2, "2.9", K::Translation, kUp},
    {12, "raise_l_cornerlip", U::MNS, true, "up", 2, "2.4", K::Translation, kUp},
    {13, "raise_r_cornerlip", U::MNS, true, "up", 2, "2.5", K::Translation, kUp},
    {14, "thrust_jaw", U::MNS, false, "forward", 2, "2.1", K::Translation, kForward},
    {15, "shift_jaw", U::MW, true, "right", 2, "2.1", K::Translation, kRight},
    {16, "push_b_lip", U::MNS, true, "forward", 2, "2.3", K::Translation, kForward},
    {17, "push_t_lip", U::MNS, true, "forward", 2, "2.2", K::Translation, kForward},
    {18, "depress_chin", U::MNS, true, "up", 2, "2.10", K::Translation, kUp},
    {19, "close_t_l_eyelid", U::IRISD, true, "down", 3, "3.1", K::Translation, kDown},
    {20, "close_t_r_eyelid", U::IRISD, true, "down", 3, "3.2", K::Translation, kDown},
    {21, "close_b_l_eyelid", U::IRISD, true, "up", 3, "3.3", K::Translation, kUp},
    {22, "close_b_r_eyelid", U::IRISD, true, "up", 3, "3.4", K::Translation, kUp},
    {23, "yaw_l_eyeball", U::AU, true, "left", 3, "3.5", K::EyeRotation, kNone},
    {24, "yaw_r_eyeball", U::AU, true, "left", 3, "3.6", K::EyeRotation, kNone},
    {25, "pitch_l_eyeball", U::AU, true, "down", 3, "3.5", K::EyeRotation, kNone},
    {26, "pitch_r_eyeball", U::AU, true, "down", 3, "3.6", K::EyeRotation, kNone},
    {27, "thrust_l_eyeball", U::ES, true, "forward", 3, "3.5", K::Translation, kForward},
    {28, "thrust_r_eyeball", U::ES, true, "forward", 3, "3.6", K::Translation, kForward},
    {29, "dilate_l_pupil", U::IRISD, true, "growing", 3, "3.5", K::Radial, kNone},
    {30, "dilate_r_pupil", U::IRISD, true, "growing", 3, "3.6", K::Radial, kNone},
    {31, "raise_l_i_eyebrow", U::ENS, true, "up", 4, "4.1", K::Translation, kUp},
    {32, "raise_r_i_eyebrow", U::ENS, true, "up", 4, "4.2", K::Translation, kUp},
    {33, "raise_l_m_eyebrow", U::ENS, true, "up", 4, "4.3", K::Translation, kUp},
    {34, "raise_r_m_eyebrow", U::ENS, true, "up", 4, "4.4", K::Translation, kUp},
    {35, "raise_l_o_eyebrow", U::ENS, true, "up", 4, "4.5", K::Translation, kUp},
    {36, "raise_r_o_eyebrow", U::ENS, true, "up", 4, "4.6", K::Translation, kUp},
    {37, "squeeze_l_eyebrow", U::ES, true, "right", 4, "4.1", K::Translation, kRight},
    {38, "squeeze_r_eyebrow", U::ES, true, "left", 4, "4.2", K::Translation, kLeft},
    {39, "puff_l_cheek", U::ES, true, "left", 5, "5.1", K::Translation, kLeft},
    {40, "puff_r_cheek", U::ES, true, "right", 5, "5.2", K::Translation, kRight},
    {41, "lift_l_cheek", U::ENS, false, "up", 5, "5.3", K::Translation, kUp},
    {42, "lift_r_cheek", U::ENS, false, "up", 5, "5.4", K::Translation, kUp},
    {43, "shift_tongue_tip", U::MW, true, "right", 6, "6.1", K::Translation, kRight},
    {44, "raise_tongue_tip", U::MNS, true, "up", 6, "6.1", K::Translation, kUp},
    {45, "thrust_tongue_tip", U::MW, true, "forward", 6, "6.1", K::Translation, kForward},
    {46, "raise_tongue", U::MNS, true, "up", 6, "6.2", K::Translation, kUp},
    {47, "tongue_roll", U::AU, false, "concave upward", 6, "6.3 6.4", K::TongueRoll, kNone},
    {48, "head_pitch", U::AU, true, "down", 7, "7.1", K::HeadRotation, kNone},
    {49, "head_yaw", U::AU, true, "left", 7, "7.1", K::HeadRotation, kNone},
    {50, "head_roll", U::AU, true, "right", 7, "7.1", K::HeadRotation, kNone},
    {51, "lower_t_midlip_o", U::MNS, true, "down", 8, "8.1", K::Translation, kDown},
    {52, "raise_b_midlip_o", U::MNS, true, "up", 8, "8.2", K::Translation, kUp},
    {53, "stretch_l_cornerlip_o", U::MW, true, "left", 8, "8.3", K::Translation, kLeft},
    {54, "stretch_r_cornerlip_o", U::MW, true, "right", 8, "8.4", K::Translation, kRight},
    {55, "lower_t_lip_lm_o", U::MNS, true, "down", 8, "8.5", K::Translation, kDown},
    {56, "lower_t_lip_rm_o", U::MNS, true, "down", 8, "8.6", K::Translation, kDown},
    {57, "raise_b_lip_lm_o", U::MNS, true, "up", 8, "8.7", K::Translation, kUp},
    {58, "raise_b_lip_rm_o", U::MNS, true, "up", 8, "8.8", K::Translation, kUp},
    {59, "raise_l_cornerlip_o", U::MNS, true, "up", 8, "8.3", K::Translation, kUp},
    {60, "raise_r_cornerlip_o", U::MNS, true, "up", 8, "8.4", K::Translation, kUp},
    {61, "stretch_l_nose", U::ENS, true, "left", 9, "9.1", K::Translation, kLeft},
    {62, "stretch_r_nose", U::ENS, true, "right", 9, "9.2", K::Translation, kRight},
    {63, "raise_nose", U::ENS, true, "up", 9, "9.3", K::Translation, kUp},
    {64, "bend_nose", U::ENS, true, "right", 9, "9.3", K::Translation, kRight},
    {65, "raise_l_ear", U::ENS, true, "up", 10, "10.1", K::Translation, kUp},
    {66, "raise_r_ear", U::ENS, true, "up", 10, "10.2", K::Translation, kUp},
    {67, "pull_l_ear", U::ENS, true, "left", 10, "10.3", K::Translation, kLeft},
    {68, "pull_r_ear", U::ENS, true, "right", 10, "10.4", K::Translation, kRight},
}};

// Descriptions paraphrased; `animated` marks the points some FAP moves (★ in the reference).
const std::array<FeaturePointInfo, kFeaturePointCount> kPoints = {{
    {"2.1", 2, "bottom of the chin", true},
    {"2.2", 2, "inner upper-lip contour, middle", true},
    {"2.3", 2, "inner lower-lip contour, middle", true},
    {"2.4", 2, "inner lip contour, left corner", true},
    {"2.5", 2, "inner lip contour, right corner", true},
    {"2.6", 2, "inner upper lip, between 2.2 and 2.4", true},
    {"2.7", 2, "inner upper lip, between 2.2 and 2.5", true},
    {"2.8", 2, "inner lower lip, between 2.3 and 2.4", true},
    {"2.9", 2, "inner lower lip, between 2.3 and 2.5", true},
    {"2.10", 2, "chin boss", true},
    {"2.11", 2, "chin, left corner", false},
    {"2.12", 2, "chin, right corner", false},
    {"2.13", 2, "jaw bone, left corner", false},
    {"2.14", 2, "jaw bone, right corner", false},
    {"3.1", 3, "upper inner left eyelid, centre", true},
    {"3.2", 3, "upper inner right eyelid, centre", true},
    {"3.3", 3, "lower inner left eyelid, centre", true},
    {"3.4", 3, "lower inner right eyelid, centre", true},
    {"3.5", 3, "left pupil, centre", true},
    {"3.6", 3, "right pupil, centre", true},
    {"3.7", 3, "left eye, outer (left) corner", false},
    {"3.8", 3, "right eye, inner (left) corner", false},
    {"3.9", 3, "lower outer left eyelid, centre", false},
    {"3.10", 3, "lower outer right eyelid, centre", false},
    {"3.11", 3, "left eye, inner (right) corner", false},
    {"3.12", 3, "right eye, outer (right) corner", false},
    {"3.13", 3, "upper outer left eyelid, centre", false},
    {"3.14", 3, "upper outer right eyelid, centre", false},
    {"4.1", 4, "left eyebrow, inner corner", true},
    {"4.2", 4, "right eyebrow, inner corner", true},
    {"4.3", 4, "left eyebrow, highest point", true},
    {"4.4", 4, "right eyebrow, highest point", true},
    {"4.5", 4, "left eyebrow, outer corner", true},
    {"4.6", 4, "right eyebrow, outer corner", true},
    {"5.1", 5, "left cheek, centre", true},
    {"5.2", 5, "right cheek, centre", true},
    {"5.3", 5, "left cheek bone", true},
    {"5.4", 5, "right cheek bone", true},
    {"6.1", 6, "tongue tip", true},
    {"6.2", 6, "tongue body, centre", true},
    {"6.3", 6, "tongue, left border", true},
    {"6.4", 6, "tongue, right border", true},
    {"7.1", 7, "top of the spine (head rotation centre)", true},
    {"8.1", 8, "outer upper-lip contour, middle", true},
    {"8.2", 8, "outer lower-lip contour, middle", true},
    {"8.3", 8, "outer lip contour, left corner", true},
    {"8.4", 8, "outer lip contour, right corner", true},
    {"8.5", 8, "outer upper lip, between 8.3 and 8.1", true},
    {"8.6", 8, "outer upper lip, between 8.4 and 8.1", true},
    {"8.7", 8, "outer lower lip, between 8.3 and 8.2", true},
    {"8.8", 8, "outer lower lip, between 8.4 and 8.2", true},
    {"8.9", 8, "Cupid's bow, right high point", false},
    {"8.10", 8, "Cupid's bow, left high point", false},
    {"9.1", 9, "left nostril border", true},
    {"9.2", 9, "right nostril border", true},
    {"9.3", 9, "nose tip", true},
    {"9.4", 9, "nose, bottom right edge", false},
    {"9.5", 9, "nose, bottom left edge", false},
    {"9.6", 9, "nose bone, right upper edge", false},
    {"9.7", 9, "nose bone, left upper edge", false},
    {"9.8", 9, "upper teeth, top", false},
    {"9.9", 9, "lower teeth, bottom", false},
    {"9.10", 9, "upper teeth, bottom", false},
    {"9.11", 9, "lower teeth, top", false},
    {"9.12", 9, "nose bone, middle lower edge", false},
    {"9.13", 9, "nose bone, left lower edge", false},
    {"9.14", 9, "nose bone, right lower edge", false},
    {"9.15", 9, "nose, bottom middle edge", false},
    {"10.1", 10, "left ear, top", true},
    {"10.2", 10, "right ear, top", true},
    {"10.3", 10, "left ear, back", true},
    {"10.4", 10, "right ear, back", true},
    {"10.5", 10, "left ear lobe, bottom", false},
    {"10.6", 10, "right ear lobe, bottom", false},
    {"10.7", 10, "left lobe meets the face, lower point", false},
    {"10.8", 10, "right lobe meets the face, lower point", false},
    {"10.9", 10, "left ear meets the face, upper point", false},
    {"10.10", 10, "right ear meets the face, upper point", false},
    {"11.1", 11, "hairline, middle", false},
    {"11.2", 11, "hairline, right end", false},
    {"11.3", 11, "hairline, left end", false},
    {"11.4", 11, "top of the skull", false},
    {"11.5", 11, "hair thickness above 11.4", false},
    {"11.6", 11, "back of the skull", false},
}};

}  // namespace

std::string_view unitName(FapUnit unit) {
  switch (unit) {
    case FapUnit::None:
      return "-";
    case FapUnit::IRISD:
      return "IRISD";
    case FapUnit::ES:
      return "ES";
    case FapUnit::ENS:
      return "ENS";
    case FapUnit::MNS:
      return "MNS";
    case FapUnit::MW:
      return "MW";
    case FapUnit::AU:
      return "AU";
  }
  return "?";
}

std::span<const FapInfo> fapTable() {
  return kFaps;
}

const FapInfo& fapInfo(int number) {
  if (number < 1 || number > kFapCount)
    throw std::out_of_range("FAP number " + std::to_string(number) + " outside 1..68");
  return kFaps[static_cast<size_t>(number - 1)];
}

int fapNumberByName(std::string_view name) {
  for (const FapInfo& f : kFaps)
    if (f.name == name) return f.number;
  return 0;
}

std::span<const FeaturePointInfo> featurePointTable() {
  return kPoints;
}

const FeaturePointInfo* findFeaturePoint(std::string_view name) {
  for (const FeaturePointInfo& p : kPoints)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace faps
