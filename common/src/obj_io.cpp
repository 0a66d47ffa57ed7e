#include "common/obj_io.h"

#include <array>
#include <charconv>
#include <cmath>
#include <vector>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/folder_guard.h"
#include "common/text_lines.h"

namespace th {
namespace {

struct Corner {
  int v = -1;
  int vt = -1;
};

int resolveIndex(std::string_view token, int count, const std::string& name, int line,
                 const char* what) {
  auto value = parseInteger(token);
  if (!value)
    throw InputError(name, line,
                     "bad " + std::string(what) + " index '" + std::string(token) + "'");
  long long idx = *value;
  if (idx == 0)
    throw InputError(name, line, std::string(what) + " index 0 (OBJ indices are 1-based)");
  long long resolved = idx > 0 ? idx - 1 : count + idx;
  if (resolved < 0 || resolved >= count)
    throw InputError(name, line,
                     std::string(what) + " index " + std::to_string(idx) + " out of range (have " +
                         std::to_string(count) + ")");
  return static_cast<int>(resolved);
}

}  // namespace

Mesh parseObj(std::string_view text, const std::string& name, ObjReadStats* stats,
              MatX3d* vertexColours) {
  ObjReadStats local;
  std::vector<std::array<double, 3>> positions, colours;
  bool everyVertexColoured = true;
  std::vector<std::array<double, 2>> uvs;
  std::vector<std::array<int, 3>> faces, faceUVs;
  bool anyFaceWithoutUV = false;
  Mesh mesh;
  for (const TextLine& line : splitLines(text)) {
    std::string_view body = line.text;
    if (auto hash = body.find('#'); hash != std::string_view::npos) body = body.substr(0, hash);
    auto tokens = splitTokens(body);
    if (tokens.empty()) continue;
    const std::string_view kw = tokens[0];
    if (kw == "v") {
      if (tokens.size() < 4) throw InputError(name, line.number, "vertex needs 3 coordinates");
      std::array<double, 3> p{};
      for (int k = 0; k < 3; ++k) {
        auto value = parseFiniteDouble(tokens[1 + k]);
        if (!value)
          throw InputError(name, line.number,
                           "bad vertex coordinate '" + std::string(tokens[1 + k]) + "'");
        if (std::fabs(*value) > kMaxCoordinate)
          throw InputError(name, line.number,
                           "vertex coordinate '" + std::string(tokens[1 + k]) +
                               "' is out of range (|x| ≤ 1e12)");
        p[k] = *value;
      }
      positions.push_back(p);
      if (vertexColours && everyVertexColoured) {
        std::array<double, 3> c{};
        everyVertexColoured = tokens.size() == 7;
        for (int k = 0; k < 3 && everyVertexColoured; ++k) {
          const auto value = parseFiniteDouble(tokens[4 + static_cast<size_t>(k)]);
          if (!value)
            throw InputError(
                name, line.number,
                "bad vertex colour '" + std::string(tokens[4 + static_cast<size_t>(k)]) + "'");
          c[static_cast<size_t>(k)] = *value;
        }
        if (everyVertexColoured) colours.push_back(c);
      }
    } else if (kw == "vt") {
      if (tokens.size() < 3) throw InputError(name, line.number, "texture coordinate needs u v");
      std::array<double, 2> t{};
      for (int k = 0; k < 2; ++k) {
        auto value = parseFiniteDouble(tokens[1 + k]);
        if (!value)
          throw InputError(name, line.number,
                           "bad texture coordinate '" + std::string(tokens[1 + k]) + "'");
        t[k] = *value;
      }
      uvs.push_back(t);
    } else if (kw == "f") {
      if (tokens.size() < 4) throw InputError(name, line.number, "face needs at least 3 corners");
      std::vector<Corner> corners;
      for (size_t k = 1; k < tokens.size(); ++k) {
        std::string_view tok = tokens[k];
        Corner c;
        size_t s1 = tok.find('/');
        c.v = resolveIndex(tok.substr(0, s1), static_cast<int>(positions.size()), name, line.number,
                           "vertex");
        if (s1 != std::string_view::npos) {
          std::string_view rest = tok.substr(s1 + 1);
          size_t s2 = rest.find('/');
          std::string_view vt = rest.substr(0, s2);
          if (!vt.empty())
            c.vt = resolveIndex(vt, static_cast<int>(uvs.size()), name, line.number, "texture");
        }
        corners.push_back(c);
      }
      if (corners.size() > 3) local.polygonsTriangulated++;
      for (size_t k = 1; k + 1 < corners.size(); ++k) {
        const Corner &a = corners[0], &b = corners[k], &c = corners[k + 1];
        if (a.v == b.v || b.v == c.v || a.v == c.v) {
          local.degenerateFacesDropped++;
          continue;
        }
        faces.push_back({a.v, b.v, c.v});
        if (a.vt >= 0 && b.vt >= 0 && c.vt >= 0) {
          faceUVs.push_back({a.vt, b.vt, c.vt});
          local.facesWithTexCoords++;
        } else
          anyFaceWithoutUV = true;
      }
    } else if (kw == "mtllib") {
      if (tokens.size() >= 2 && mesh.materialLibrary.empty())
        mesh.materialLibrary = std::string(tokens[1]);
    } else if (kw == "usemtl") {
      if (tokens.size() >= 2 && mesh.materialName.empty())
        mesh.materialName = std::string(tokens[1]);
    }
    // vn, o, g, s, l, p and unknown statements carry nothing the pipeline needs.
  }
  if (positions.empty()) throw InputError(name, 0, "no vertices (not an OBJ mesh?)");
  if (faces.empty() && local.degenerateFacesDropped > 0)
    throw InputError(name, 0,
                     "no usable faces: all " + std::to_string(local.degenerateFacesDropped) +
                         " triangles are degenerate (a corner repeated)");
  if (faces.empty()) throw InputError(name, 0, "no faces (not a triangle mesh?)");

  mesh.V.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (size_t i = 0; i < positions.size(); ++i)
    for (int k = 0; k < 3; ++k) mesh.V(static_cast<Eigen::Index>(i), k) = positions[i][k];
  mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) mesh.F(static_cast<Eigen::Index>(i), k) = faces[i][k];
  if (!anyFaceWithoutUV && !uvs.empty()) {
    mesh.UV.resize(static_cast<Eigen::Index>(uvs.size()), 2);
    for (size_t i = 0; i < uvs.size(); ++i)
      for (int k = 0; k < 2; ++k) mesh.UV(static_cast<Eigen::Index>(i), k) = uvs[i][k];
    mesh.FUV.resize(static_cast<Eigen::Index>(faceUVs.size()), 3);
    for (size_t i = 0; i < faceUVs.size(); ++i)
      for (int k = 0; k < 3; ++k) mesh.FUV(static_cast<Eigen::Index>(i), k) = faceUVs[i][k];
  }
  std::vector<char> used(positions.size(), 0);
  for (auto& f : faces)
    for (int v : f) used[v] = 1;
  for (char u : used) local.unreferencedVertices += u ? 0 : 1;
  if (vertexColours) {
    vertexColours->resize(0, 3);
    if (everyVertexColoured && colours.size() == positions.size()) {
      vertexColours->resize(static_cast<Eigen::Index>(colours.size()), 3);
      for (size_t i = 0; i < colours.size(); ++i)
        for (int k = 0; k < 3; ++k)
          (*vertexColours)(static_cast<Eigen::Index>(i), k) = colours[i][k];
    }
  }
  if (stats) *stats = local;
  return mesh;
}

