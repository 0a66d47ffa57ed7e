#pragma once
// The actions of `talkinghead edit`, decoded from JSON into typed values before anything is
// applied, so that every field of an untrusted EDITS.json is checked up front (types, ranges,
// finiteness) and a script with a bad step fails before the session does any work. GPU-free:
// the fuzz target tests/fuzz/fuzz_edit_script_reader.cpp compiles this file alone.
//
// Schema (README "edit"):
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
// A script file is {"actions": [ ... ]} or a bare array.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace app {

enum class EditActionKind { Place, Clear, Drag, Undo, Redo, Save, View };

// One decoded action. Which fields are set depends on `kind`; the decoder guarantees that
// exactly one place target (vertex, position, pixel) or drag amount (delta, pixels) is set,
// that vertex indices fit int (no 2^40 wrapping to 0) and that every number is finite and in
// its documented range (view: |yaw| ≤ 1e6°, pitch in [-89, 89]°, zoom in [0.2, 20]).
struct EditAction {
  EditActionKind kind = EditActionKind::Undo;
  std::string name;                             // place (empty: next unplaced), clear
  std::optional<int> vertex;                    // place: head vertex; drag: cage vertex
  std::optional<Eigen::Vector3d> position;      // place, model units
  std::optional<std::array<double, 2>> pixel;   // place, pixels of the current view
  bool snap = true;                             // place by pixel: snap to the nearest vertex
  bool mirror = false;                          // place: also the mirrored partner
  std::optional<Eigen::Vector3d> delta;         // drag, model units
  std::optional<std::array<double, 2>> pixels;  // drag, in the screen plane
  bool symmetric = false;                       // drag: mirror the move
  std::filesystem::path dir;                    // save: empty means the session's --out
  struct Show {
    bool head = false, fitted = false, cage = false;
  };
  std::optional<Show> show;                // view
  std::optional<bool> distanceColours;     // view: "distance" (true) or "plain"
  std::optional<double> yaw, pitch, zoom;  // view, degrees / factor
};

// The action's name as written in scripts ("place", "view", ...).
const char* editActionName(EditActionKind kind);

// Decodes one action; th::InputError(file, 0, why, fieldPrefix + ".field") on any bad field.
EditAction decodeEditAction(const nlohmann::json& action, const std::string& file = {},
                            const std::string& fieldPrefix = {});

// A whole script from text (fuzzed) or a file; errors name the file and "actions[i].field".
std::vector<EditAction> parseEditScript(const std::string& text, const std::string& file);
std::vector<EditAction> readEditScript(const std::filesystem::path& path);

}  // namespace app
