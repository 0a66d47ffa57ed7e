#pragma once
// `--camera front|three-quarter|profile|orbit`, the one parser of the render, play and edit
// commands; th::InputError naming the option.
#include <string>

#include "engine/camera.h"

namespace app {

engine::CameraPreset parseCameraOption(const std::string& spec,
                                       const std::string& option = "--camera");

}  // namespace app
