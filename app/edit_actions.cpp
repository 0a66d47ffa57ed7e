#include "edit_actions.h"

#include <climits>
#include <limits>

#include "common/error.h"
#include "common/json_file.h"
#include "engine/pick.h"

namespace app {
namespace {

Eigen::Vector3d vec3(const nlohmann::json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 3) throw th::InputError("", 0, "expected [x, y, z]", field);
  Eigen::Vector3d v;
  for (int c = 0; c < 3; ++c) v[c] = th::requireNumber(j[static_cast<size_t>(c)], "", field);
  return v;
}

std::array<double, 2> vec2(const nlohmann::json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 2) throw th::InputError("", 0, "expected [x, y]", field);
  return {th::requireNumber(j[0], "", field), th::requireNumber(j[1], "", field)};
}

bool flag(const nlohmann::json& a, const char* key, bool fallback) {
  if (!a.contains(key)) return fallback;
  if (!a[key].is_boolean()) throw th::InputError("", 0, "expected true or false", key);
  return a[key].get<bool>();
}

std::array<double, 3> arr(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

engine::Camera editCamera(const EditScene& scene, const EditSession& session,
                          const EditView& view) {
  const float aspect =
      static_cast<float>(view.width) / static_cast<float>(std::max(view.height, 1));
  return engine::orbitCamera(scene.box(session), view.yaw, view.pitch, aspect, 25.0f, view.zoom);
}

int pickCageVertex(const EditSession& session, const engine::Camera& camera, const EditView& view,
                   double x, double y, double radius) {
  const th::MatX3d C = session.cage();
  int best = -1;
  double bestDepth = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < C.rows(); ++j) {
    const auto s =
        engine::projectToScreen(camera, arr(C.row(j).transpose()), view.width, view.height);
    if (s[2] < 0 || s[2] > 1) continue;
    const double d = std::hypot(s[0] - x, s[1] - y);
    if (d <= radius && s[2] < bestDepth) {  // the front-most vertex under the cursor
      bestDepth = s[2];
      best = static_cast<int>(j);
    }
  }
  return best;
}

int pickLandmark(const EditSession& session, const engine::Camera& camera, const EditView& view,
                 double x, double y, double radius) {
  int best = -1;
  double bestDistance = radius;
  const auto& marks = session.marks();
  for (size_t k = 0; k < marks.size(); ++k) {
    if (!marks[k]) continue;
    const auto s =
        engine::projectToScreen(camera, arr(marks[k]->position), view.width, view.height);
    const double d = std::hypot(s[0] - x, s[1] - y);
    if (s[2] >= 0 && s[2] <= 1 && d <= bestDistance) {
      bestDistance = d;
      best = static_cast<int>(k);
    }
  }
  return best;
}