Mesh readObj(const std::filesystem::path& path, ObjReadStats* stats, MatX3d* vertexColours) {
  return parseObj(readWholeFile(path), path.string(), stats, vertexColours);
}

namespace {
// `relative` resolved against `folder`, refused unless it resolves inside `root` (the same
// guard as glTF URIs: an input names files beside itself, never /etc/passwd through ../ or a
// link).
std::filesystem::path insideFolder(const std::filesystem::path& folder, const std::string& relative,
                                   const std::filesystem::path& root, const std::string& file,
                                   int line) {
  const std::filesystem::path p(relative);
  if (p.is_absolute())
    throw InputError(file, line, "'" + relative + "' is an absolute path; name a file beside it");
  const std::filesystem::path full = (folder / p).lexically_normal();
  if (!liesInside(full, guardedFolder(root)))
    throw InputError(file, line, "'" + relative + "' lies outside the OBJ's folder");
  return full;
}
}  // namespace

std::filesystem::path diffuseMapOf(const std::filesystem::path& objPath, const Mesh& mesh) {
  namespace fs = std::filesystem;
  if (mesh.materialLibrary.empty()) return {};
  const fs::path root = objPath.parent_path().empty() ? fs::path(".") : objPath.parent_path();
  const fs::path mtl = insideFolder(root, mesh.materialLibrary, root, objPath.string(), 0);
  const std::string text = readWholeFile(mtl, std::uintmax_t{1} << 24);
  std::string current;
  fs::path wanted, first;
  for (const TextLine& line : splitLines(text)) {
    std::string_view body = line.text;
    if (auto hash = body.find('#'); hash != std::string_view::npos) body = body.substr(0, hash);
    const auto tokens = splitTokens(body);
    if (tokens.empty()) continue;
    if (tokens[0] == "newmtl") {
      current = tokens.size() >= 2 ? std::string(tokens[1]) : std::string();
    } else if (tokens[0] == "map_Kd") {
      // Options come first (-s 1 1 1, -o …, -bm 1, -clamp on); the file name is last.
      if (tokens.size() < 2 || tokens.back().front() == '-')
        throw InputError(mtl.string(), line.number, "map_Kd without a file name");
      const fs::path map = insideFolder(mtl.parent_path(), std::string(tokens.back()), root,
                                        mtl.string(), line.number);
      if (first.empty()) first = map;
      if (current == mesh.materialName && wanted.empty()) wanted = map;
    }
  }
  if (!mesh.materialName.empty()) return wanted;
  return first;
}

