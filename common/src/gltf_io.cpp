#include "common/gltf_io.h"

// tinygltf parses the JSON and GLB chunks and decodes data: URIs; everything this reader takes
// from the model (accessor ranges, indices, node graph) is checked here again. Its image
// decoding is compiled out: only geometry is read.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/folder_guard.h"
#include "common/json_file.h"
#include "common/obj_io.h"

namespace th {
namespace {

// Far more than any head (8.4M vertices, 16.8M triangles, ~1 GB at the peak); they keep a small
// file of many nodes instancing one mesh, or of long strips, from asking for unbounded memory.
constexpr size_t kMaxVertices = size_t{1} << 23;
constexpr size_t kMaxFaces = size_t{1} << 24;

struct Context {
  const tinygltf::Model& model;
  const std::string& file;
  [[noreturn]] void fail(const std::string& message, const std::string& field) const {
    throw InputError(file, 0, message, field);
  }
};

// A checked view of one accessor's elements in its buffer (glTF 2.0 §3.6.2).
struct AccessorView {
  const unsigned char* base = nullptr;
  size_t stride = 0, count = 0;
  int componentType = 0, components = 0;
  bool normalized = false;

  double component(size_t element, int k) const {
    const unsigned char* p = base + element * stride;
    switch (componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p + 4 * k, 4);
        return f;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        const double v = p[k];
        return normalized ? v / 255.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t s;
        std::memcpy(&s, p + 2 * k, 2);
        return normalized ? s / 65535.0 : s;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        std::uint32_t u;
        std::memcpy(&u, p + 4 * k, 4);
        return u;
      }
      default:
        return std::numeric_limits<double>::quiet_NaN();  // rejected by the callers' checks
    }
  }
};

AccessorView accessorView(const Context& c, int index, const std::string& use,
                          const std::vector<int>& componentTypes, int type) {
  const std::string field = "accessors[" + std::to_string(index) + "]";
  if (index < 0 || static_cast<size_t>(index) >= c.model.accessors.size())
    c.fail(use + " refers to accessor " + std::to_string(index) + ", which does not exist", use);
  const tinygltf::Accessor& a = c.model.accessors[static_cast<size_t>(index)];
  if (a.sparse.isSparse) c.fail("sparse accessors are not supported", field + ".sparse");
  if (a.type != type) c.fail("wrong element type for " + use, field + ".type");
  if (std::find(componentTypes.begin(), componentTypes.end(), a.componentType) ==
      componentTypes.end())
    c.fail("unsupported component type " + std::to_string(a.componentType) + " for " + use,
           field + ".componentType");
  AccessorView v;
  v.componentType = a.componentType;
  v.components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  v.normalized = a.normalized;
  v.count = a.count;
  if (a.count == 0) return v;
  if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= c.model.bufferViews.size())
    c.fail("accessor has no valid bufferView", field + ".bufferView");
  const tinygltf::BufferView& bv = c.model.bufferViews[static_cast<size_t>(a.bufferView)];
  const std::string viewField = "bufferViews[" + std::to_string(a.bufferView) + "]";
  if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= c.model.buffers.size())
    c.fail("buffer view refers to a buffer that does not exist", viewField + ".buffer");
  const std::vector<unsigned char>& data = c.model.buffers[static_cast<size_t>(bv.buffer)].data;
  if (bv.byteLength > data.size() || bv.byteOffset > data.size() - bv.byteLength)
    c.fail("buffer view extends past the end of its buffer (" + std::to_string(data.size()) +
               " bytes)",
           viewField);
  const size_t element = static_cast<size_t>(
      tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType)) *
      v.components);
  v.stride = bv.byteStride != 0 ? bv.byteStride : element;
  if (v.stride < element) c.fail("byteStride is smaller than one element", viewField);
  // Element count−1 at the stride plus one element, from the accessor's offset, within the view
  // (each step checked so that no product or sum overflows).
  if (a.byteOffset > bv.byteLength || element > bv.byteLength - a.byteOffset ||
      (a.count - 1) > (bv.byteLength - a.byteOffset - element) / v.stride)
    c.fail("accessor extends past the end of its buffer view", field);
  v.base = data.data() + bv.byteOffset + a.byteOffset;
  return v;
}

