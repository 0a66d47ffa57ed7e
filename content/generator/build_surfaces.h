#pragma once
// Builds the generic head's parts as meshes (see head_sculpt.h for the shape).
#include <string>
#include <vector>

#include "common/mesh.h"

namespace content {

struct Part {
  std::string name;  // "skin", "left_eye", "right_eye", "upper_teeth", "lower_teeth", "tongue"
  th::Mesh mesh;
};

// Skin: surface nets at `gridStep` cm, adaptive decimation, tangential relaxation.
th::Mesh buildSkin(double gridStep = 0.1);
// A closed implicit part (teeth, tongue) inside the given box.
th::Mesh buildSmallPart(double (*sdf)(const Eigen::Vector3d&), const Eigen::Vector3d& lo,
                        const Eigen::Vector3d& hi, double gridStep, double edgeLength);
// UV sphere with its pole on +z (the pupil is the pole vertex), `rings` × `segments`.
th::Mesh buildEyeball(const Eigen::Vector3d& centre, double radius, int rings, int segments);

// Concatenates parts in order (vertex and face indices offset).
th::Mesh concatenate(const std::vector<Part>& parts, std::vector<int>* partOfVertex = nullptr);

}  // namespace content
