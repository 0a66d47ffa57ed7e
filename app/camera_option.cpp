#include "camera_option.h"

namespace app {

engine::CameraPreset parseCameraOption(const std::string& spec, const std::string& option) {
  return engine::parseCameraPreset(spec.c_str(), option);
}

}  // namespace app
