#include "camera_option.h"

#include <stdexcept>

#include "common/error.h"

namespace app {

engine::CameraPreset parseCameraOption(const std::string& spec, const std::string& option) {
  try {
    return engine::parseCameraPreset(spec.c_str());
  } catch (const std::invalid_argument& e) {  // the engine's own precondition, named here
    throw th::InputError(option, 0, e.what());
  }
}

}  // namespace app
