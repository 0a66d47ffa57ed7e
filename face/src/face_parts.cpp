#include "face/face_parts.h"

#include <limits>
#include <set>

#include "common/error.h"
#include "common/json_file.h"
#include "common/mesh_graph.h"

namespace face {
namespace {

using th::InputError;

constexpr PartKind kPartKinds[] = {PartKind::Skin, PartKind::Eyeball, PartKind::Teeth,
                                   PartKind::Tongue, PartKind::Marker};
constexpr int kMaxVertices = std::numeric_limits<int>::max();

VertexKind vertexKindOf(PartKind k) {
  switch (k) {
    case PartKind::Skin:
      return VertexKind::OuterSkin;
    case PartKind::Eyeball:
      return VertexKind::Eyeball;
    case PartKind::Teeth:
      return VertexKind::Teeth;
    case PartKind::Tongue:
      return VertexKind::Tongue;
    case PartKind::Marker:
      break;
  }
  return VertexKind::Marker;
}

}  // namespace

const char* kindName(PartKind kind) {
  switch (kind) {
    case PartKind::Skin:
      return "skin";
    case PartKind::Eyeball:
      return "eyeball";
    case PartKind::Teeth:
      return "teeth";
    case PartKind::Tongue:
      return "tongue";
    case PartKind::Marker:
      break;
  }
  return "marker";
}

const char* kindName(VertexKind kind) {
  switch (kind) {
    case VertexKind::OuterSkin:
      return "outer_skin";
    case VertexKind::Cap:
      return "cap";
    case VertexKind::Cavity:
      return "cavity";
    case VertexKind::Eyeball:
      return kindName(PartKind::Eyeball);
    case VertexKind::Teeth:
      return kindName(PartKind::Teeth);
    case VertexKind::Tongue:
      return kindName(PartKind::Tongue);
    case VertexKind::Marker:
      break;
  }
  return kindName(PartKind::Marker);
}

FaceParts parseFaceParts(const nlohmann::json& manifest, const std::string& file) {
  FaceParts out;
  if (manifest.contains("parts") && !manifest["parts"].is_null()) {
    const nlohmann::json& list = manifest["parts"];
    if (!list.is_array()) throw InputError(file, 0, "expected an array of parts", "parts");
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string at = "parts[" + std::to_string(i) + "]";
      const nlohmann::json& p = list[i];
      FacePart part;
      part.name = th::requireString(th::requireField(p, "name", file, at), file, at + ".name");
      const std::string kind =
          th::requireString(th::requireField(p, "kind", file, at), file, at + ".kind");
      bool known = false;
      for (PartKind k : kPartKinds)
        if (kind == kindName(k)) part.kind = k, known = true;
      if (!known)
        throw InputError(
            file, 0, "unknown part kind '" + kind + "' (skin, eyeball, teeth, tongue or marker)",
            at + ".kind");
      part.firstVertex =
          static_cast<int>(th::requireIntegerInRange(th::requireField(p, "first_vertex", file, at),
                                                     0, kMaxVertices, file, at + ".first_vertex"));
      part.vertexCount =
          static_cast<int>(th::requireIntegerInRange(th::requireField(p, "vertex_count", file, at),
                                                     1, kMaxVertices, file, at + ".vertex_count"));
      for (const FacePart& other : out.parts)
        if (other.name == part.name)
          throw InputError(file, 0, "two parts are named '" + part.name + "'", at + ".name");
      out.parts.push_back(std::move(part));
    }
  }
  if (manifest.contains("regions") && !manifest["regions"].is_null()) {
    const nlohmann::json& list = manifest["regions"];
    if (!list.is_array()) throw InputError(file, 0, "expected an array of regions", "regions");
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string at = "regions[" + std::to_string(i) + "]";
      const nlohmann::json& r = list[i];
      SkinRegion region;
      region.name = th::requireString(th::requireField(r, "name", file, at), file, at + ".name");
      const std::string kind =
          th::requireString(th::requireField(r, "kind", file, at), file, at + ".kind");
      if (kind == "cap")
        region.kind = VertexKind::Cap;
      else if (kind == "cavity")
        region.kind = VertexKind::Cavity;
      else
        throw InputError(file, 0, "unknown region kind '" + kind + "' (cap or cavity)",
                         at + ".kind");
      const nlohmann::json& vs = th::requireField(r, "vertices", file, at);
      if (!vs.is_array()) throw InputError(file, 0, "expected an array", at + ".vertices");
      region.vertices.reserve(vs.size());
      for (size_t k = 0; k < vs.size(); ++k)
        region.vertices.push_back(static_cast<int>(th::requireIntegerInRange(
            vs[k], 0, kMaxVertices, file, at + ".vertices[" + std::to_string(k) + "]")));
      out.regions.push_back(std::move(region));
    }
  }
  return out;
}