Eigen::Matrix4d localTransform(const Context& c, const tinygltf::Node& n,
                               const std::string& field) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  auto finite = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16 || !finite(n.matrix))
      c.fail("matrix must be 16 finite numbers", field + ".matrix");
    for (int k = 0; k < 16; ++k) m(k % 4, k / 4) = n.matrix[static_cast<size_t>(k)];  // columns
    return m;
  }
  if ((!n.translation.empty() && (n.translation.size() != 3 || !finite(n.translation))) ||
      (!n.scale.empty() && (n.scale.size() != 3 || !finite(n.scale))) ||
      (!n.rotation.empty() && (n.rotation.size() != 4 || !finite(n.rotation))))
    c.fail("translation, rotation and scale must be finite 3-, 4- and 3-vectors", field);
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (!n.translation.empty()) t.translate(Eigen::Vector3d(n.translation.data()));
  if (!n.rotation.empty()) {
    Eigen::Quaterniond q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // x y z w
    if (!(q.norm() > 0)) c.fail("rotation is a zero quaternion", field + ".rotation");
    t.rotate(q.normalized());
  }
  if (!n.scale.empty()) t.scale(Eigen::Vector3d(n.scale.data()));
  return t.matrix();
}

class MeshBuilder {
 public:
  MeshBuilder(const Context& c, GltfReadStats& stats) : c_(c), stats_(stats) {}

  void addMesh(int meshIndex, const Eigen::Matrix4d& world, const std::string& use) {
    if (meshIndex < 0 || static_cast<size_t>(meshIndex) >= c_.model.meshes.size())
      c_.fail("refers to mesh " + std::to_string(meshIndex) + ", which does not exist", use);
    const tinygltf::Mesh& mesh = c_.model.meshes[static_cast<size_t>(meshIndex)];
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
      addPrimitive(
          mesh.primitives[p], world,
          "meshes[" + std::to_string(meshIndex) + "].primitives[" + std::to_string(p) + "]");
  }

  Mesh finish() {
    if (faces_.empty())
      c_.fail("no triangles: the file has no triangle primitive with faces", "meshes");
    Mesh m;
    m.V.resize(static_cast<Eigen::Index>(positions_.size()), 3);
    for (size_t i = 0; i < positions_.size(); ++i)
      m.V.row(static_cast<Eigen::Index>(i)) = positions_[i];
    m.F.resize(static_cast<Eigen::Index>(faces_.size()), 3);
    for (size_t i = 0; i < faces_.size(); ++i)
      m.F.row(static_cast<Eigen::Index>(i)) << faces_[i][0], faces_[i][1], faces_[i][2];
    if (!stats_.uvsDropped && uvs_.size() == positions_.size()) {
      m.UV.resize(static_cast<Eigen::Index>(uvs_.size()), 2);
      for (size_t i = 0; i < uvs_.size(); ++i) m.UV.row(static_cast<Eigen::Index>(i)) = uvs_[i];
      m.FUV = m.F;
    }
    return m;
  }

