#pragma once
// Cameras that frame an axis-aligned box, deterministic (no state), Vulkan conventions:
// right-handed world, y up, clip z in [0,1], clip y down (the projection flips y).
#include <array>
#include <string>

namespace engine {

struct Camera {
  std::array<float, 16> viewProj{};    // column-major (GLSL mat4)
  std::array<float, 3> position{};     // world
  std::array<float, 3> right{}, up{};  // world, unit; forward = up × right
};

struct Box {
  std::array<float, 3> min{}, max{};
};

enum class CameraPreset { Front, ThreeQuarter, Profile, Orbit };

// Parses "front" | "three-quarter" | "profile" | "orbit"; anything else throws
// th::InputError(source, …), source naming where the name came from (e.g. the option).
CameraPreset parseCameraPreset(const char* name, const std::string& source);

// A perspective camera at `yawDeg` around the box's vertical axis (0: looking at the +z face,
// positive: camera moves towards +x) and `pitchDeg` above it, far enough that the whole box
// fits the view with a small margin. fovYDeg is the vertical field of view.
Camera orbitCamera(const Box& box, float yawDeg, float pitchDeg, float aspect,
                   float fovYDeg = 25.0f, float zoom = 1.0f);

// The preset's camera for frame `frame` of `frameCount` (Orbit turns once around over the
// whole stream, others ignore the frame).
Camera presetCamera(CameraPreset preset, const Box& box, float aspect, int frame, int frameCount);

}  // namespace engine
