#pragma once
// JSON form of a calibrate::HausdorffDistance, shared by `talkinghead measure` and the `fit`
// report: distances in model units and as % of a reference height (A's head height).
#include <nlohmann/json.hpp>
#include <string>

#include "calibrate/measure.h"

namespace face {

// height ≤ 0 leaves the percentages out.
nlohmann::json measureJson(const calibrate::HausdorffDistance& d, double height,
                           const std::string& heightSource);

// The split of one direction by where its closest points lie (calibrate::oneSidedDistanceSplit).
nlohmann::json splitJson(const calibrate::ClosestPointSplit& split, double height);

}  // namespace face