 private:
  void addPrimitive(const tinygltf::Primitive& prim, const Eigen::Matrix4d& world,
                    const std::string& field) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      if (mode < 0 || mode > TINYGLTF_MODE_TRIANGLE_FAN)
        c_.fail("unknown primitive mode " + std::to_string(prim.mode), field + ".mode");
      ++stats_.primitivesSkipped;
      return;
    }
    const auto position = prim.attributes.find("POSITION");
    if (position == prim.attributes.end())
      c_.fail("triangle primitive without POSITION", field + ".attributes");
    const AccessorView pv = accessorView(c_, position->second, field + ".attributes.POSITION",
                                         {TINYGLTF_COMPONENT_TYPE_FLOAT}, TINYGLTF_TYPE_VEC3);
    if (pv.count > kMaxVertices - positions_.size())
      c_.fail("more than " + std::to_string(kMaxVertices) + " vertices", field);
    const size_t first = positions_.size();
    for (size_t i = 0; i < pv.count; ++i) {
      const Eigen::Vector4d p(pv.component(i, 0), pv.component(i, 1), pv.component(i, 2), 1.0);
      const Eigen::Vector3d q = (world * p).head<3>();
      if (!q.allFinite())
        c_.fail("vertex " + std::to_string(i) + " is not finite", field + ".attributes.POSITION");
      if (q.cwiseAbs().maxCoeff() > kMaxCoordinate)
        c_.fail("vertex " + std::to_string(i) +
                    " lies beyond ±1e12 after its node transforms (a node scale or position out "
                    "of range)",
                field + ".attributes.POSITION");
      positions_.push_back(q.transpose());
    }
    const auto texcoord = prim.attributes.find("TEXCOORD_0");
    if (texcoord == prim.attributes.end()) {
      stats_.uvsDropped = true;
      uvs_.clear();
    } else if (!stats_.uvsDropped) {
      const AccessorView tv =
          accessorView(c_, texcoord->second, field + ".attributes.TEXCOORD_0",
                       {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                        TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                       TINYGLTF_TYPE_VEC2);
      if (tv.count != pv.count)
        c_.fail("TEXCOORD_0 and POSITION have different counts", field + ".attributes");
      if (tv.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !tv.normalized)
        c_.fail("integer TEXCOORD_0 must be normalized", field + ".attributes.TEXCOORD_0");
      for (size_t i = 0; i < tv.count; ++i) {
        const Eigen::RowVector2d uv(tv.component(i, 0), 1.0 - tv.component(i, 1));
        if (!uv.allFinite())
          c_.fail("texture coordinate " + std::to_string(i) + " is not finite",
                  field + ".attributes.TEXCOORD_0");
        uvs_.push_back(uv);
      }
    }
    // Corner indices, local to this primitive.
    std::vector<std::uint32_t> corners;
    if (prim.indices >= 0) {
      const AccessorView iv = accessorView(
          c_, prim.indices, field + ".indices",
          {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
           TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
          TINYGLTF_TYPE_SCALAR);
      corners.resize(iv.count);
      for (size_t i = 0; i < iv.count; ++i) {
        const double v = iv.component(i, 0);
        if (!(v >= 0 && v < static_cast<double>(pv.count)))
          c_.fail("index " + std::to_string(i) + " (" + std::to_string(static_cast<long long>(v)) +
                      ") is out of range for " + std::to_string(pv.count) + " vertices",
                  field + ".indices");
        corners[i] = static_cast<std::uint32_t>(v);
      }
    } else {
      corners.resize(pv.count);
      for (size_t i = 0; i < pv.count; ++i) corners[i] = static_cast<std::uint32_t>(i);
    }
    const size_t triangles = mode == TINYGLTF_MODE_TRIANGLES ? corners.size() / 3
                             : corners.size() >= 3           ? corners.size() - 2
                                                             : 0;
    if (triangles > kMaxFaces - faces_.size())
      c_.fail("more than " + std::to_string(kMaxFaces) + " triangles", field);
    // A mirroring transform reverses the winding (glTF 2.0 §3.7.4); keep faces counter-clockwise.
    const bool mirrored = world.topLeftCorner<3, 3>().determinant() < 0;
    auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      if (a == b || b == c || a == c) {
        ++stats_.degenerateFacesDropped;
        return;
      }
      if (mirrored) std::swap(b, c);
      faces_.push_back(
          {static_cast<int>(first + a), static_cast<int>(first + b), static_cast<int>(first + c)});
    };
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (corners.size() % 3 != 0)
        c_.fail("triangle list with " + std::to_string(corners.size()) +
                    " corners (not a multiple of 3)",
                field + (prim.indices >= 0 ? ".indices" : ".attributes.POSITION"));
      for (size_t i = 0; i + 2 < corners.size(); i += 3)
        emit(corners[i], corners[i + 1], corners[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 0; i + 2 < corners.size(); ++i)
        if (i % 2 == 0)
          emit(corners[i], corners[i + 1], corners[i + 2]);
        else
          emit(corners[i + 1], corners[i], corners[i + 2]);
    } else {
      for (size_t i = 1; i + 1 < corners.size(); ++i) emit(corners[0], corners[i], corners[i + 1]);
    }
    ++stats_.primitivesRead;
  }

  const Context& c_;
  GltfReadStats& stats_;
  std::vector<Eigen::RowVector3d> positions_;
  std::vector<Eigen::RowVector2d> uvs_;
  std::vector<std::array<int, 3>> faces_;
};

