#include "gltf_export.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "faps/arkit.h"
#include "faps/high_level.h"

namespace app {

namespace {

using FapValues = std::array<double, faps::kFapCount>;

const char* kMpeg4VisemeNames[faps::kVisemeCount] = {"none", "p_b_m",   "f_v", "T_D", "t_d",
                                                     "k_g",  "tS_dZ_S", "s_z", "n_l", "r",
                                                     "A",    "e",       "I",   "Q",   "U"};
// Ready Player Me / Oculus names; index = the MPEG-4 viseme with the same phoneme class.
const char* kOculusNames[faps::kVisemeCount] = {"viseme_sil", "viseme_PP", "viseme_FF", "viseme_TH",
                                                "viseme_DD",  "viseme_kk", "viseme_CH", "viseme_SS",
                                                "viseme_nn",  "viseme_RR", "viseme_aa", "viseme_E",
                                                "viseme_I",   "viseme_O",  "viseme_U"};

bool isRotation(int fap) {
  const faps::FapKind k = faps::fapInfo(fap).kind;
  return k == faps::FapKind::EyeRotation || k == faps::FapKind::HeadRotation ||
         k == faps::FapKind::HighLevel;
}

// Displacement of the FAP vector x at weight 1: translations through the basis, then the eye
// rotations by the rig's blend (the chord of the rotation); head rotation entries are ignored.
th::MatX3d displacement(const faps::FaceRig& rig, const FapValues& x) {
  FapValues lin = x;
  for (int n = 1; n <= faps::kFapCount; ++n)
    if (isRotation(n)) lin[static_cast<size_t>(n - 1)] = 0;
  // neutral + basis·lin over the FAPs the vector uses (a target uses a few of the 68).
  th::MatX3d out = rig.neutral;
  for (int n = 0; n < faps::kFapCount; ++n)
    if (lin[static_cast<size_t>(n)] != 0)
      out += lin[static_cast<size_t>(n)] *
             Eigen::Map<const th::MatX3d>(rig.basis.col(n).data(), rig.vertexCount(), 3);
  FapValues rot{};
  for (int n = 23; n <= 28; ++n) rot[static_cast<size_t>(n - 1)] = x[static_cast<size_t>(n - 1)];
  const faps::FrameTransforms t = rig.transforms(rot);
  auto blend = [&](const faps::RotatingPart& part, const Eigen::Matrix3d& R,
                   const Eigen::Vector3d& T) {
    for (size_t k = 0; k < part.vertices.size(); ++k) {
      const int i = part.vertices[k];
      const Eigen::Vector3d p = out.row(i);
      out.row(i) = (p + part.weights[k] * (R * p + T - p)).transpose();
    }
  };
  blend(rig.leftEye, t.leftEyeR, t.leftEyeT);
  blend(rig.rightEye, t.rightEyeR, t.rightEyeT);
  return out - rig.neutral;
}

FapValues scaled(const FapValues& x, double s) {
  FapValues r = x;
  for (double& v : r) v *= s;
  return r;
}
FapValues sum(const FapValues& a, const FapValues& b) {
  FapValues r = a;
  for (size_t i = 0; i < r.size(); ++i) r[i] += b[i];
  return r;
}
FapValues eyes(double yaw, double pitch) {  // both eyes, AU
  FapValues r{};
  r[22] = r[23] = yaw * 1e5;
  r[24] = r[25] = pitch * 1e5;
  return r;
}

double fapReference(const faps::FaceRig& rig, int n) {
  const double hi = rig.maxValue[static_cast<size_t>(n - 1)];
  return std::isfinite(hi) && hi > 0 ? hi : 1000.0;
}

// The PNG with only its critical chunks (IHDR, PLTE, IDAT, IEND) and tRNS: colour-space,
// gamma, ICC, pixel-aspect and text chunks are dropped, as glTF images are sRGB with square
// pixels (the Khronos validator warns IMAGE_FEATURES_UNSUPPORTED otherwise).
std::string pngForGltf(const std::string& png, const std::string& file) {
  std::string out = png.substr(0, 8);
  size_t at = 8;
  bool ended = false;
  auto byte = [&](size_t i) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(png[i]));
  };
  while (at < png.size() && !ended) {
    if (at + 12 > png.size()) throw th::InputError(file, 0, "truncated PNG chunk", "texture");
    const std::uint32_t len =
        (byte(at) << 24) | (byte(at + 1) << 16) | (byte(at + 2) << 8) | byte(at + 3);
    if (len > png.size() || at + 12 + len > png.size())
      throw th::InputError(file, 0, "truncated PNG chunk", "texture");
    const std::string type = png.substr(at + 4, 4);
    const bool critical = type[0] >= 'A' && type[0] <= 'Z';
    if (critical || type == "tRNS") out.append(png, at, 12 + len);
    ended = type == "IEND";
    at += 12 + len;
  }
  if (!ended) throw th::InputError(file, 0, "PNG without IEND", "texture");
  return out;
}

