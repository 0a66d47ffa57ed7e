#pragma once
// The state behind `talkinghead edit`: marking the 56 feature points on an input head, the
// input cage built from them exactly as `fit --method paper` builds it (Tóth & Kunkli §4.4–4.6),
// and user corrections of that cage (per-vertex offsets), with undo/redo and atomic saves.
// The window and the scripted mode call the same actions, so they cannot drift apart.
//
// Fitted positions (#generic V × 3, model units of the head):
//   fitted = fit.V + S·H·D
// where fit is calibrate::fitGeneric on the marked landmarks (H·C' and the paper's bounding-box
// rescale), D (#C×3) the dragged offsets of the input cage's vertices and S = diag(rescale
// factor). The rescale is taken from the undragged cage, so a drag acts locally (H is local)
// and with no drags the result is fit's, bit for bit. Harmonic coordinates sum to one, so the
// same positions come out of the GPU's H·C'' with C'' = S·(C' + D − c_from) + c_to
// (gpuCage()).
//
// Every action either succeeds or leaves the session unchanged and says why (ActionResult);
// after every change the landmarks are written to <out>/landmarks.autosave.json.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "calibrate/fit.h"
#include "calibrate/triangle_bvh.h"
#include "face/face.h"
#include "face/fit_face.h"

namespace app {

struct EditConfig {
  std::filesystem::path input;                     // head OBJ
  std::optional<std::filesystem::path> landmarks;  // resume from (partial files allowed)
  // Without `landmarks`: start from the automatic proposal (calibrate/landmark_proposal.h);
  // a head it finds no face on, or whose proposal folds the cage, starts (nearly) empty and
  // proposalNote() says why.
  bool propose = false;
  std::filesystem::path generic;                      // face folder or face.json
  std::filesystem::path out;                          // output folder (autosave goes here too)
  std::optional<std::filesystem::path> cageTopology;  // as `fit --cage-topology`
  std::filesystem::path cacheDir;                     // binding cache; empty: none
  calibrate::FitOptions options;                      // library default: the paper method
  bool progress = false;                              // harmonic-solve progress on stderr
  bool autosave = true;
};

struct ActionResult {
  bool ok = true;
  std::string message;  // what happened, or why nothing did
};

// One mark: a head vertex (snapped, position = that vertex) or a free surface point (vertex -1).
// method "auto" (with its confidence in [0, 1]) for a proposed point the user has not touched;
// empty for one the user placed or moved (saved as "manual").
struct Mark {
  Mark() = default;
  Mark(int v, const Eigen::Vector3d& p, std::string m = {}, double c = -1)
      : vertex(v), position(p), method(std::move(m)), confidence(c) {}
  int vertex = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::string method;
  double confidence = -1;
};

// A cage drag in progress (window mode): shown live, committed as one action on release.
struct DragPreview {
  int vertex = -1;
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();
  bool symmetric = false;
};

class EditSession {
 public:
  // Loads the head, the generic and its binding (cached), and the landmarks to resume from.
  // th::InputError on unreadable or invalid files.
  explicit EditSession(const EditConfig& config);
  ~EditSession();

  // ---- actions ----
  // Places (or moves) the named point; name empty: the next unplaced point in canonical order.
  ActionResult place(const std::string& name, const Mark& mark);
  // Places the named point where the ray origin + t·direction first hits the head; snap: the
  // hit triangle's nearest vertex (the paper), else the surface point itself.
  ActionResult placeByRay(const std::string& name, const Eigen::Vector3d& origin,
                          const Eigen::Vector3d& direction, bool snap);
  ActionResult clear(const std::string& name);
  // Places the mirror partner of a placed point at the head vertex nearest to the point's
  // mirror image (x → −x about the head's bounding-box centre).
  ActionResult placeMirror(const std::string& name);
  // Moves input-cage vertex `vertex` by `delta` (model units); symmetric: its mirror partner
  // (x → −x about the cage's mid-plane) by the mirrored delta.
  ActionResult dragCage(int vertex, const Eigen::Vector3d& delta, bool symmetric);
  ActionResult undo();
  ActionResult redo();
  // Writes input_landmarks.json (the head's marks), edited_cage.obj and the fitted face folder
  // (face::writeFittedFaceFolder, as `fit`) into `dir` (empty: the configured out),
  // transactionally: the folder is staged beside `dir` and swapped in whole (th::StagedFolder),
  // so a failed or killed save leaves the previous one intact; `dir` must be new, empty or a
  // folder edit wrote (face.json or the autosave in it). Saving into `out` carries the autosave
  // over.
  ActionResult save(const std::filesystem::path& dir = {});

  // ---- state ----
  const th::Mesh& head() const;
  const face::Face& generic() const;
  const calibrate::GenericBinding& binding() const;
  const calibrate::TriangleBvh& headBvh() const;
  // 56 entries in canonical order (calibrate::requiredLandmarkNames()).
  const std::vector<std::optional<Mark>>& marks() const;
  int placedCount() const;
  // The first unplaced point's name; empty when all are placed.
  std::string nextUnplaced() const;
  // The symmetric partner of a point (by mirroring its generic position in x); empty: on the
  // mid-line.
  std::string mirrorOf(const std::string& name) const;
  // Mirror of a cage vertex (nearest cage vertex to its mirror image); -1 when none is close.
  int mirrorCageVertex(int vertex) const;

  bool hasFit() const;  // all 56 placed and the cage built
  // Input cage with the drags applied (#C×3); empty before hasFit().
  th::MatX3d cage(const DragPreview& preview = {}) const;
  const calibrate::Cage* inputCage() const;  // undragged; nullptr before hasFit()
  // The fitted generic (#generic V × 3); the generic itself before hasFit().
  th::MatX3d fitted() const;
  // The cage to upload to the GPU's H·C'' so that it yields fitted() (see the header comment).
  th::MatX3d gpuCage(const DragPreview& preview = {}) const;
  // S: the paper's bounding-box rescale of the fit (ones before the fit or without a rescale).
  Eigen::Vector3d rescaleFactor() const;
  // Distance of each fitted vertex to the head surface (#generic V); zeros before hasFit().
  Eigen::VectorXd distanceToHead() const;
  double headHeight() const;  // top of the head to 2.1 when placed, else the bbox height
  // Increases with every change of marks or drags (undo and redo included).
  int version() const;
  int undoDepth() const;
  int redoDepth() const;
  const std::string& lastError() const;
  // The proposed points still untouched, least confident first (the order to check them in);
  // empty when the session did not start from a proposal.
  std::vector<std::string> reviewOrder() const;
  const std::string& proposalNote() const;  // how the proposal went (empty: none was made)

  struct State;

 private:
  ActionResult commit(State next, const std::string& message);
  void autosave() const;
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

// The landmarks JSON layout (calibrate::writeLandmarks) with only the placed points, each with
// its "method" ("auto" and "confidence" for untouched proposed points, else "manual").
void writePartialLandmarks(const std::filesystem::path& path,
                           const std::vector<std::optional<Mark>>& marks,
                           const std::string& meshName);
// Reads a landmarks file that may lack points: each entry is checked as readLandmarks does
// (known name, no duplicates, vertex in range, position near its vertex or on the surface);
// "method": "auto" and "confidence" are kept, any other method reads as manual.
std::vector<std::optional<Mark>> readPartialLandmarks(const std::filesystem::path& path,
                                                      const th::Mesh& mesh);

}  // namespace app