// The default scene's node trees, depth first with an explicit stack (a long chain of nodes
// must not exhaust the call stack); a node reached twice (a cycle, or two parents) is an error.
void addNodes(const Context& c, const std::vector<int>& roots, const std::string& rootsField,
              MeshBuilder& builder) {
  const tinygltf::Model& model = c.model;
  std::vector<char> visited(model.nodes.size(), 0);
  struct Pending {
    int node;
    Eigen::Matrix4d parent;
    std::string from;
  };
  std::vector<Pending> stack;
  for (size_t r = roots.size(); r-- > 0;)
    stack.push_back(
        {roots[r], Eigen::Matrix4d::Identity(), rootsField + "[" + std::to_string(r) + "]"});
  while (!stack.empty()) {
    const Pending p = std::move(stack.back());
    stack.pop_back();
    if (p.node < 0 || static_cast<size_t>(p.node) >= model.nodes.size())
      c.fail("refers to node " + std::to_string(p.node) + ", which does not exist", p.from);
    if (visited[static_cast<size_t>(p.node)])
      c.fail("node " + std::to_string(p.node) +
                 " is reached twice (a cycle, or a node with two parents)",
             p.from);
    visited[static_cast<size_t>(p.node)] = 1;
    const tinygltf::Node& n = model.nodes[static_cast<size_t>(p.node)];
    const std::string field = "nodes[" + std::to_string(p.node) + "]";
    const Eigen::Matrix4d world = p.parent * localTransform(c, n, field);
    if (n.mesh >= 0) builder.addMesh(n.mesh, world, field + ".mesh");
    for (size_t k = n.children.size(); k-- > 0;)
      stack.push_back({n.children[k], world, field + ".children[" + std::to_string(k) + "]"});
  }
}

// Side-car buffers: regular files only (not devices or FIFOs), at most 1 GiB, inside the glTF's
// own folder (after resolving "..", symlinks included: a URI "../../etc/passwd" is refused
// before anything of it is read, size included), and none at all when the caller gave no base
// folder (parseGltf on bytes from elsewhere).
struct FileAccess {
  std::filesystem::path base;  // canonical; empty: no file may be read
  std::string refused;         // the last side-car path refused as lying outside `base`
  bool inside(const std::string& path) const { return liesInside(path, base); }
};
bool sideCarExists(const std::string& path, void* user) {
  auto* access = static_cast<FileAccess*>(user);
  std::error_code ec;
  if (!access->inside(path)) {
    // (tinygltf also tries the current folder: a missing buffer stays "File not found".)
    if (!access->base.empty() && std::filesystem::exists(path, ec)) access->refused = path;
    return false;
  }
  return std::filesystem::is_regular_file(path, ec);
}
std::string sideCarPath(const std::string& path, void*) {
  return path;
}
bool readSideCar(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                 void* user) {
  std::error_code ec;
  if (!static_cast<FileAccess*>(user)->inside(path)) {
    if (err) *err += "buffer file '" + path + "' lies outside the glTF's folder (not read)";
    return false;
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    if (err) *err += "buffer file '" + path + "' is not a regular file here";
    return false;
  }
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec || size > (std::uintmax_t{1} << 30)) {
    if (err) *err += "buffer file '" + path + "' is larger than 1 GiB or unreadable";
    return false;
  }
  try {
    const std::string bytes = readWholeFile(path);
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const std::exception& e) {
    if (err) *err += e.what();
    return false;
  }
}
bool refuseWrite(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
  return false;
}