bool isZero(const th::MatX3d& d) {
  return d.size() == 0 || d.cwiseAbs().maxCoeff() == 0.0;
}

// Each vertex's part (index into names): the face's parts when it declares them (face_parts.h),
// else skin / left_eye / right_eye by the rig's eyes.
std::vector<int> vertexParts(const face::Face& face, const faps::FaceRig& rig,
                             std::vector<std::string>& names) {
  const int V = rig.vertexCount();
  std::vector<int> part(static_cast<size_t>(V), 0);
  const std::vector<face::FacePart>& declared = face.manifest.parts.parts;
  if (!declared.empty()) {
    for (size_t k = 0; k < declared.size(); ++k) {
      names.push_back(declared[k].name);
      for (int i = declared[k].firstVertex; i < declared[k].firstVertex + declared[k].vertexCount;
           ++i)
        part[static_cast<size_t>(i)] = static_cast<int>(k);
    }
    return part;
  }
  names = {"skin", "left_eye", "right_eye"};
  for (int e = 0; e < 2; ++e) {
    const faps::RotatingPart& eye = e == 0 ? rig.leftEye : rig.rightEye;
    if (eye.separateMesh)
      for (int v : eye.vertices) part[static_cast<size_t>(v)] = 1 + e;
  }
  return part;
}

std::string manifestUnits(const face::Face& face) {
  try {
    const nlohmann::json m = th::readJsonFile(face.manifest.manifestPath);
    if (m.contains("units") && m["units"].is_string()) return m["units"].get<std::string>();
  } catch (const std::exception&) {
  }
  return "model units";
}

std::vector<float> toFloats(const Eigen::Quaterniond& q) {
  Eigen::Quaterniond n = q.normalized();
  return {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z()),
          static_cast<float>(n.w())};
}

struct JointPose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// Local transform of a joint whose skinning matrix must be M (an affine p ↦ R p + t), bound at
// `bind` (inverse bind matrix T(−bind)), under a parent whose world matrix is `parentWorld`.
JointPose localPose(const Eigen::Affine3d& parentWorld, const Eigen::Affine3d& M,
                    const Eigen::Vector3d& bind) {
  const Eigen::Affine3d local = parentWorld.inverse() * M * Eigen::Translation3d(bind);
  JointPose pose;
  pose.rotation = Eigen::Quaterniond(local.linear());
  pose.translation = local.translation();
  return pose;
}

Eigen::Affine3d affine(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Affine3d a = Eigen::Affine3d::Identity();
  a.linear() = R;
  a.translation() = t;
  return a;
}

}  // namespace

std::string targetSetName(TargetSet set) {
  switch (set) {
    case TargetSet::Faps:
      return "faps";
    case TargetSet::Visemes:
      return "visemes";
    case TargetSet::Oculus:
      return "oculus";
    case TargetSet::Arkit:
      return "arkit";
    case TargetSet::Vrm:
      return "vrm";
  }
  return "?";
}

std::vector<TargetSet> parseTargetSets(const std::string& list, const std::string& option) {
  std::vector<TargetSet> sets;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    TargetSet s;
    if (name == "faps")
      s = TargetSet::Faps;
    else if (name == "visemes")
      s = TargetSet::Visemes;
    else if (name == "oculus")
      s = TargetSet::Oculus;
    else if (name == "arkit")
      s = TargetSet::Arkit;
    else if (name == "vrm")
      s = TargetSet::Vrm;
    else
      throw th::InputError(option, 0,
                           "unknown target set '" + name +
                               "' (expected a comma-separated list of faps, visemes, oculus, "
                               "arkit, vrm)",
                           option);
    if (std::find(sets.begin(), sets.end(), s) == sets.end()) sets.push_back(s);
    start = comma + 1;
  }
  return sets;
}