namespace {
void appendNumber(std::string& out, double value) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, 9);
  (void)ec;
  out.append(buf, ptr);
}
}  // namespace

std::string formatObj(const Mesh& mesh, const MatX3d* normals, const std::string& header) {
  std::string out;
  out.reserve(static_cast<size_t>(mesh.V.rows()) * 40 + static_cast<size_t>(mesh.F.rows()) * 30);
  if (!header.empty()) {
    for (const TextLine& line : splitLines(header)) {
      out += "# ";
      out += line.text;
      out += '\n';
    }
  }
  if (!mesh.materialLibrary.empty()) out += "mtllib " + mesh.materialLibrary + "\n";
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    out += "v";
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      appendNumber(out, mesh.V(i, k));
    }
    out += '\n';
  }
  const bool uv = mesh.hasUV();
  if (uv)
    for (Eigen::Index i = 0; i < mesh.UV.rows(); ++i) {
      out += "vt ";
      appendNumber(out, mesh.UV(i, 0));
      out += ' ';
      appendNumber(out, mesh.UV(i, 1));
      out += '\n';
    }
  const bool vn = normals && normals->rows() == mesh.V.rows();
  if (vn)
    for (Eigen::Index i = 0; i < normals->rows(); ++i) {
      out += "vn";
      for (int k = 0; k < 3; ++k) {
        out += ' ';
        appendNumber(out, (*normals)(i, k));
      }
      out += '\n';
    }
  if (!mesh.materialName.empty()) out += "usemtl " + mesh.materialName + "\n";
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    out += 'f';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      out += std::to_string(mesh.F(f, k) + 1);
      if (uv || vn) {
        out += '/';
        if (uv) out += std::to_string(mesh.FUV(f, k) + 1);
        if (vn) {
          out += '/';
          out += std::to_string(mesh.F(f, k) + 1);
        }
      }
    }
    out += '\n';
  }
  return out;
}

void writeObj(const std::filesystem::path& path, const Mesh& mesh, const MatX3d* normals,
              const std::string& header) {
  writeFileAtomically(path, formatObj(mesh, normals, header));
}

}  // namespace th
