#include "edit_actions.h"

#include <limits>

#include "common/error.h"
#include "common/json_file.h"
#include "engine/pick.h"

namespace app {
namespace {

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
                         const EditAction& a, bool* viewChanged) {
  if (viewChanged) *viewChanged = false;
  switch (a.kind) {
    case EditActionKind::Place: {
      const std::string target = a.name.empty() ? session.nextUnplaced() : a.name;
      ActionResult r;
      if (a.vertex) {
        r = session.place(target, Mark{*a.vertex, Eigen::Vector3d::Zero(), "", -1});
      } else if (a.position) {
        r = session.place(target, Mark{-1, *a.position, "", -1});
      } else {
        const engine::Ray ray = engine::screenRay(editCamera(scene, session, view), (*a.pixel)[0],
                                                  (*a.pixel)[1], view.width, view.height);
        r = session.placeByRay(
            target, Eigen::Vector3d(ray.origin[0], ray.origin[1], ray.origin[2]),
            Eigen::Vector3d(ray.direction[0], ray.direction[1], ray.direction[2]), a.snap);
      }
      if (r.ok && a.mirror && !session.mirrorOf(target).empty()) {
        const ActionResult m = session.placeMirror(target);
        r.message += m.ok ? "; " + m.message : "; mirror not placed: " + m.message;
      }
      return r;
    }
    case EditActionKind::Clear:
      return session.clear(a.name);
    case EditActionKind::Drag: {
      const int vertex = *a.vertex;
      if (a.delta) return session.dragCage(vertex, *a.delta, a.symmetric);
      const th::MatX3d C = session.cage();
      if (vertex >= C.rows())
        return session.dragCage(vertex, Eigen::Vector3d::Zero(), a.symmetric);  // its error
      const auto d =
          engine::screenDragDelta(editCamera(scene, session, view), arr(C.row(vertex).transpose()),
                                  (*a.pixels)[0], (*a.pixels)[1], view.width, view.height);
      return session.dragCage(vertex, Eigen::Vector3d(d[0], d[1], d[2]), a.symmetric);
    }
    case EditActionKind::Undo:
      return session.undo();
    case EditActionKind::Redo:
      return session.redo();
    case EditActionKind::Save:
      return session.save(a.dir);
    case EditActionKind::View:
      if (a.show) {
        view.scene.head = a.show->head;
        view.scene.fitted = a.show->fitted;
        view.scene.cage = a.show->cage;
      }
      if (a.distanceColours) view.scene.distanceColours = *a.distanceColours;
      if (a.yaw) view.yaw = static_cast<float>(*a.yaw);
      if (a.pitch) view.pitch = static_cast<float>(*a.pitch);
      if (a.zoom) view.zoom = static_cast<float>(*a.zoom);
      if (viewChanged) *viewChanged = true;
      return {true, "view changed"};
  }
  return {false, "unknown action"};
}

ActionResult applyAction(EditSession& session, const EditScene& scene, EditView& view,
                         const nlohmann::json& a, bool* viewChanged) {
  if (viewChanged) *viewChanged = false;
  EditAction decoded;
  try {
    decoded = decodeEditAction(a);
  } catch (const th::InputError& e) {
    return {false, e.what()};
  }
  return applyAction(session, scene, view, decoded, viewChanged);
}

}  // namespace app