std::vector<MorphTarget> buildMorphTargets(const faps::FaceRig& rig,
                                           const std::vector<TargetSet>& sets, bool dropEmpty) {
  std::vector<MorphTarget> out;
  auto add = [&](std::string name, TargetSet set, const FapValues& x) {
    MorphTarget t;
    t.name = std::move(name);
    t.set = targetSetName(set);
    t.delta = displacement(rig, x);
    out.push_back(std::move(t));
  };
  for (TargetSet set : sets) {
    switch (set) {
      case TargetSet::Faps:
        for (int n = 1; n <= faps::kFapCount; ++n) {
          if (isRotation(n) || !rig.active[static_cast<size_t>(n - 1)]) continue;
          const double ref = fapReference(rig, n);
          FapValues x{};
          x[static_cast<size_t>(n - 1)] = ref;
          char name[80];
          std::snprintf(name, sizeof name, "fap%02d_%s", n,
                        std::string(faps::fapInfo(n).name).c_str());
          add(name, set, x);
          out.back().fap = n;
          out.back().reference = ref;
        }
        break;
      case TargetSet::Visemes:
        for (int v = 0; v < faps::kVisemeCount; ++v) {
          char name[64];
          std::snprintf(name, sizeof name, "mpeg4_viseme_%02d_%s", v, kMpeg4VisemeNames[v]);
          add(name, set, faps::visemeTable(v));
        }
        break;
      case TargetSet::Oculus:
        for (int v = 0; v < faps::kVisemeCount; ++v)
          add(kOculusNames[v], set, faps::visemeTable(v));
        break;
      case TargetSet::Arkit:
        for (int s = 0; s < faps::kArkitShapeCount; ++s)
          add(std::string(faps::arkitShapes()[static_cast<size_t>(s)].name), set,
              faps::arkitFapValues(s));
        break;
      case TargetSet::Vrm: {
        const FapValues blinkL = faps::arkitFapValues(faps::arkitShapeIndex("eyeBlinkLeft"));
        const FapValues blinkR = faps::arkitFapValues(faps::arkitShapeIndex("eyeBlinkRight"));
        const FapValues blink = sum(blinkL, blinkR);
        add("aa", set, faps::visemeTable(10));
        add("ih", set, faps::visemeTable(12));
        add("ou", set, faps::visemeTable(14));
        add("ee", set, faps::visemeTable(11));
        add("oh", set, faps::visemeTable(13));
        add("blink", set, blink);
        add("blinkLeft", set, blinkL);
        add("blinkRight", set, blinkR);
        add("happy", set, faps::expressionTable(1));
        add("angry", set, faps::expressionTable(3));
        add("sad", set, faps::expressionTable(2));
        add("relaxed", set, sum(scaled(faps::expressionTable(1), 0.4), scaled(blink, 0.25)));
        add("surprised", set, faps::expressionTable(6));
        add("lookUp", set, eyes(0, -faps::kArkitEyePitch));
        add("lookDown", set, eyes(0, faps::kArkitEyePitch));
        add("lookLeft", set, eyes(faps::kArkitEyeYaw, 0));
        add("lookRight", set, eyes(-faps::kArkitEyeYaw, 0));
        add("neutral", set, FapValues{});
        break;
      }
    }
  }
  if (dropEmpty)
    out.erase(std::remove_if(out.begin(), out.end(),
                             [](const MorphTarget& t) { return isZero(t.delta); }),
              out.end());
  (void)targetNames(out);
  return out;
}

std::vector<std::string> targetNames(const std::vector<MorphTarget>& targets) {
  std::vector<std::string> names;
  std::map<std::string, const MorphTarget*> seen;
  for (const MorphTarget& t : targets) {
    const auto [it, inserted] = seen.try_emplace(t.name, &t);
    if (!inserted)
      throw th::InputError("--targets", 0,
                           "two morph targets are both named '" + t.name + "' (sets " +
                               it->second->set + " and " + t.set + ")",
                           "--targets");
    names.push_back(t.name);
  }
  return names;
}

std::vector<double> fapTargetWeights(const faps::FaceRig& rig,
                                     const std::vector<MorphTarget>& targets,
                                     const FapValues& values) {
  const FapValues v = rig.limited(values);
  std::vector<double> w(targets.size(), 0.0);
  for (size_t t = 0; t < targets.size(); ++t)
    if (targets[t].set == "faps" && targets[t].fap > 0)
      w[t] = v[static_cast<size_t>(targets[t].fap - 1)] / targets[t].reference;
  return w;
}