void writeFaceParts(nlohmann::json& manifest, const FaceParts& parts) {
  if (!parts.parts.empty()) {
    nlohmann::json list = nlohmann::json::array();
    for (const FacePart& p : parts.parts)
      list.push_back({{"name", p.name},
                      {"kind", kindName(p.kind)},
                      {"first_vertex", p.firstVertex},
                      {"vertex_count", p.vertexCount}});
    manifest["parts"] = std::move(list);
  }
  if (!parts.regions.empty()) {
    nlohmann::json list = nlohmann::json::array();
    for (const SkinRegion& r : parts.regions)
      list.push_back({{"name", r.name}, {"kind", kindName(r.kind)}, {"vertices", r.vertices}});
    manifest["regions"] = std::move(list);
  }
}

void checkFaceParts(const FaceParts& parts, int vertexCount, const std::string& file) {
  if (parts.parts.empty() && !parts.regions.empty())
    throw InputError(file, 0, "regions without parts (regions lie in skin parts)", "regions");
  long long next = 0;
  for (size_t i = 0; i < parts.parts.size(); ++i) {
    const FacePart& p = parts.parts[i];
    if (p.firstVertex != next)
      throw InputError(file, 0,
                       "part '" + p.name + "' starts at vertex " + std::to_string(p.firstVertex) +
                           ", expected " + std::to_string(next) +
                           " (parts cover the vertices in order, without gaps)",
                       "parts[" + std::to_string(i) + "].first_vertex");
    next += p.vertexCount;
    if (next > vertexCount)
      throw InputError(
          file, 0,
          "part '" + p.name + "' ends past the mesh's " + std::to_string(vertexCount) + " vertices",
          "parts[" + std::to_string(i) + "].vertex_count");
  }
  if (!parts.parts.empty() && next != vertexCount)
    throw InputError(file, 0,
                     "the parts cover " + std::to_string(next) + " of the mesh's " +
                         std::to_string(vertexCount) + " vertices",
                     "parts");
  const std::vector<VertexKind> kinds = vertexKinds({parts.parts, {}}, vertexCount);
  std::set<int> seen;
  for (size_t i = 0; i < parts.regions.size(); ++i) {
    const SkinRegion& r = parts.regions[i];
    for (size_t k = 0; k < r.vertices.size(); ++k) {
      const int v = r.vertices[k];
      const std::string at =
          "regions[" + std::to_string(i) + "].vertices[" + std::to_string(k) + "]";
      if (v >= vertexCount)
        throw InputError(file, 0,
                         "vertex " + std::to_string(v) + " is out of range (the mesh has " +
                             std::to_string(vertexCount) + ")",
                         at);
      if (k > 0 && v <= r.vertices[k - 1])
        throw InputError(file, 0, "vertices must be ascending", at);
      if (kinds[static_cast<size_t>(v)] != VertexKind::OuterSkin)
        throw InputError(file, 0, "vertex " + std::to_string(v) + " is not in a skin part", at);
      if (!seen.insert(v).second)
        throw InputError(file, 0, "vertex " + std::to_string(v) + " is in two regions", at);
    }
  }
}

std::vector<VertexKind> vertexKinds(const FaceParts& parts, int vertexCount) {
  std::vector<VertexKind> kinds(static_cast<size_t>(vertexCount), VertexKind::OuterSkin);
  for (const FacePart& p : parts.parts)
    for (int v = p.firstVertex; v < p.firstVertex + p.vertexCount && v < vertexCount; ++v)
      kinds[static_cast<size_t>(v)] = vertexKindOf(p.kind);
  for (const SkinRegion& r : parts.regions)
    for (int v : r.vertices)
      if (v >= 0 && v < vertexCount) kinds[static_cast<size_t>(v)] = r.kind;
  return kinds;
}

namespace {
std::vector<bool> regionMask(const FaceParts& parts, int vertexCount, VertexKind kind) {
  std::vector<bool> mask;
  for (const SkinRegion& r : parts.regions) {
    if (r.kind != kind) continue;
    mask.resize(static_cast<size_t>(vertexCount), false);
    for (int v : r.vertices)
      if (v >= 0 && v < vertexCount) mask[static_cast<size_t>(v)] = true;
  }
  return mask;
}
}  // namespace

std::vector<bool> cavityMask(const FaceParts& parts, int vertexCount) {
  return regionMask(parts, vertexCount, VertexKind::Cavity);
}

std::vector<bool> capMask(const FaceParts& parts, int vertexCount) {
  return regionMask(parts, vertexCount, VertexKind::Cap);
}

