#include "face/measure_json.h"

namespace face {
namespace {
nlohmann::json oneSided(const calibrate::OneSidedDistance& d, double height) {
  nlohmann::json j = {
      {"samples", d.samples}, {"min", d.min}, {"max", d.max}, {"mean", d.mean}, {"rms", d.rms}};
  if (height > 0)
    j["percent_of_height"] = {{"min", 100 * d.min / height},
                              {"max", 100 * d.max / height},
                              {"mean", 100 * d.mean / height},
                              {"rms", 100 * d.rms / height}};
  return j;
}
}  // namespace

nlohmann::json measureJson(const calibrate::HausdorffDistance& d, double height,
                           const std::string& heightSource) {
  nlohmann::json j;
  j["a_to_b"] = oneSided(d.ab, height);
  j["b_to_a"] = oneSided(d.ba, height);
  j["hausdorff"] = d.hausdorff;
  if (height > 0) {
    j["height"] = height;
    j["height_source"] = heightSource;
    j["hausdorff_percent_of_height"] = 100 * d.hausdorff / height;
  }
  return j;
}

nlohmann::json splitJson(const calibrate::ClosestPointSplit& split, double height) {
  const double all = static_cast<double>(split.all.samples);
  const auto share = [&](const calibrate::OneSidedDistance& d) {
    return all > 0 ? static_cast<double>(d.samples) / all : 0.0;
  };
  return {{"beyond_border", oneSided(split.beyondBorder, height)},
          {"behind", oneSided(split.behind, height)},
          {"in_front", oneSided(split.inFront, height)},
          {"share_of_samples",
           {{"beyond_border", share(split.beyondBorder)}, {"behind", share(split.behind)}}},
          {"share_of_mean",
           {{"beyond_border", split.beyondBorderShareOfSum}, {"behind", split.behindShareOfSum}}}};
}

}  // namespace face