// Images are never decoded here; their encoded bytes are kept when asked for (user data: a
// vector of one string per image), for image_file.h to decode with its own size checks.
bool keepImageBytes(tinygltf::Image*, const int index, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void* user) {
  if (user && index >= 0 && bytes && size > 0) {
    auto& images = *static_cast<std::vector<std::string>*>(user);
    if (images.size() <= static_cast<size_t>(index)) images.resize(static_cast<size_t>(index) + 1);
    images[static_cast<size_t>(index)].assign(reinterpret_cast<const char*>(bytes),
                                              static_cast<size_t>(size));
  }
  return true;
}

// The one base colour image of every triangle primitive, or -1 when none has one.
int baseColourImageIndex(const tinygltf::Model& model, const std::string& name) {
  int found = -2;  // -2: no triangle primitive seen yet
  std::string firstField;
  for (size_t m = 0; m < model.meshes.size(); ++m)
    for (size_t p = 0; p < model.meshes[m].primitives.size(); ++p) {
      const tinygltf::Primitive& prim = model.meshes[m].primitives[p];
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          prim.mode != TINYGLTF_MODE_TRIANGLE_FAN && prim.mode != -1)
        continue;
      int image = -1;
      const std::string field =
          "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "].material";
      if (prim.material >= 0 && static_cast<size_t>(prim.material) < model.materials.size()) {
        const auto& tex = model.materials[static_cast<size_t>(prim.material)]
                              .pbrMetallicRoughness.baseColorTexture;
        if (tex.index >= 0) {
          if (static_cast<size_t>(tex.index) >= model.textures.size())
            throw InputError(name, 0, "baseColorTexture names a missing texture", field);
          if (tex.texCoord != 0)
            throw InputError(name, 0,
                             "the base colour texture uses TEXCOORD_" +
                                 std::to_string(tex.texCoord) + " (only TEXCOORD_0 is read)",
                             field);
          image = model.textures[static_cast<size_t>(tex.index)].source;
          if (image < 0 || static_cast<size_t>(image) >= model.images.size())
            throw InputError(name, 0, "the base colour texture has no image", field);
        }
      }
      if (found == -2) {
        found = image;
        firstField = field;
      } else if (found != image) {
        throw InputError(name, 0,
                         "a texture for only some faces: this primitive's base colour differs "
                         "from " +
                             firstField + "'s (one texture must colour every triangle)",
                         field);
      }
    }
  return found < 0 ? -1 : found;
}

}  // namespace