th::Mesh trianglesOfKind(const th::Mesh& mesh, const std::vector<VertexKind>& kinds,
                         VertexKind kind) {
  std::vector<int> keep, index(static_cast<size_t>(mesh.vertexCount()), -1);
  int used = 0;
  for (int f = 0; f < mesh.faceCount(); ++f) {
    bool all = true;
    for (int c = 0; c < 3; ++c) all = all && kinds[static_cast<size_t>(mesh.F(f, c))] == kind;
    if (!all) continue;
    keep.push_back(f);
    for (int c = 0; c < 3; ++c)
      if (index[static_cast<size_t>(mesh.F(f, c))] < 0)
        index[static_cast<size_t>(mesh.F(f, c))] = used++;
  }
  th::Mesh out;
  out.V.resize(used, 3);
  for (int v = 0; v < mesh.vertexCount(); ++v)
    if (index[static_cast<size_t>(v)] >= 0)
      out.V.row(index[static_cast<size_t>(v)]) = mesh.V.row(v);
  out.F.resize(static_cast<Eigen::Index>(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i)
    for (int c = 0; c < 3; ++c)
      out.F(static_cast<Eigen::Index>(i), c) = index[static_cast<size_t>(mesh.F(keep[i], c))];
  return out;
}

DerivedParts partsFromFeaturePoints(const th::Mesh& mesh,
                                    const std::map<std::string, int>& featurePointVertex) {
  struct Tag {
    const char* fp;
    const char* name;
    PartKind kind;
  };
  static const Tag kTags[] = {
      {"3.5", "left_eye", PartKind::Eyeball},   {"3.6", "right_eye", PartKind::Eyeball},
      {"9.8", "upper_teeth", PartKind::Teeth},  {"9.10", "upper_teeth", PartKind::Teeth},
      {"9.9", "lower_teeth", PartKind::Teeth},  {"9.11", "lower_teeth", PartKind::Teeth},
      {"6.1", "tongue", PartKind::Tongue},      {"6.2", "tongue", PartKind::Tongue},
      {"6.3", "tongue", PartKind::Tongue},      {"6.4", "tongue", PartKind::Tongue},
      {"7.1", "spine_marker", PartKind::Marker}};
  DerivedParts out;
  const Eigen::Index n = mesh.V.rows();
  if (n == 0) return out;
  const std::vector<int> component = th::componentLabels(mesh.F, n);
  std::map<int, int> size;  // component → vertices
  for (int c : component) ++size[c];
  int largest = component[0];
  for (const auto& [c, k] : size)
    if (k > size[largest]) largest = c;
  // Component → the tag it carries.
  std::map<int, const Tag*> tagOf;
  for (const Tag& t : kTags) {
    const auto it = featurePointVertex.find(t.fp);
    if (it == featurePointVertex.end() || it->second < 0 || it->second >= n) continue;
    const int c = component[static_cast<size_t>(it->second)];
    if (c == largest) {
      out.notes.push_back(std::string("FP ") + t.fp + " lies on the main surface: no separate " +
                          kindName(t.kind) + " part");
      continue;
    }
    const auto [at, added] = tagOf.emplace(c, &t);
    if (!added && std::string(at->second->name) != t.name) {
      out.notes.push_back(std::string("FP ") + at->second->fp + " (" + at->second->name +
                          ") and FP " + t.fp + " (" + t.name +
                          ") lie on one component: no parts written");
      out.parts = {};
      return out;
    }
  }
  // Runs of vertices of one part, in vertex order; a tagged part must be one run.
  const auto nameAt = [&](Eigen::Index v) -> const Tag* {
    const auto it = tagOf.find(component[static_cast<size_t>(v)]);
    return it == tagOf.end() ? nullptr : it->second;
  };
  std::map<std::string, int> runs;
  int skinRuns = 0;
  for (Eigen::Index v = 0; v < n;) {
    const Tag* t = nameAt(v);
    Eigen::Index end = v + 1;
    while (end < n &&
           (nameAt(end) == t || (t && nameAt(end) && std::string(nameAt(end)->name) == t->name)))
      ++end;
    FacePart p;
    p.firstVertex = static_cast<int>(v);
    p.vertexCount = static_cast<int>(end - v);
    if (t) {
      p.name = t->name;
      p.kind = t->kind;
      if (++runs[p.name] > 1) {
        out.notes.push_back("the " + p.name +
                            "'s vertices are not one contiguous range (vertex order is kept): "
                            "no parts written");
        out.parts = {};
        return out;
      }
    } else {
      p.name = skinRuns == 0 ? "skin" : "skin_" + std::to_string(skinRuns + 1);
      ++skinRuns;
    }
    out.parts.parts.push_back(std::move(p));
    v = end;
  }
  if (tagOf.empty()) out.parts = {};  // all skin: the same as no parts
  return out;
}

}  // namespace face
