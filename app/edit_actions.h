#pragma once
// The actions of `talkinghead edit` as JSON objects, applied to an EditSession. The scripted
// mode reads them from EDITS.json; the window turns mouse and keys into the same objects, so
// both go through applyAction(). Schema (README "edit"):
//
//   {"action": "place", "name": "2.1", "vertex": 966}       snap to a head vertex
//   {"action": "place", "name": "2.1", "position": [x,y,z]}  a surface point
//   {"action": "place", "name": "2.1", "pixel": [x, y], "snap": true}   ray pick, current view
//     name may be omitted (the next unplaced point); "mirror": true also places the partner
//   {"action": "clear", "name": "2.1"}
//   {"action": "drag", "vertex": 17, "delta": [dx,dy,dz], "symmetric": false}   model units
//   {"action": "drag", "vertex": 17, "pixels": [dx, dy]}     in the screen plane, current view
//   {"action": "undo"}  {"action": "redo"}  {"action": "save", "dir": "optional/folder"}
//   {"action": "view", "show": ["head", "fitted", "cage"], "colours": "distance" | "plain",
//    "yaw": 0, "pitch": 0, "zoom": 1}                       changes what is drawn only
//
// A script file is {"actions": [ ... ]} (or a bare array).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "edit_scene.h"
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

// Applies one action. Bad fields or unknown actions give ok = false with the reason; the
// session is unchanged then. `viewChanged` is set when the action only changed the view.
ActionResult applyAction(EditSession& session, const EditScene& scene, EditView& view,
                         const nlohmann::json& action, bool* viewChanged = nullptr);

// Reads EDITS.json; th::InputError naming the file on unreadable JSON or a wrong layout.
std::vector<nlohmann::json> readEditScript(const std::filesystem::path& path);

// Nearest projected cage vertex / placed landmark to a pixel within `radius` pixels; -1: none.
int pickCageVertex(const EditSession& session, const engine::Camera& camera, const EditView& view,
                   double x, double y, double radius);
int pickLandmark(const EditSession& session, const engine::Camera& camera, const EditView& view,
                 double x, double y, double radius);

}  // namespace app
