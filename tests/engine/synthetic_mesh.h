#pragma once
// A small deformable mesh built in code, so engine tests run without ../shared: a UV sphere
// (unit radius) with a 3-coefficient basis, two bones (an "eye" patch and a "head" blend),
// three materials and a procedural texture. Plus the engine's deformation math in double on
// the CPU, written from the DeformableMesh contract, to compare the GPU against.
#include <cmath>
#include <vector>

#include "engine/deformable_mesh.h"

namespace th::test {

inline engine::DeformableMesh syntheticMesh(int stacks = 24, int slices = 32) {
  engine::DeformableMesh m;
  const double pi = 3.14159265358979323846;
  auto id = [&](int s, int l) { return static_cast<uint32_t>(s * (slices + 1) + l); };
  std::vector<float> uv;
  for (int s = 0; s <= stacks; ++s)
    for (int l = 0; l <= slices; ++l) {
      const double theta = pi * s / stacks, phi = 2 * pi * l / slices;
      m.rest.insert(m.rest.end(), {static_cast<float>(std::sin(theta) * std::sin(phi)),
                                   static_cast<float>(std::cos(theta)),
                                   static_cast<float>(std::sin(theta) * std::cos(phi))});
      uv.insert(uv.end(), {static_cast<float>(l) / slices, 1.0f - static_cast<float>(s) / stacks});
    }
  for (int s = 0; s < stacks; ++s)
    for (int l = 0; l < slices; ++l) {
      const uint32_t a = id(s, l), b = id(s + 1, l), c = id(s + 1, l + 1), d = id(s, l + 1);
      for (uint32_t v : {a, b, c, a, c, d}) {
        m.triangles.push_back(v);
        m.cornerUv.insert(m.cornerUv.end(), {uv[2 * v], uv[2 * v + 1]});
      }
    }
  const int V = m.vertexCount();
  m.material.assign(static_cast<size_t>(V), 0);
  m.coefficientCount = 3;
  m.basis.assign(3 * static_cast<size_t>(V) * 3, 0.0f);
  m.boneCount = 2;
  m.skinBone.assign(4 * static_cast<size_t>(V), -1);
  m.skinWeight.assign(4 * static_cast<size_t>(V), 0.0f);
  for (int i = 0; i < V; ++i) {
    const float x = m.rest[3 * i], y = m.rest[3 * i + 1], z = m.rest[3 * i + 2];
    const size_t at = 3 * static_cast<size_t>(i);
    // k0: the upper half bulges along the normal; k1: a "jaw" moves down; k2: a sideways shear.
    if (y > 0)
      for (int c = 0; c < 3; ++c) m.basis[at + c] = 0.3f * y * m.rest[at + c];
    if (y < -0.3f && z > 0) m.basis[3 * V + at + 1] = -0.4f * z;
    m.basis[6 * V + at + 0] = 0.2f * y * y;
    const bool eye = z > 0.8f && x > 0.15f && y > 0.1f;
    const bool mouth = y < -0.4f && z > 0.7f;
    m.material[i] = eye ? 1u : mouth ? 2u : 0u;
    if (eye) {  // slot 0: rigid "eyeball"
      m.skinBone[4 * i] = 0;
      m.skinWeight[4 * i] = 1.0f;
    }
    // slot 1: a "head" blend that fades out towards the bottom (the neck).
    const float w = std::fmin(1.0f, std::fmax(0.0f, (y + 0.6f) / 0.8f));
    if (w > 0) {
      m.skinBone[4 * i + 1] = 1;
      m.skinWeight[4 * i + 1] = w;
    }
  }
  m.textureWidth = m.textureHeight = 64;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const bool check = ((x / 8) + (y / 8)) % 2 == 0;
      m.texture.insert(m.texture.end(), {static_cast<uint8_t>(check ? 220 : 150),
                                         static_cast<uint8_t>(check ? 170 : 120),
                                         static_cast<uint8_t>(check ? 140 : 100), 255});
    }
  return m;
}

// Rotation about `axis` (x=0, y=1, z=2) by `radians` around `pivot`, as a 3×4 bone.
inline engine::Bone rotationBone(int axis, double radians, const double pivot[3]) {
  double R[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  R[a][a] = std::cos(radians);
  R[a][b] = -std::sin(radians);
  R[b][a] = std::sin(radians);
  R[b][b] = std::cos(radians);
  engine::Bone bone;
  for (int r = 0; r < 3; ++r) {
    double t = pivot[r];
    for (int c = 0; c < 3; ++c) {
      bone.m[r * 4 + c] = static_cast<float>(R[r][c]);
      t -= R[r][c] * pivot[c];
    }
    bone.m[r * 4 + 3] = static_cast<float>(t);
  }
  return bone;
}

// The DeformableMesh contract in double (see deformable_mesh.h).
inline std::vector<double> cpuDeform(const engine::DeformableMesh& m, const engine::FrameInput& in,
                                     const std::vector<float>* cage = nullptr) {
  const int V = m.vertexCount();
  std::vector<double> p(3 * static_cast<size_t>(V));
  for (int i = 0; i < V; ++i) {
    double q[3] = {m.rest[3 * i], m.rest[3 * i + 1], m.rest[3 * i + 2]};
    if (!m.controlMap.offsets.empty() && cage) {
      q[0] = q[1] = q[2] = 0;
      for (uint32_t e = m.controlMap.offsets[i]; e < m.controlMap.offsets[i + 1]; ++e)
        for (int c = 0; c < 3; ++c)
          q[c] += double(m.controlMap.values[e]) * (*cage)[3 * m.controlMap.columns[e] + c];
    }
    for (int k = 0; k < m.coefficientCount; ++k) {
      const double ck = k < static_cast<int>(in.coefficients.size()) ? in.coefficients[k] : 0.0;
      for (int c = 0; c < 3; ++c) q[c] += ck * m.basis[(static_cast<size_t>(k) * V + i) * 3 + c];
    }
    for (int s = 0; s < 4 && !m.skinBone.empty(); ++s) {
      const int b = m.skinBone[4 * i + s];
      if (b < 0) continue;
      const engine::Bone bone =
          b < static_cast<int>(in.bones.size()) ? in.bones[b] : engine::Bone{};
      const double w = m.skinWeight[4 * i + s];
      double moved[3];
      for (int r = 0; r < 3; ++r)
        moved[r] = bone.m[r * 4] * q[0] + bone.m[r * 4 + 1] * q[1] + bone.m[r * 4 + 2] * q[2] +
                   bone.m[r * 4 + 3];
      for (int c = 0; c < 3; ++c) q[c] += w * (moved[c] - q[c]);
    }
    for (int c = 0; c < 3; ++c) p[3 * i + c] = q[c];
  }
  return p;
}

// Frames used by the tests and goldens: neutral, and two frames with every stage active.
inline engine::FrameInput syntheticFrame(int which) {
  engine::FrameInput f;
  const double eyePivot[3] = {0.35, 0.35, 0.6}, headPivot[3] = {0.0, -0.6, 0.0};
  if (which == 1) {
    f.coefficients = {0.8f, 0.5f, 0.0f};
    f.bones = {rotationBone(1, 0.3, eyePivot), rotationBone(0, 0.15, headPivot)};
  } else if (which == 2) {
    f.coefficients = {-0.5f, 1.0f, 0.7f};
    f.bones = {rotationBone(0, -0.25, eyePivot), rotationBone(2, -0.2, headPivot)};
  }
  return f;
}

}  // namespace th::test
