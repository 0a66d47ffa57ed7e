#include "edit_script.h"

#include <climits>

#include "common/error.h"
#include "common/json_file.h"

namespace app {
namespace {

class Decoder {
 public:
  Decoder(const nlohmann::json& a, const std::string& file, const std::string& prefix)
      : m_a(a), m_file(file), m_prefix(prefix) {}

  std::string field(const char* key) const {
    return m_prefix.empty() ? std::string(key) : m_prefix + "." + key;
  }
  bool has(const char* key) const { return m_a.contains(key); }
  [[noreturn]] void fail(const std::string& why, const char* key) const {
    throw th::InputError(m_file, 0, why, field(key));
  }
  std::string string(const char* key) const {
    return th::requireString(th::requireField(m_a, key, m_file, m_prefix), m_file, field(key));
  }
  int index(const char* key) const {
    // Range-checked as a whole number first: 2^40 must not wrap to vertex 0 in a cast.
    return static_cast<int>(th::requireIntegerInRange(th::requireField(m_a, key, m_file, m_prefix),
                                                      0, INT_MAX, m_file, field(key)));
  }
  bool flag(const char* key, bool fallback) const {
    if (!has(key)) return fallback;
    if (!m_a[key].is_boolean()) fail("expected true or false", key);
    return m_a[key].get<bool>();
  }
  double number(const char* key, double lo, double hi) const {
    return th::requireNumberInRange(m_a[key], lo, hi, m_file, field(key));
  }
  Eigen::Vector3d vec3(const char* key) const {
    const nlohmann::json& j = m_a[key];
    if (!j.is_array() || j.size() != 3) fail("expected [x, y, z]", key);
    Eigen::Vector3d v;
    for (int c = 0; c < 3; ++c)
      v[c] = th::requireNumber(j[static_cast<size_t>(c)], m_file, field(key));
    return v;
  }
  std::array<double, 2> vec2(const char* key) const {
    const nlohmann::json& j = m_a[key];
    if (!j.is_array() || j.size() != 2) fail("expected [x, y]", key);
    return {th::requireNumber(j[0], m_file, field(key)),
            th::requireNumber(j[1], m_file, field(key))};
  }
  // Exactly one of the keys is present; returns its position in `keys`.
  size_t exactlyOne(std::initializer_list<const char*> keys, const char* what) const {
    size_t found = keys.size(), count = 0, i = 0;
    for (const char* k : keys) {
      if (has(k)) {
        found = i;
        ++count;
      }
      ++i;
    }
    if (count != 1) {
      std::string list;
      for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(std::string(what) + " needs exactly one of " + list, "action");
    }
    return found;
  }

 private:
  const nlohmann::json& m_a;
  const std::string& m_file;
  const std::string& m_prefix;
};

}  // namespace

const char* editActionName(EditActionKind kind) {
  switch (kind) {
    case EditActionKind::Place:
      return "place";
    case EditActionKind::Clear:
      return "clear";
    case EditActionKind::Drag:
      return "drag";
    case EditActionKind::Undo:
      return "undo";
    case EditActionKind::Redo:
      return "redo";
    case EditActionKind::Save:
      return "save";
    case EditActionKind::View:
      return "view";
  }
  return "?";
}

EditAction decodeEditAction(const nlohmann::json& a, const std::string& file,
                            const std::string& prefix) {
  if (!a.is_object()) throw th::InputError(file, 0, "an action must be a JSON object", prefix);
  const Decoder d(a, file, prefix);
  const std::string kind = d.string("action");
  EditAction out;
  if (kind == "place") {
    out.kind = EditActionKind::Place;
    if (d.has("name")) out.name = d.string("name");
    switch (d.exactlyOne({"vertex", "position", "pixel"}, "place")) {
      case 0:
        out.vertex = d.index("vertex");
        break;
      case 1:
        out.position = d.vec3("position");
        break;
      default:
        out.pixel = d.vec2("pixel");
        break;
    }
    out.snap = d.flag("snap", true);
    out.mirror = d.flag("mirror", false);
  } else if (kind == "clear") {
    out.kind = EditActionKind::Clear;
    out.name = d.string("name");
  } else if (kind == "drag") {
    out.kind = EditActionKind::Drag;
    out.vertex = d.index("vertex");
    if (d.exactlyOne({"delta", "pixels"}, "drag") == 0)
      out.delta = d.vec3("delta");
    else
      out.pixels = d.vec2("pixels");
    out.symmetric = d.flag("symmetric", false);
  } else if (kind == "undo") {
    out.kind = EditActionKind::Undo;
  } else if (kind == "redo") {
    out.kind = EditActionKind::Redo;
  } else if (kind == "save") {
    out.kind = EditActionKind::Save;
    if (d.has("dir")) {
      out.dir = d.string("dir");
      if (out.dir.empty()) d.fail("an empty folder name", "dir");
    }
  } else if (kind == "view") {
    out.kind = EditActionKind::View;
    if (d.has("show")) {
      const nlohmann::json& show = a["show"];
      if (!show.is_array()) d.fail("expected a list of head, fitted, cage", "show");
      EditAction::Show s;
      for (size_t i = 0; i < show.size(); ++i) {
        const std::string part =
            th::requireString(show[i], file, d.field("show") + "[" + std::to_string(i) + "]");
        if (part == "head")
          s.head = true;
        else if (part == "fitted")
          s.fitted = true;
        else if (part == "cage")
          s.cage = true;
        else
          d.fail("unknown part '" + part + "' (head, fitted, cage)", "show");
      }
      out.show = s;
    }
    if (d.has("colours")) {
      const std::string c = d.string("colours");
      if (c != "distance" && c != "plain") d.fail("expected distance or plain", "colours");
      out.distanceColours = c == "distance";
    }
    // Degrees within a float's exact range; zoom in the window's own range (wheel: 0.2..20),
    // so 0 or a negative zoom (blank frames) is refused, not drawn.
    if (d.has("yaw")) out.yaw = d.number("yaw", -1e6, 1e6);
    if (d.has("pitch")) out.pitch = d.number("pitch", -89, 89);
    if (d.has("zoom")) out.zoom = d.number("zoom", 0.2, 20);
  } else {
    d.fail("unknown action '" + kind + "' (place, clear, drag, undo, redo, save, view)", "action");
  }
  return out;
}

namespace {
std::vector<EditAction> decodeScript(const nlohmann::json& doc, const std::string& file) {
  const nlohmann::json* list = &doc;
  if (doc.is_object()) list = &th::requireField(doc, "actions", file, "");
  if (!list->is_array()) throw th::InputError(file, 0, "expected a list of actions", "actions");
  std::vector<EditAction> out;
  out.reserve(list->size());
  for (size_t i = 0; i < list->size(); ++i)
    out.push_back(decodeEditAction((*list)[i], file, "actions[" + std::to_string(i) + "]"));
  return out;
}
}  // namespace

std::vector<EditAction> parseEditScript(const std::string& text, const std::string& file) {
  return decodeScript(th::parseJson(text, file), file);
}

std::vector<EditAction> readEditScript(const std::filesystem::path& path) {
  return decodeScript(th::readJsonFile(path), path.string());
}

}  // namespace app
