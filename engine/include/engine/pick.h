#pragma once
// Screen ↔ world for interaction with a Camera (camera.h conventions): pixel (x, y) with the
// origin at the top-left corner of a width × height target, y down.
#include <array>

#include "engine/camera.h"

namespace engine {

struct Ray {
  std::array<double, 3> origin{};     // on the near plane
  std::array<double, 3> direction{};  // unit, into the scene
};

// The ray through the centre of pixel coordinate (x, y) (fractional pixels allowed).
Ray screenRay(const Camera& camera, double x, double y, int width, int height);

// Pixel coordinates and depth (clip z / w in [0, 1]) of a world point; depth < 0 or > 1 is
// outside the view volume. {x, y, depth}.
std::array<double, 3> projectToScreen(const Camera& camera, const std::array<double, 3>& world,
                                      int width, int height);

// World-space motion that moves a point at `world` by (dx, dy) pixels while keeping its depth
// (a drag in the screen plane through the point).
std::array<double, 3> screenDragDelta(const Camera& camera, const std::array<double, 3>& world,
                                      double dx, double dy, int width, int height);

}  // namespace engine
