#include "engine/camera.h"

#define GLM_FORCE_DEPTH_ZERO_TO_ONE
#define GLM_FORCE_RADIANS
#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <string>

#include "common/error.h"

namespace engine {

CameraPreset parseCameraPreset(const char* name, const std::string& source) {
  const std::string n = name;
  if (n == "front") return CameraPreset::Front;
  if (n == "three-quarter") return CameraPreset::ThreeQuarter;
  if (n == "profile") return CameraPreset::Profile;
  if (n == "orbit") return CameraPreset::Orbit;
  throw th::InputError(source, 0,
                       "unknown camera '" + n + "' (front, three-quarter, profile, orbit)");
}

Camera orbitCamera(const Box& box, float yawDeg, float pitchDeg, float aspect, float fovYDeg,
                   float zoom) {
  const glm::vec3 lo(box.min[0], box.min[1], box.min[2]), hi(box.max[0], box.max[1], box.max[2]);
  const glm::vec3 center = 0.5f * (lo + hi);
  const float radius = std::max(0.5f * glm::length(hi - lo), 1e-6f);
  const float fovY = glm::radians(fovYDeg);
  const float fovX = 2.0f * std::atan(std::tan(0.5f * fovY) * aspect);
  // Distance at which the bounding sphere fits the narrower field of view, with 5 % margin.
  const float halfFov = 0.5f * std::min(fovX, fovY);
  const float distance = 1.05f * radius / std::sin(halfFov) / std::max(zoom, 1e-3f);
  const float yaw = glm::radians(yawDeg), pitch = glm::radians(pitchDeg);
  const glm::vec3 dir(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                      std::cos(yaw) * std::cos(pitch));
  const glm::vec3 eye = center + distance * dir;
  const glm::mat4 view = glm::lookAtRH(eye, center, glm::vec3(0, 1, 0));
  glm::mat4 proj = glm::perspectiveRH_ZO(
      fovY, aspect, std::max(distance - 2.0f * radius, distance * 0.01f), distance + 2.0f * radius);
  proj[1][1] *= -1.0f;  // Vulkan clip space: y down
  const glm::mat4 vp = proj * view;
  Camera c;
  std::memcpy(c.viewProj.data(), glm::value_ptr(vp), sizeof(float) * 16);
  c.position = {eye.x, eye.y, eye.z};
  c.right = {view[0][0], view[1][0], view[2][0]};
  c.up = {view[0][1], view[1][1], view[2][1]};
  return c;
}

Camera presetCamera(CameraPreset preset, const Box& box, float aspect, int frame, int frameCount) {
  switch (preset) {
    case CameraPreset::Front:
      return orbitCamera(box, 0.0f, 0.0f, aspect);
    case CameraPreset::ThreeQuarter:
      return orbitCamera(box, 35.0f, 8.0f, aspect);
    case CameraPreset::Profile:
      return orbitCamera(box, 90.0f, 0.0f, aspect);
    case CameraPreset::Orbit: {
      const float t =
          frameCount > 1 ? static_cast<float>(frame) / static_cast<float>(frameCount) : 0.0f;
      return orbitCamera(box, 360.0f * t, 8.0f, aspect);
    }
  }
  return orbitCamera(box, 0.0f, 0.0f, aspect);
}

}  // namespace engine
