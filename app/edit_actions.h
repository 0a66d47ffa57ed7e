#pragma once
// The actions of `talkinghead edit` applied to an EditSession. The scripted mode decodes them
// from EDITS.json (edit_script.h, which gives the schema); the window turns mouse and keys into
// the same JSON objects, so both go through decodeEditAction() and applyAction().
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "edit_scene.h"
#include "edit_script.h"
#include "edit_session.h"
#include "engine/camera.h"

namespace app {

struct EditView {
  SceneView scene;
  float yaw = 0, pitch = 0, zoom = 1;
  int width = 960, height = 720;
};

// The camera `edit` uses for a view (orbit around the scene's box).
engine::Camera editCamera(const EditScene& scene, const EditSession& session, const EditView& view);

// Applies one decoded action; a refused action gives ok = false with the reason and leaves the
// session unchanged. `viewChanged` is set when the action only changed the view.
ActionResult applyAction(EditSession& session, const EditScene& scene, EditView& view,
                         const EditAction& action, bool* viewChanged = nullptr);
// The window's path: decodes first; bad fields or unknown actions give ok = false with the reason.
ActionResult applyAction(EditSession& session, const EditScene& scene, EditView& view,
                         const nlohmann::json& action, bool* viewChanged = nullptr);

// Nearest projected cage vertex / placed landmark to a pixel within `radius` pixels; -1: none.
int pickCageVertex(const EditSession& session, const engine::Camera& camera, const EditView& view,
                   double x, double y, double radius);
int pickLandmark(const EditSession& session, const engine::Camera& camera, const EditView& view,
                 double x, double y, double radius);

}  // namespace app
