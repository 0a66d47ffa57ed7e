#include "engine_face.h"

#include <algorithm>
#include <set>

#include "engine/image.h"

namespace app {

engine::DeformableMesh toDeformableMesh(const face::Face& face, const faps::FaceRig& rig,
                                        const EngineFaceOptions& options) {
  const th::Mesh& m = face.mesh;
  const int V = rig.vertexCount();
  engine::DeformableMesh out;
  out.rest.resize(3 * static_cast<size_t>(V));
  for (int i = 0; i < V; ++i)
    for (int c = 0; c < 3; ++c)
      out.rest[3 * static_cast<size_t>(i) + c] = static_cast<float>(rig.neutral(i, c));
  out.triangles.resize(3 * static_cast<size_t>(m.faceCount()));
  for (int f = 0; f < m.faceCount(); ++f)
    for (int c = 0; c < 3; ++c)
      out.triangles[3 * static_cast<size_t>(f) + c] = static_cast<uint32_t>(m.F(f, c));
  if (m.hasUV()) {
    out.cornerUv.resize(6 * static_cast<size_t>(m.faceCount()));
    for (int f = 0; f < m.faceCount(); ++f)
      for (int c = 0; c < 3; ++c)
        for (int a = 0; a < 2; ++a)
          out.cornerUv[(3 * static_cast<size_t>(f) + c) * 2 + a] =
              static_cast<float>(m.UV(m.FUV(f, c), a));
  }

  // Materials: eyeballs by the rig, teeth/tongue as the remaining smaller components.
  out.material.assign(static_cast<size_t>(V), static_cast<uint32_t>(engine::Material::Skin));
  int componentCount = 0;
  const std::vector<int> component = th::connectedComponents(V, m.F, &componentCount);
  std::set<int> eyeComponents;
  for (const faps::RotatingPart* eye : {&rig.leftEye, &rig.rightEye})
    if (eye->separateMesh)
      for (int v : eye->vertices) eyeComponents.insert(component[static_cast<size_t>(v)]);
  for (int i = 0; i < V; ++i) {
    const int c = component[static_cast<size_t>(i)];
    if (eyeComponents.count(c))
      out.material[static_cast<size_t>(i)] = static_cast<uint32_t>(engine::Material::Eye);
    else if (c != 0)
      out.material[static_cast<size_t>(i)] = static_cast<uint32_t>(engine::Material::Mouth);
  }

  // Basis: column n of rig.basis (rows 3i+c) → coefficient n, vertex i, axis c.
  const int K = static_cast<int>(rig.basis.cols());
  out.coefficientCount = K;
  out.basis.resize(3 * static_cast<size_t>(V) * static_cast<size_t>(K));
  for (int k = 0; k < K; ++k)
    for (int r = 0; r < 3 * V; ++r)
      out.basis[static_cast<size_t>(k) * 3 * static_cast<size_t>(V) + static_cast<size_t>(r)] =
          static_cast<float>(rig.basis(r, k));

  // Bones 0/1/2 = left eye, right eye, head; slots in the reference's order.
  out.boneCount = 3;
  out.skinBone.assign(4 * static_cast<size_t>(V), -1);
  out.skinWeight.assign(4 * static_cast<size_t>(V), 0.0f);
  auto setSlot = [&](int v, int slot, int bone, double w) {
    out.skinBone[4 * static_cast<size_t>(v) + slot] = bone;
    out.skinWeight[4 * static_cast<size_t>(v) + slot] = static_cast<float>(w);
  };
  for (size_t k = 0; k < rig.leftEye.vertices.size(); ++k)
    setSlot(rig.leftEye.vertices[k], 0, 0, rig.leftEye.weights[k]);
  for (size_t k = 0; k < rig.rightEye.vertices.size(); ++k)
    setSlot(rig.rightEye.vertices[k], 1, 1, rig.rightEye.weights[k]);
  for (int i = 0; i < V; ++i)
    if (rig.headWeight.size() == V && rig.headWeight(i) != 0.0) setSlot(i, 2, 2, rig.headWeight(i));

  if (options.loadTexture && face.manifest.texture) {
    engine::RgbaImage tex = engine::readPng(*face.manifest.texture);
    engine::downscaleToFit(tex, options.maxTextureSide);
    out.textureWidth = tex.width;
    out.textureHeight = tex.height;
    out.texture = std::move(tex.pixels);
  }
  return out;
}

engine::FrameInput frameInput(const faps::FaceRig& rig,
                              const std::array<double, faps::kFapCount>& raw) {
  engine::FrameInput in;
  const std::array<double, faps::kFapCount> values = rig.limited(raw);  // as FaceRig::deform
  in.coefficients.assign(values.begin(), values.end());
  const faps::FrameTransforms t = rig.transforms(values);
  auto bone = [](const Eigen::Matrix3d& R, const Eigen::Vector3d& T) {
    engine::Bone b;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) b.m[r * 4 + c] = static_cast<float>(R(r, c));
      b.m[r * 4 + 3] = static_cast<float>(T(r));
    }
    return b;
  };
  in.bones = {bone(t.leftEyeR, t.leftEyeT), bone(t.rightEyeR, t.rightEyeT), bone(t.headR, t.headT)};
  return in;
}

engine::Box faceBox(const faps::FaceRig& rig) {
  const th::Aabb box = th::boundingBox(rig.neutral);
  engine::Box b;
  for (int c = 0; c < 3; ++c) {
    b.min[static_cast<size_t>(c)] = static_cast<float>(box.min(c));
    b.max[static_cast<size_t>(c)] = static_cast<float>(box.max(c));
  }
  return b;
}

}  // namespace app