th::GltfBuilder buildFaceGltf(const face::Face& face, const faps::FaceRig& rig,
                              const GltfExportOptions& options, const BakedStream* stream) {
  const th::Mesh& mesh = face.mesh;
  const int V = rig.vertexCount();
  std::vector<MorphTarget> targets = buildMorphTargets(rig, options.sets, options.dropEmpty);
  const size_t T = targets.size();
  th::GltfBuilder b;
  nlohmann::json& j = b.json();

  // Texture first (validated before any geometry work is wasted).
  int material = -1;
  {
    nlohmann::json mat = {
        {"name", "face"},
        {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.7}}}};
    if (options.texture && face.manifest.texture) {
      const std::string png = th::readWholeFile(*face.manifest.texture);
      if (png.size() < 8 || png.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0)
        throw th::InputError(face.manifest.texture->string(), 0, "the texture is not a PNG file",
                             "texture");
      const std::string clean = pngForGltf(png, face.manifest.texture->string());
      const int image = b.addPngImage(
          {reinterpret_cast<const std::uint8_t*>(clean.data()), clean.size()}, "skin");
      j["samplers"].push_back(
          {{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 33071}, {"wrapT", 33071}});
      j["textures"].push_back({{"sampler", 0}, {"source", image}});
      mat["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    }
    j["materials"].push_back(mat);
    material = 0;
  }

  // Joints: 0 body, 1 head, 2 leftEye, 3 rightEye, [4 leftEyeNoHead, 5 rightEyeNoHead].
  std::vector<double> eyeWeight[2] = {std::vector<double>(static_cast<size_t>(V), 0.0),
                                      std::vector<double>(static_cast<size_t>(V), 0.0)};
  for (int e = 0; e < 2; ++e) {
    const faps::RotatingPart& eye = e == 0 ? rig.leftEye : rig.rightEye;
    for (size_t k = 0; k < eye.vertices.size(); ++k)
      eyeWeight[e][static_cast<size_t>(eye.vertices[k])] = eye.weights[k];
  }
  bool needFree[2] = {false, false};
  for (int i = 0; i < V; ++i) {
    const double wh = rig.headWeight(i);
    for (int e = 0; e < 2; ++e)
      if (eyeWeight[e][static_cast<size_t>(i)] > 0 && wh < 1) needFree[e] = true;
    if (eyeWeight[0][static_cast<size_t>(i)] > 0 && eyeWeight[1][static_cast<size_t>(i)] > 0)
      throw th::InputError(face.manifest.fdp.string(), 0,
                           "vertex " + std::to_string(i) +
                               " is in both eyes' rotating regions; glTF skinning cannot compose "
                               "the two rotations",
                           "eyes");
  }
  const Eigen::Vector3d eyePivot[2] = {rig.leftEye.pivot, rig.rightEye.pivot};
  const int kBody = 0, kHead = 1;
  int eyeJoint[2] = {2, 3}, freeJoint[2] = {-1, -1};
  int jointCount = 4;
  for (int e = 0; e < 2; ++e)
    if (needFree[e]) freeJoint[e] = jointCount++;
  std::vector<Eigen::Vector3d> bind(static_cast<size_t>(jointCount), Eigen::Vector3d::Zero());
  bind[kHead] = rig.headPivot;
  for (int e = 0; e < 2; ++e) {
    bind[static_cast<size_t>(eyeJoint[e])] = eyePivot[e];
    if (freeJoint[e] >= 0) bind[static_cast<size_t>(freeJoint[e])] = eyePivot[e];
  }

  // Per-vertex joints/weights (slots: body, head, eye, eye-no-head).
  auto skin = [&](int i, std::array<std::uint32_t, 4>& jnt, std::array<float, 4>& wgt) {
    const double wh = rig.headWeight(i);
    double we = 0;
    int e = -1;
    for (int k = 0; k < 2; ++k)
      if (eyeWeight[k][static_cast<size_t>(i)] > 0)
        we = eyeWeight[k][static_cast<size_t>(i)], e = k;
    const std::pair<int, double> slots[4] = {
        {kBody, (1 - wh) * (1 - we)},
        {kHead, wh * (1 - we)},
        {e >= 0 ? eyeJoint[e] : 0, wh * we},
        {e >= 0 && freeJoint[e] >= 0 ? freeJoint[e] : 0, (1 - wh) * we}};
    int n = 0;
    jnt = {0, 0, 0, 0};
    wgt = {0, 0, 0, 0};
    for (const auto& [joint, w] : slots)
      if (w > 0)
        jnt[static_cast<size_t>(n)] = static_cast<std::uint32_t>(joint),
        wgt[static_cast<size_t>(n++)] = static_cast<float>(w);
    // Normalise in float so the validator's sum check holds exactly enough.
    float s = 0;
    for (float w : wgt) s += w;
    for (float& w : wgt) w /= s;
  };

  // Quantization grid (options.quantize): p = qOrigin + qStep·q.
  const th::Aabb box = th::boundingBox(rig.neutral);
  const Eigen::Vector3d qOrigin = box.center();
  double qStep = 0.5 * box.extent().maxCoeff();
  for (const MorphTarget& t : targets)
    if (t.delta.size()) qStep = std::max(qStep, t.delta.cwiseAbs().maxCoeff());
  qStep /= 32767.0;
  bool uvInUnit = true;
  if (mesh.hasUV()) uvInUnit = mesh.UV.minCoeff() >= 0 && mesh.UV.maxCoeff() <= 1;

  // Primitives per part; vertices split per (vertex, uv) corner.
  std::vector<std::string> partNames;
  const std::vector<int> part = vertexParts(face, rig, partNames);
  const bool uv = mesh.hasUV();
  th::MatX3d normals;
  if (options.normals) normals = th::vertexNormals(rig.neutral, mesh.F);
  std::vector<th::MatX3d> targetNormals;  // normal deltas per target (source vertices)
  if (options.normals)
    for (const MorphTarget& t : targets) {
      th::MatX3d moved = rig.neutral + t.delta;
      targetNormals.push_back(th::vertexNormals(moved, mesh.F) - normals);
    }

  nlohmann::json primitives = nlohmann::json::array();
  const nlohmann::json names = targetNames(targets);
  for (size_t p = 0; p < partNames.size(); ++p) {
    std::map<std::pair<int, int>, std::uint32_t> local;
    std::vector<int> source;  // local → face vertex
    std::vector<int> sourceUv;
    std::vector<std::uint32_t> indices;
    for (int f = 0; f < mesh.faceCount(); ++f) {
      if (part[static_cast<size_t>(mesh.F(f, 0))] != static_cast<int>(p)) continue;
      for (int c = 0; c < 3; ++c) {
        const int v = mesh.F(f, c), u = uv ? mesh.FUV(f, c) : -1;
        auto [it, inserted] = local.try_emplace({v, u}, static_cast<std::uint32_t>(source.size()));
        if (inserted) source.push_back(v), sourceUv.push_back(u);
        indices.push_back(it->second);
      }
    }
    if (source.empty()) continue;
    const size_t n = source.size();
    std::vector<float> pos(3 * n), tex, nrm, src(n);
    std::vector<std::uint32_t> jnt(4 * n);
    std::vector<float> wgt(4 * n);
    if (uv) tex.resize(2 * n);
    if (options.normals) nrm.resize(3 * n);
    for (size_t k = 0; k < n; ++k) {
      const int v = source[k];
      for (int c = 0; c < 3; ++c) pos[3 * k + c] = static_cast<float>(rig.neutral(v, c));
      if (uv) {
        tex[2 * k] = static_cast<float>(mesh.UV(sourceUv[k], 0));
        tex[2 * k + 1] = static_cast<float>(1.0 - mesh.UV(sourceUv[k], 1));
      }
      if (options.normals) {
        Eigen::Vector3d nv = normals.row(v);
        if (nv.norm() < 1e-12) nv = Eigen::Vector3d::UnitZ();
        nv.normalize();
        for (int c = 0; c < 3; ++c) nrm[3 * k + c] = static_cast<float>(nv(c));
      }
      src[k] = static_cast<float>(v);
      std::array<std::uint32_t, 4> jj;
      std::array<float, 4> ww;
      skin(v, jj, ww);
      for (int c = 0; c < 4; ++c)
        jnt[4 * k + c] = jj[static_cast<size_t>(c)], wgt[4 * k + c] = ww[static_cast<size_t>(c)];
    }
    nlohmann::json attributes;
    auto quantized = [](const std::vector<float>& v, double scale, double offset = 0.0,
                        size_t comps = 1, const Eigen::Vector3d* origin = nullptr) {
      std::vector<int> q(v.size());
      for (size_t i = 0; i < v.size(); ++i)
        q[i] = static_cast<int>(std::lround(
            (v[i] - (origin ? (*origin)(static_cast<int>(i % comps)) : offset)) / scale));
      return q;
    };
    if (options.quantize) {
      attributes["POSITION"] = b.addIntAccessor(quantized(pos, qStep, 0, 3, &qOrigin), 3,
                                                th::GltfComponent::Short, false, true);
      if (options.normals)
        attributes["NORMAL"] =
            b.addIntAccessor(quantized(nrm, 1.0 / 32767), 3, th::GltfComponent::Short, true, false);
      if (uv && uvInUnit)
        attributes["TEXCOORD_0"] = b.addIntAccessor(quantized(tex, 1.0 / 65535), 2,
                                                    th::GltfComponent::UnsignedShort, true, false);
      else if (uv)
        attributes["TEXCOORD_0"] = b.addFloatAccessor(tex, 2, false, 34962);
      // Weights: uint8 normalized summing to exactly 255.
      std::vector<int> w8(wgt.size());
      for (size_t k = 0; k < n; ++k) {
        int total = 0, largest = 0;
        for (int c = 0; c < 4; ++c) {
          w8[4 * k + c] = static_cast<int>(std::lround(wgt[4 * k + c] * 255.0f));
          total += w8[4 * k + c];
          if (w8[4 * k + c] > w8[4 * k + largest]) largest = c;
        }
        w8[4 * k + largest] += 255 - total;
        for (int c = 0; c < 4; ++c)
          if (w8[4 * k + c] == 0) jnt[4 * k + c] = 0;
      }
      attributes["JOINTS_0"] = b.addUintAccessor(jnt, 4, th::GltfComponent::UnsignedByte, 34962);
      attributes["WEIGHTS_0"] =
          b.addIntAccessor(w8, 4, th::GltfComponent::UnsignedByte, true, false);
    } else {
      attributes["POSITION"] = b.addFloatAccessor(pos, 3, true, 34962);
      if (options.normals) attributes["NORMAL"] = b.addFloatAccessor(nrm, 3, false, 34962);
      if (uv) attributes["TEXCOORD_0"] = b.addFloatAccessor(tex, 2, false, 34962);
      attributes["JOINTS_0"] = b.addUintAccessor(jnt, 4, th::GltfComponent::UnsignedByte, 34962);
      attributes["WEIGHTS_0"] = b.addFloatAccessor(wgt, 4, false, 34962);
    }
    attributes["_TH_VERTEX"] = b.addFloatAccessor(src, 1, false, 34962);
    nlohmann::json targetList = nlohmann::json::array();
    auto targetAccessor = [&](const th::MatX3d& delta, double step) {
      std::vector<std::uint32_t> touched;
      std::vector<float> values;
      std::vector<float> dense(3 * n);
      for (size_t k = 0; k < n; ++k) {
        bool nz = false;
        for (int c = 0; c < 3; ++c) {
          dense[3 * k + c] = static_cast<float>(delta(source[k], c));
          nz = nz || dense[3 * k + c] != 0.0f;
        }
        if (nz) {
          touched.push_back(static_cast<std::uint32_t>(k));
          values.insert(values.end(), dense.begin() + static_cast<long>(3 * k),
                        dense.begin() + static_cast<long>(3 * k + 3));
        }
      }
      const size_t indexBytes = n <= 65535 ? 2 : 4;
      const size_t valueBytes = step > 0 ? 8 : 12;
      const bool sparseIt = touched.size() * (indexBytes + valueBytes) < n * valueBytes * 3 / 4;
      if (step > 0) {  // quantized: int16 on the grid (positions) or normalized (normals)
        const bool normalized = step != qStep;
        auto q = [&](const std::vector<float>& v) {
          std::vector<int> r(v.size());
          for (size_t i = 0; i < v.size(); ++i) r[i] = static_cast<int>(std::lround(v[i] / step));
          return r;
        };
        if (sparseIt)
          return b.addSparseIntVec3(static_cast<int>(n), touched, q(values),
                                    th::GltfComponent::Short, normalized);
        return b.addIntAccessor(q(dense), 3, th::GltfComponent::Short, normalized, true);
      }
      if (sparseIt) return b.addSparseVec3(static_cast<int>(n), touched, values);
      return b.addFloatAccessor(dense, 3, true, 34962);
    };
    for (size_t t = 0; t < T; ++t) {
      nlohmann::json target;
      target["POSITION"] = targetAccessor(targets[t].delta, options.quantize ? qStep : 0.0);
      if (options.normals)
        target["NORMAL"] = targetAccessor(targetNormals[t], options.quantize ? 1.0 / 32767 : 0.0);
      targetList.push_back(target);
    }
    nlohmann::json prim = {
        {"attributes", attributes},
        {"indices", b.addUintAccessor(indices, 1, th::GltfComponent::UnsignedInt, 34963)},
        {"material", material},
        {"mode", 4}};
    if (T) prim["targets"] = targetList;
    prim["extras"] = {{"part", partNames[p]}, {"targetNames", names}};
    primitives.push_back(prim);
  }
  if (primitives.empty())
    throw th::InputError(face.manifest.mesh.string(), 0, "the face has no triangles", "mesh");
  nlohmann::json meshJson = {{"name", face.manifest.name.empty() ? "face" : face.manifest.name},
                             {"primitives", primitives},
                             {"extras", {{"targetNames", names}}}};
  if (T) meshJson["weights"] = std::vector<double>(T, 0.0);
  j["meshes"].push_back(meshJson);

  // Nodes and skin.
  auto vec = [](const Eigen::Vector3d& v) { return std::vector<double>{v.x(), v.y(), v.z()}; };
  j["nodes"] = nlohmann::json::array();
  j["nodes"].push_back({{"name", "face"}, {"mesh", 0}, {"skin", 0}});
  const int nodeOfJoint0 = 1;
  auto jointNode = [&](int joint) { return nodeOfJoint0 + joint; };
  std::vector<nlohmann::json> jointNodes(static_cast<size_t>(jointCount));
  jointNodes[kBody] = {{"name", "body"}};
  jointNodes[kHead] = {{"name", "head"}, {"translation", vec(rig.headPivot)}};
  const char* eyeName[2] = {"leftEye", "rightEye"};
  const char* freeName[2] = {"leftEyeNoHead", "rightEyeNoHead"};
  std::vector<int> bodyChildren = {jointNode(kHead)}, headChildren;
  for (int e = 0; e < 2; ++e) {
    jointNodes[static_cast<size_t>(eyeJoint[e])] = {
        {"name", eyeName[e]}, {"translation", vec(eyePivot[e] - rig.headPivot)}};
    headChildren.push_back(jointNode(eyeJoint[e]));
    if (freeJoint[e] >= 0) {
      jointNodes[static_cast<size_t>(freeJoint[e])] = {{"name", freeName[e]},
                                                       {"translation", vec(eyePivot[e])}};
      bodyChildren.push_back(jointNode(freeJoint[e]));
    }
  }
  jointNodes[kBody]["children"] = bodyChildren;
  jointNodes[kHead]["children"] = headChildren;
  for (auto& n : jointNodes) j["nodes"].push_back(n);
  std::vector<float> ibm;
  std::vector<int> joints;
  for (int k = 0; k < jointCount; ++k) {
    joints.push_back(jointNode(k));
    Eigen::Matrix4d md = Eigen::Matrix4d::Identity();
    for (int c = 0; c < 3; ++c) md(c, 3) = -bind[static_cast<size_t>(k)](c);
    if (options.quantize) {  // IBM · T(o) · S(s): dequantization folded in
      Eigen::Matrix4d a = Eigen::Matrix4d::Identity();
      for (int c = 0; c < 3; ++c) a(c, c) = qStep, a(c, 3) = qOrigin(c);
      md = md * a;
    }
    const Eigen::Matrix4f m = md.cast<float>();
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row) ibm.push_back(m(row, col));  // column-major
  }
  j["skins"].push_back({{"name", "mpeg4"},
                        {"joints", joints},
                        {"skeleton", jointNode(kBody)},
                        {"inverseBindMatrices", b.addFloatAccessor(ibm, 16, false)}});
  j["scenes"].push_back({{"name", "face"}, {"nodes", {0, jointNode(kBody)}}});
  j["scene"] = 0;

  // Animation.
  if (stream && !stream->frames.empty()) {
    const size_t F = stream->frames.size();
    std::vector<float> times(F), weights, headRot;
    std::vector<float> eyeRot[2], eyePos[2], freeRot[2], freePos[2];
    for (size_t f = 0; f < F; ++f) {
      times[f] = static_cast<float>(static_cast<double>(f) / stream->fps);
      const FapValues v = rig.limited(stream->frames[f]);
      for (double w : fapTargetWeights(rig, targets, v)) weights.push_back(static_cast<float>(w));
      const faps::FrameTransforms t = rig.transforms(v);
      const Eigen::Affine3d H = affine(t.headR, t.headT);
      const JointPose head = localPose(Eigen::Affine3d::Identity(), H, rig.headPivot);
      const auto hq = toFloats(head.rotation);
      headRot.insert(headRot.end(), hq.begin(), hq.end());
      const Eigen::Affine3d headWorld = Eigen::Translation3d(head.translation) * head.rotation;
      for (int e = 0; e < 2; ++e) {
        const Eigen::Affine3d E =
            e == 0 ? affine(t.leftEyeR, t.leftEyeT) : affine(t.rightEyeR, t.rightEyeT);
        const JointPose eye = localPose(headWorld, H * E, eyePivot[e]);
        const auto q = toFloats(eye.rotation);
        eyeRot[e].insert(eyeRot[e].end(), q.begin(), q.end());
        for (int c = 0; c < 3; ++c) eyePos[e].push_back(static_cast<float>(eye.translation(c)));
        if (freeJoint[e] >= 0) {
          const JointPose fr = localPose(Eigen::Affine3d::Identity(), E, eyePivot[e]);
          const auto fq = toFloats(fr.rotation);
          freeRot[e].insert(freeRot[e].end(), fq.begin(), fq.end());
          for (int c = 0; c < 3; ++c) freePos[e].push_back(static_cast<float>(fr.translation(c)));
        }
      }
    }
    nlohmann::json samplers = nlohmann::json::array(), channels = nlohmann::json::array();
    const int input = b.addFloatAccessor(times, 1, true);
    auto channel = [&](int node, const char* path, const std::vector<float>& data, int comps) {
      samplers.push_back({{"input", input},
                          {"output", b.addFloatAccessor(data, comps, false)},
                          {"interpolation", "LINEAR"}});
      channels.push_back(
          {{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", path}}}});
    };
    if (T) channel(0, "weights", weights, 1);
    channel(jointNode(kHead), "rotation", headRot, 4);
    for (int e = 0; e < 2; ++e) {
      channel(jointNode(eyeJoint[e]), "rotation", eyeRot[e], 4);
      channel(jointNode(eyeJoint[e]), "translation", eyePos[e], 3);
      if (freeJoint[e] >= 0) {
        channel(jointNode(freeJoint[e]), "rotation", freeRot[e], 4);
        channel(jointNode(freeJoint[e]), "translation", freePos[e], 3);
      }
    }
    j["animations"].push_back(
        {{"name", std::filesystem::path(stream->source).stem().string()},
         {"samplers", samplers},
         {"channels", channels},
         {"extras",
          {{"source", std::filesystem::path(stream->source).filename().string()},
           {"fps", stream->fps},
           {"frames", F},
           {"maskedPolicy", stream->maskedPolicy}}}});
  }

  // extras.
  nlohmann::json sets = nlohmann::json::array();
  for (TargetSet s : options.sets) sets.push_back(targetSetName(s));
  if (options.quantize) {
    j["extensionsUsed"] = {"KHR_mesh_quantization"};
    j["extensionsRequired"] = {"KHR_mesh_quantization"};
  }
  j["asset"]["extras"] = {{"format", "talkinghead-gltf"},
                          {"version", 1},
                          {"units", manifestUnits(face)},
                          {"face", face.manifest.name},
                          {"sets", sets}};
  nlohmann::json mpeg4;
  mpeg4["fapu"] = {{"IRISD0", face.fapu.IRISD0}, {"ES0", face.fapu.ES0}, {"ENS0", face.fapu.ENS0},
                   {"MNS0", face.fapu.MNS0},     {"MW0", face.fapu.MW0}, {"AU", 1e-5}};
  nlohmann::json fps = nlohmann::json::array(), zones = nlohmann::json::array();
  for (const faps::FdpItem& item : face.fdp.items) {
    if (item.controlVertex >= 0 && item.controlVertex < V)
      fps.push_back({{"name", item.name},
                     {"vertex", item.controlVertex},
                     {"position", vec(rig.neutral.row(item.controlVertex).transpose())}});
    std::set<int> itemFaps;
    for (const faps::Influence& inf : item.influences) itemFaps.insert(inf.fap);
    zones.push_back({{"featurePoint", item.name},
                     {"vertices", item.indices.size()},
                     {"faps", std::vector<int>(itemFaps.begin(), itemFaps.end())}});
  }
  mpeg4["featurePoints"] = fps;
  // What reading the file back as a face needs (app/gltf_face.h): the FDP itself and the
  // landmarks, by face-mesh vertex index.
  mpeg4["vertexCount"] = V;
  mpeg4["fdpXml"] = faps::formatFdp(face.fdp);
  nlohmann::json marks = nlohmann::json::array();
  for (const calibrate::Landmark& l : face.landmarks.points) {
    nlohmann::json m = {{"name", l.name}};
    if (l.vertex >= 0)
      m["vertex"] = l.vertex;
    else
      m["position"] = vec(l.position);
    marks.push_back(m);
  }
  mpeg4["landmarks"] = {{"index_base", 0}, {"landmarks", marks}};
  mpeg4["zones"] = zones;
  mpeg4["headPivot"] = vec(rig.headPivot);
  mpeg4["leftEyePivot"] = vec(rig.leftEye.pivot);
  mpeg4["rightEyePivot"] = vec(rig.rightEye.pivot);
  nlohmann::json fapTargets = nlohmann::json::array();
  nlohmann::json bySet = nlohmann::json::object();
  for (size_t t = 0; t < T; ++t) {
    bySet[targets[t].set].push_back(targets[t].name);
    if (targets[t].set != "faps") continue;
    const int n = targets[t].fap;
    const double lo = rig.minValue[static_cast<size_t>(n - 1)],
                 hi = rig.maxValue[static_cast<size_t>(n - 1)];
    fapTargets.push_back(
        {{"target", targets[t].name},
         {"fap", n},
         {"name", std::string(faps::fapInfo(n).name)},
         {"reference", targets[t].reference},
         {"minWeight",
          std::isfinite(lo) ? nlohmann::json(lo / targets[t].reference) : nlohmann::json()},
         {"maxWeight",
          std::isfinite(hi) ? nlohmann::json(hi / targets[t].reference) : nlohmann::json()}});
  }
  mpeg4["fapTargets"] = fapTargets;
  const faps::EyeLookError yawErr = faps::arkitEyeLookError(faps::kArkitEyeYaw);
  mpeg4["eyeLook"] = {{"yawDeg", faps::kArkitEyeYaw * 180 / M_PI},
                      {"pitchDeg", faps::kArkitEyePitch * 180 / M_PI},
                      {"maxAngleErrorDeg", yawErr.angle * 180 / M_PI},
                      {"maxShortening", yawErr.shortening}};
  mpeg4["targetSets"] = bySet;
  j["scenes"][0]["extras"] = {{"mpeg4", mpeg4}};
  return b;
}

}  // namespace app