ActionResult applyAction(EditSession& session, const EditScene& scene, EditView& view,
                         const nlohmann::json& a, bool* viewChanged) {
  if (viewChanged) *viewChanged = false;
  try {
    if (!a.is_object()) return {false, "an action must be a JSON object"};
    const std::string kind = th::requireString(th::requireField(a, "action", "", ""), "", "action");
    if (kind == "place") {
      const std::string name = a.contains("name") ? th::requireString(a["name"], "", "name") : "";
      const std::string target = name.empty() ? session.nextUnplaced() : name;
      ActionResult r;
      if (a.contains("vertex")) {
        // Range-checked as a whole number first: 2^40 must not wrap to vertex 0 in the cast.
        r = session.place(
            target,
            Mark{static_cast<int>(th::requireIntegerInRange(a["vertex"], 0, INT_MAX, "", "vertex")),
                 Eigen::Vector3d::Zero()});
      } else if (a.contains("position")) {
        r = session.place(target, Mark{-1, vec3(a["position"], "position")});
      } else if (a.contains("pixel")) {
        const auto p = vec2(a["pixel"], "pixel");
        const engine::Ray ray = engine::screenRay(editCamera(scene, session, view), p[0], p[1],
                                                  view.width, view.height);
        r = session.placeByRay(
            target, Eigen::Vector3d(ray.origin[0], ray.origin[1], ray.origin[2]),
            Eigen::Vector3d(ray.direction[0], ray.direction[1], ray.direction[2]),
            flag(a, "snap", true));
      } else {
        return {false, "place needs a vertex, a position or a pixel"};
      }
      if (r.ok && flag(a, "mirror", false) && !session.mirrorOf(target).empty()) {
        const ActionResult m = session.placeMirror(target);
        r.message += m.ok ? "; " + m.message : "; mirror not placed: " + m.message;
      }
      return r;
    }
    if (kind == "clear")
      return session.clear(th::requireString(th::requireField(a, "name", "", ""), "", "name"));
    if (kind == "drag") {
      const int vertex = static_cast<int>(th::requireIntegerInRange(
          th::requireField(a, "vertex", "", ""), 0, INT_MAX, "", "vertex"));
      const bool symmetric = flag(a, "symmetric", false);
      if (a.contains("delta"))
        return session.dragCage(vertex, vec3(a["delta"], "delta"), symmetric);
      if (a.contains("pixels")) {
        const th::MatX3d C = session.cage();
        if (vertex < 0 || vertex >= C.rows())
          return session.dragCage(vertex, Eigen::Vector3d::Zero(), symmetric);  // its error
        const auto p = vec2(a["pixels"], "pixels");
        const auto d = engine::screenDragDelta(editCamera(scene, session, view),
                                               arr(C.row(vertex).transpose()), p[0], p[1],
                                               view.width, view.height);
        return session.dragCage(vertex, Eigen::Vector3d(d[0], d[1], d[2]), symmetric);
      }
      return {false, "drag needs a delta or pixels"};
    }
    if (kind == "undo") return session.undo();
    if (kind == "redo") return session.redo();
    if (kind == "save")
      return session.save(a.contains("dir")
                              ? std::filesystem::path(th::requireString(a["dir"], "", "dir"))
                              : std::filesystem::path());
    if (kind == "view") {
      if (a.contains("show")) {
        const nlohmann::json& show = a["show"];
        if (!show.is_array()) return {false, "show must be a list of head, fitted, cage"};
        view.scene.head = view.scene.fitted = view.scene.cage = false;
        for (const auto& s : show) {
          const std::string part = th::requireString(s, "", "show");
          if (part == "head")
            view.scene.head = true;
          else if (part == "fitted")
            view.scene.fitted = true;
          else if (part == "cage")
            view.scene.cage = true;
          else
            return {false, "unknown part '" + part + "' (head, fitted, cage)"};
        }
      }
      if (a.contains("colours")) {
        const std::string c = th::requireString(a["colours"], "", "colours");
        if (c != "distance" && c != "plain") return {false, "colours must be distance or plain"};
        view.scene.distanceColours = c == "distance";
      }
      // Degrees within a float's exact range; zoom in the window's own range (wheel: 0.2..20),
      // so 0 or a negative zoom (blank frames) is refused, not drawn.
      const double yaw =
          a.contains("yaw") ? th::requireNumberInRange(a["yaw"], -1e6, 1e6, "", "yaw") : view.yaw;
      const double pitch = a.contains("pitch")
                               ? th::requireNumberInRange(a["pitch"], -89, 89, "", "pitch")
                               : view.pitch;
      const double zoom =
          a.contains("zoom") ? th::requireNumberInRange(a["zoom"], 0.2, 20, "", "zoom") : view.zoom;
      view.yaw = static_cast<float>(yaw);
      view.pitch = static_cast<float>(pitch);
      view.zoom = static_cast<float>(zoom);
      if (viewChanged) *viewChanged = true;
      return {true, "view changed"};
    }
    return {false, "unknown action '" + kind + "' (place, clear, drag, undo, redo, save, view)"};
  } catch (const th::InputError& e) {
    return {false, e.what()};
  }
}

std::vector<nlohmann::json> readEditScript(const std::filesystem::path& path) {
  const nlohmann::json doc = th::readJsonFile(path);
  const nlohmann::json* list = &doc;
  if (doc.is_object()) list = &th::requireField(doc, "actions", path.string(), "");
  if (!list->is_array())
    throw th::InputError(path.string(), 0, "expected a list of actions", "actions");
  std::vector<nlohmann::json> out(list->begin(), list->end());
  for (size_t i = 0; i < out.size(); ++i)
    if (!out[i].is_object() || !out[i].contains("action") || !out[i]["action"].is_string())
      throw th::InputError(path.string(), 0, "each action needs an \"action\" name",
                           "actions[" + std::to_string(i) + "]");
  return out;
}

}  // namespace app
