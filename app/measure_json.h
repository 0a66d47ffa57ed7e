#pragma once
// JSON form of a calibrate::HausdorffDistance, shared by `talkinghead measure` and the `fit`
// report: distances in model units and as % of a reference height (A's head height).
#include <nlohmann/json.hpp>
#include <string>

#include "calibrate/measure.h"

namespace app {

// height ≤ 0 leaves the percentages out.
nlohmann::json measureJson(const calibrate::HausdorffDistance& d, double height,
                           const std::string& heightSource);

}  // namespace app
