#include "engine/pick.h"

#define GLM_FORCE_DEPTH_ZERO_TO_ONE
#define GLM_FORCE_RADIANS
#include <cstring>
#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace engine {
namespace {
glm::dmat4 matrix(const Camera& c) {
  return glm::dmat4(glm::make_mat4(c.viewProj.data()));
}

glm::dvec3 unproject(const glm::dmat4& inv, double x, double y, double depth, int w, int h) {
  const glm::dvec4 ndc(2.0 * x / w - 1.0, 2.0 * y / h - 1.0, depth, 1.0);
  const glm::dvec4 p = inv * ndc;
  return glm::dvec3(p) / p.w;
}
}  // namespace

Ray screenRay(const Camera& camera, double x, double y, int width, int height) {
  const glm::dmat4 inv = glm::inverse(matrix(camera));
  const glm::dvec3 a = unproject(inv, x, y, 0.0, width, height);
  const glm::dvec3 b = unproject(inv, x, y, 1.0, width, height);
  const glm::dvec3 d = glm::normalize(b - a);
  return {{a.x, a.y, a.z}, {d.x, d.y, d.z}};
}

std::array<double, 3> projectToScreen(const Camera& camera, const std::array<double, 3>& world,
                                      int width, int height) {
  const glm::dvec4 p = matrix(camera) * glm::dvec4(world[0], world[1], world[2], 1.0);
  return {(p.x / p.w * 0.5 + 0.5) * width, (p.y / p.w * 0.5 + 0.5) * height, p.z / p.w};
}

std::array<double, 3> screenDragDelta(const Camera& camera, const std::array<double, 3>& world,
                                      double dx, double dy, int width, int height) {
  const std::array<double, 3> s = projectToScreen(camera, world, width, height);
  const glm::dmat4 inv = glm::inverse(matrix(camera));
  const glm::dvec3 a = unproject(inv, s[0], s[1], s[2], width, height);
  const glm::dvec3 b = unproject(inv, s[0] + dx, s[1] + dy, s[2], width, height);
  return {b.x - a.x, b.y - a.y, b.z - a.z};
}

}  // namespace engine