Mesh parseGltf(std::string_view bytes, const std::string& name,
               const std::filesystem::path& baseDir, GltfReadStats* statsOut,
               std::string* baseColourImage) {
  if (bytes.size() > std::numeric_limits<unsigned int>::max())
    throw InputError(name, 0, "file is too large for a glTF reader (over 4 GiB)");
  const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
  // The JSON (all of a .gltf, a .glb's first chunk) is checked for nesting before tinygltf's
  // recursive parser sees it: 20 000 nested '[' in "extras" overflowed its stack.
  std::string_view json = bytes;
  if (binary && bytes.size() >= 20) {
    std::uint32_t chunkLength = 0;
    std::memcpy(&chunkLength, bytes.data() + 12, 4);
    json = bytes.substr(20, std::min<size_t>(chunkLength, bytes.size() - 20));
  } else if (binary) {
    json = {};
  }
  if (const int depth = jsonNestingDepth(json); depth > kMaxJsonDepth)
    throw InputError(name, 0,
                     "not a valid glTF 2.0 file: JSON nested " + std::to_string(depth) +
                         " levels deep (at most " + std::to_string(kMaxJsonDepth) + ")");
  tinygltf::TinyGLTF loader;
  std::vector<std::string> images;
  loader.SetImageLoader(keepImageBytes, baseColourImage ? &images : nullptr);
  FileAccess access;
  if (!baseDir.empty()) {
    access.base = guardedFolder(baseDir);
  }
  loader.SetFsCallbacks({sideCarExists, sideCarPath, readSideCar, refuseWrite, &access});
  tinygltf::Model model;
  std::string err, warn;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const auto length = static_cast<unsigned int>(bytes.size());
  const bool ok =
      binary
          ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, length, baseDir.string())
          : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), length, baseDir.string());
  if (!ok && !access.refused.empty())
    throw InputError(name, 0,
                     "buffer file '" + access.refused +
                         "' lies outside the glTF's folder (only files beside it are read)",
                     "buffers");
  if (!ok) {
    while (!err.empty() && std::isspace(static_cast<unsigned char>(err.back()))) err.pop_back();
    throw InputError(name, 0,
                     std::string("not a valid glTF 2.0 ") + (binary ? "binary (.glb)" : "file") +
                         (err.empty() ? "" : ": " + err));
  }
  GltfReadStats stats;
  const Context c{model, name};
  MeshBuilder builder(c, stats);
  if (!model.scenes.empty()) {
    const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (static_cast<size_t>(scene) >= model.scenes.size())
      c.fail("default scene " + std::to_string(scene) + " does not exist", "scene");
    addNodes(c, model.scenes[static_cast<size_t>(scene)].nodes,
             "scenes[" + std::to_string(scene) + "].nodes", builder);
  } else if (!model.nodes.empty()) {
    // No scene: every node nobody lists as a child is a root.
    std::vector<char> isChild(model.nodes.size(), 0);
    for (const tinygltf::Node& n : model.nodes)
      for (int child : n.children)
        if (child >= 0 && static_cast<size_t>(child) < model.nodes.size())
          isChild[static_cast<size_t>(child)] = 1;
    std::vector<int> roots;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!isChild[i]) roots.push_back(static_cast<int>(i));
    if (roots.empty()) c.fail("every node is some node's child (a cycle)", "nodes");
    addNodes(c, roots, "nodes", builder);
  } else {
    for (size_t m = 0; m < model.meshes.size(); ++m)
      builder.addMesh(static_cast<int>(m), Eigen::Matrix4d::Identity(), "meshes");
  }
  Mesh mesh = builder.finish();
  if (statsOut) *statsOut = stats;
  if (baseColourImage) {
    baseColourImage->clear();
    if (const int image = baseColourImageIndex(model, name); image >= 0) {
      if (static_cast<size_t>(image) >= images.size() || images[static_cast<size_t>(image)].empty())
        throw InputError(name, 0, "the base colour image could not be read",
                         "images[" + std::to_string(image) + "]");
      if (stats.uvsDropped)
        throw InputError(name, 0, "a base colour texture but TEXCOORD_0 on only some primitives",
                         "meshes");
      *baseColourImage = std::move(images[static_cast<size_t>(image)]);
    }
  }
  return mesh;
}

Mesh readGltf(const std::filesystem::path& path, GltfReadStats* stats,
              std::string* baseColourImage) {
  // "head.gltf" has an empty parent: its side-car buffers lie in the current folder.
  const std::filesystem::path base = path.parent_path().empty() ? "." : path.parent_path();
  return parseGltf(readWholeFile(path), path.string(), base, stats, baseColourImage);
}

Mesh readMesh(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (ext == ".obj") return readObj(path);
  if (ext == ".gltf" || ext == ".glb") return readGltf(path);
  throw InputError(path.string(), 0,
                   "unknown mesh format '" + ext + "' (expected .obj, .gltf or .glb)");
}

}  // namespace th
