#include "edit_session.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "calibrate/cage_edit.h"
#include "calibrate/landmark_proposal.h"
#include "calibrate/triangle_bvh.h"
#include "common/error.h"
#include "common/gltf_io.h"
#include "common/json_file.h"
#include "common/obj_io.h"
#include "common/staged_folder.h"

namespace app {
namespace fs = std::filesystem;
namespace {

int landmarkIndex(const std::string& name) {
  const auto names = calibrate::requiredLandmarkNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

double diagonal(const th::MatX3d& V) {
  return th::boundingBox(V).extent().norm();
}

}  // namespace

// What undo/redo restore: the marks, the drags and the cage/fit they give (shared, so stepping
// back never rebuilds a cage).
struct EditSession::State {
  std::vector<std::optional<Mark>> marks =
      std::vector<std::optional<Mark>>(calibrate::kLandmarkCount);
  std::shared_ptr<const calibrate::FitResult> fit;  // null until all 56 are placed
  th::MatX3d drag;                                  // #C×3 offsets (empty: none yet)
};

struct EditSession::Impl {
  EditConfig config;
  th::Mesh head;
  std::unique_ptr<calibrate::TriangleBvh> bvh;
  double headDiagonal = 1;
  face::Face generic;
  face::BoundGeneric bound;
  std::vector<int> landmarkMirror;  // per canonical index: partner index or itself
  std::vector<int> genericCageMirror;
  int outsideBefore = 0;  // generic vertices outside the undragged cage (for the drag check)
  State state;
  std::vector<State> undo, redo;
  std::string lastError;
  std::string proposalNote;
  int version = 0;
};

EditSession::EditSession(const EditConfig& config) : m_impl(std::make_unique<Impl>()) {
  Impl& s = *m_impl;
  s.config = config;
  s.head = th::readMesh(config.input);  // OBJ, glTF or GLB
  if (s.head.F.rows() == 0) throw th::InputError(config.input.string(), 0, "the head has no faces");
  s.bvh = std::make_unique<calibrate::TriangleBvh>(s.head.V, s.head.F);
  s.headDiagonal = diagonal(s.head.V);
  s.generic = face::loadFace(config.generic);
  s.bound = face::bindGenericFace(s.generic, config.cageTopology, config.cacheDir, config.options,
                                  config.progress);

  // Mirror partners from the generic (x → −x about its landmarks' mid-plane).
  const auto names = calibrate::requiredLandmarkNames();
  const th::MatX3d gp = s.generic.landmarks.positions();
  const double midX = 0.5 * (gp.col(0).maxCoeff() + gp.col(0).minCoeff());
  s.landmarkMirror.resize(names.size());
  for (Eigen::Index i = 0; i < gp.rows(); ++i) {
    Eigen::Vector3d m = gp.row(i).transpose();
    m.x() = 2 * midX - m.x();
    Eigen::Index best = i;
    (gp.rowwise() - m.transpose()).rowwise().squaredNorm().minCoeff(&best);
    s.landmarkMirror[static_cast<size_t>(i)] = static_cast<int>(best);
  }
  const th::MatX3d& gc = s.bound.binding.cage.V;
  const double cageMid = 0.5 * (gc.col(0).maxCoeff() + gc.col(0).minCoeff());
  const double tol = 0.02 * diagonal(gc);
  s.genericCageMirror.assign(static_cast<size_t>(gc.rows()), -1);
  for (Eigen::Index i = 0; i < gc.rows(); ++i) {
    Eigen::Vector3d m = gc.row(i).transpose();
    m.x() = 2 * cageMid - m.x();
    Eigen::Index best = 0;
    const double d2 = (gc.rowwise() - m.transpose()).rowwise().squaredNorm().minCoeff(&best);
    if (std::sqrt(d2) <= tol) s.genericCageMirror[static_cast<size_t>(i)] = static_cast<int>(best);
  }

  if (config.landmarks) {
    State st;
    st.marks = readPartialLandmarks(*config.landmarks, s.head);
    const ActionResult r = commit(std::move(st), "resumed");
    if (!r.ok) throw th::InputError(config.landmarks->string(), 0, r.message);
    s.undo.clear();
  } else if (config.propose) {
    const calibrate::LandmarkProposal p = calibrate::proposeLandmarks(
        s.head, s.generic.mesh, s.generic.landmarks, face::proposalOptions(s.generic));
    if (!p.refusal.empty()) {
      s.proposalNote =
          "no automatic proposal (no face found: " + p.refusal + "): mark the points by hand";
      return;
    }
    State st;
    for (size_t i = 0; i < p.points.size() && i < st.marks.size(); ++i) {
      const calibrate::ProposedLandmark& l = p.points[i];
      Mark m;
      m.position = l.position;
      // A point the rules put on a vertex stays snapped; the fit's lie on faces.
      if (l.vertex >= 0 && (s.head.V.row(l.vertex).transpose() - l.position).norm() == 0)
        m.vertex = l.vertex;
      m.method = "auto";
      m.confidence = std::clamp(l.confidence, 0.0, 1.0);
      st.marks[i] = m;
    }
    const State all = st;
    ActionResult r = commit(std::move(st), "proposed");
    if (r.ok) {
      s.proposalNote = "started from the automatic proposal: check the least confident first";
    } else {
      // The cage folds: the least confident point is left for the user to place.
      State fewer = all;
      size_t worst = 0;
      for (size_t i = 1; i < fewer.marks.size(); ++i)
        if (fewer.marks[i]->confidence < fewer.marks[worst]->confidence) worst = i;
      fewer.marks[worst].reset();
      commit(std::move(fewer), "proposed");
      s.proposalNote = "the proposal folds the cage (" + r.message + "); " +
                       std::string(calibrate::requiredLandmarkNames()[worst]) +
                       ", its least confident point, is left for you to place";
    }
    s.undo.clear();
  }
}

std::vector<std::string> EditSession::reviewOrder() const {
  const auto names = calibrate::requiredLandmarkNames();
  std::vector<size_t> order;
  for (size_t i = 0; i < m_impl->state.marks.size(); ++i)
    if (m_impl->state.marks[i] && m_impl->state.marks[i]->method == "auto") order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return m_impl->state.marks[a]->confidence < m_impl->state.marks[b]->confidence;
  });
  std::vector<std::string> out;
  for (const size_t i : order) out.push_back(std::string(names[i]));
  return out;
}

const std::string& EditSession::proposalNote() const {
  return m_impl->proposalNote;
}

EditSession::~EditSession() = default;

const th::Mesh& EditSession::head() const {
  return m_impl->head;
}
const face::Face& EditSession::generic() const {
  return m_impl->generic;
}
const calibrate::GenericBinding& EditSession::binding() const {
  return m_impl->bound.binding;
}
const calibrate::TriangleBvh& EditSession::headBvh() const {
  return *m_impl->bvh;
}
const std::vector<std::optional<Mark>>& EditSession::marks() const {
  return m_impl->state.marks;
}
int EditSession::version() const {
  return m_impl->version;
}
int EditSession::undoDepth() const {
  return static_cast<int>(m_impl->undo.size());
}
int EditSession::redoDepth() const {
  return static_cast<int>(m_impl->redo.size());
}
const std::string& EditSession::lastError() const {
  return m_impl->lastError;
}
bool EditSession::hasFit() const {
  return m_impl->state.fit != nullptr;
}

int EditSession::placedCount() const {
  int n = 0;
  for (const auto& m : m_impl->state.marks) n += m.has_value();
  return n;
}

std::string EditSession::nextUnplaced() const {
  const auto names = calibrate::requiredLandmarkNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (!m_impl->state.marks[i]) return std::string(names[i]);
  return {};
}

std::string EditSession::mirrorOf(const std::string& name) const {
  const int i = landmarkIndex(name);
  if (i < 0) return {};
  const int m = m_impl->landmarkMirror[static_cast<size_t>(i)];
  return m == i ? std::string()
                : std::string(calibrate::requiredLandmarkNames()[static_cast<size_t>(m)]);
}

int EditSession::mirrorCageVertex(int vertex) const {
  const auto& m = m_impl->genericCageMirror;
  return vertex >= 0 && vertex < static_cast<int>(m.size()) ? m[static_cast<size_t>(vertex)] : -1;
}

double EditSession::headHeight() const {
  const int chin = landmarkIndex("2.1");
  const th::Aabb box = th::boundingBox(m_impl->head.V);
  const auto& m = m_impl->state.marks[static_cast<size_t>(chin)];
  return box.max.y() - (m ? m->position.y() : box.min.y());
}

const calibrate::Cage* EditSession::inputCage() const {
  return m_impl->state.fit ? &m_impl->state.fit->inputCage : nullptr;
}

th::MatX3d EditSession::cage(const DragPreview& preview) const {
  const State& st = m_impl->state;
  if (!st.fit) return {};
  th::MatX3d C = st.fit->inputCage.V;
  if (st.drag.rows() == C.rows()) C += st.drag;
  if (preview.vertex >= 0 && preview.vertex < C.rows()) {
    C.row(preview.vertex) += preview.delta.transpose();
    const int partner = preview.symmetric ? mirrorCageVertex(preview.vertex) : -1;
    if (partner >= 0 && partner != preview.vertex)
      C.row(partner) +=
          Eigen::RowVector3d(-preview.delta.x(), preview.delta.y(), preview.delta.z());
  }
  return C;
}

th::MatX3d EditSession::fitted() const {
  const State& st = m_impl->state;
  if (!st.fit) return m_impl->generic.mesh.V;
  th::MatX3d V = st.fit->V;
  if (st.drag.rows() > 0 && !st.drag.isZero(0)) {
    th::MatX3d moved = m_impl->bound.binding.H * st.drag;
    V += moved * st.fit->rescaleFactor.asDiagonal();
  }
  return V;
}

th::MatX3d EditSession::gpuCage(const DragPreview& preview) const {
  const State& st = m_impl->state;
  if (!st.fit) return {};
  const th::Aabb from = th::boundingBox(st.fit->deformed), to = th::boundingBox(m_impl->head.V);
  const bool rescaled = m_impl->config.options.rescale != calibrate::Rescale::None;
  th::MatX3d C = cage(preview);
  if (rescaled)
    for (Eigen::Index j = 0; j < C.rows(); ++j)
      C.row(j) =
          ((C.row(j).transpose() - from.center()).cwiseProduct(st.fit->rescaleFactor) + to.center())
              .transpose();
  return C;
}

Eigen::Vector3d EditSession::rescaleFactor() const {
  return m_impl->state.fit ? m_impl->state.fit->rescaleFactor : Eigen::Vector3d::Ones();
}

Eigen::VectorXd EditSession::distanceToHead() const {
  const th::MatX3d V = fitted();
  Eigen::VectorXd d = Eigen::VectorXd::Zero(V.rows());
  if (!hasFit()) return d;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    d[i] = m_impl->bvh->closest(V.row(i).transpose()).distance;
  return d;
}

ActionResult EditSession::commit(State next, const std::string& message) {
  Impl& s = *m_impl;
  const bool complete = std::all_of(next.marks.begin(), next.marks.end(),
                                    [](const auto& m) { return m.has_value(); });
  const bool marksChanged = [&] {
    for (size_t i = 0; i < next.marks.size(); ++i) {
      const auto &a = next.marks[i], &b = s.state.marks[i];
      if (a.has_value() != b.has_value()) return true;
      if (a && (a->vertex != b->vertex || a->position != b->position)) return true;
    }
    return false;
  }();
  if (!complete) {
    next.fit.reset();
  } else if (marksChanged || !next.fit) {
    calibrate::Landmarks lm;
    const auto names = calibrate::requiredLandmarkNames();
    for (size_t i = 0; i < names.size(); ++i)
      lm.points.push_back({std::string(names[i]), next.marks[i]->vertex, next.marks[i]->position});
    try {
      // The head as `fit` sees it: stray vertices and far components left out (fit_face.h).
      th::Mesh head = s.head;
      face::ignoreStrayGeometry(head, lm, s.config.input.string());
      auto fit = std::make_shared<calibrate::FitResult>(calibrate::fitGeneric(
          s.bound.binding, s.generic.mesh, s.generic.landmarks, head, lm, s.bound.topology,
          s.config.options, s.config.input.string(),
          face::cavityMask(s.generic.manifest.parts, s.generic.mesh.vertexCount()),
          face::capMask(s.generic.manifest.parts, s.generic.mesh.vertexCount())));
      // As `fit` does: the parts kept clear in animation too (same folder, byte for byte).
      face::seatPartsForAnimation(*fit, s.generic, lm, s.config.options, s.config.input.string());
      const calibrate::Cage& c = fit->inputCage;
      if (calibrate::landmarksFoldCage(c))
        return {false, "these landmarks fold the cage (" + std::to_string(c.foldsRemaining) +
                           " folded triangles remain after repair): check the points just placed"};
      next.fit = std::move(fit);
    } catch (const th::InputError& e) {
      return {false, std::string("cannot build the input cage: ") + e.what()};
    }
    s.outsideBefore = calibrate::pointsOutsideCage(next.fit->inputCage.V, next.fit->inputCage.F,
                                                   next.fit->deformed);
  }
  if (next.fit && next.drag.rows() != next.fit->inputCage.V.rows())
    next.drag = th::MatX3d::Zero(next.fit->inputCage.V.rows(), 3);
  s.undo.push_back(std::move(s.state));
  s.redo.clear();
  s.state = std::move(next);
  ++s.version;
  autosave();
  return {true, message};
}

ActionResult EditSession::place(const std::string& nameIn, const Mark& markIn) {
  Impl& s = *m_impl;
  const std::string name = nameIn.empty() ? nextUnplaced() : nameIn;
  if (name.empty()) return {false, "all 56 points are placed: name the point to move"};
  const int i = landmarkIndex(name);
  if (i < 0) return {false, "'" + name + "' is not one of the 56 required feature points"};
  Mark mark = markIn;
  if (mark.vertex >= 0) {
    if (mark.vertex >= s.head.V.rows())
      return {false, "vertex " + std::to_string(mark.vertex) + " is out of range (the head has " +
                         std::to_string(s.head.V.rows()) + " vertices)"};
    mark.position = s.head.V.row(mark.vertex).transpose();
  } else {
    if (!mark.position.allFinite()) return {false, "the position of '" + name + "' is not finite"};
    const double d = s.bvh->closest(mark.position).distance;
    if (d > calibrate::LandmarkCheck{}.maxSurfaceDistance * s.headDiagonal)
      return {false, "'" + name + "' would lie " + std::to_string(d) + " off the head's surface"};
  }
  for (size_t k = 0; k < s.state.marks.size(); ++k) {
    const auto& o = s.state.marks[k];
    if (static_cast<int>(k) != i && o && mark.vertex >= 0 && o->vertex == mark.vertex)
      return {false, "'" + name + "' and '" + std::string(calibrate::requiredLandmarkNames()[k]) +
                         "' would share vertex " + std::to_string(mark.vertex)};
  }
  State next = s.state;
  const bool moved = next.marks[static_cast<size_t>(i)].has_value();
  next.marks[static_cast<size_t>(i)] = mark;
  ActionResult r = commit(std::move(next), (moved ? "moved " : "placed ") + name);
  if (!r.ok) s.lastError = r.message;
  return r;
}

ActionResult EditSession::placeByRay(const std::string& name, const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction, bool snap) {
  Impl& s = *m_impl;
  if (!origin.allFinite() || !direction.allFinite() || direction.norm() == 0)
    return {false, "the pick ray is degenerate"};
  const auto hits =
      s.bvh->intersect(origin, direction, 0, std::numeric_limits<double>::infinity(), 1e-9);
  if (hits.empty()) {
    s.lastError = "the click missed the head";
    return {false, s.lastError};
  }
  const calibrate::RayHit& h = hits.front();
  Mark m;
  if (snap) {
    Eigen::Index corner = 0;
    h.barycentric.maxCoeff(&corner);
    m.vertex = s.head.F(h.face, corner);
  } else {
    m.position = origin + h.t * direction;
  }
  return place(name, m);
}

ActionResult EditSession::clear(const std::string& name) {
  const int i = landmarkIndex(name);
  if (i < 0) return {false, "'" + name + "' is not one of the 56 required feature points"};
  if (!m_impl->state.marks[static_cast<size_t>(i)]) return {false, "'" + name + "' is not placed"};
  State next = m_impl->state;
  next.marks[static_cast<size_t>(i)].reset();
  return commit(std::move(next), "cleared " + name);
}

ActionResult EditSession::placeMirror(const std::string& name) {
  Impl& s = *m_impl;
  const int i = landmarkIndex(name);
  if (i < 0) return {false, "'" + name + "' is not one of the 56 required feature points"};
  const auto& mark = s.state.marks[static_cast<size_t>(i)];
  if (!mark) return {false, "'" + name + "' is not placed, so it has no mirror image yet"};
  const std::string partner = mirrorOf(name);
  if (partner.empty()) return {false, "'" + name + "' lies on the mid-line: it has no partner"};
  const th::Aabb box = th::boundingBox(s.head.V);
  Eigen::Vector3d q = mark->position;
  q.x() = box.min.x() + box.max.x() - q.x();
  const calibrate::SurfacePoint sp = s.bvh->closest(q);
  Eigen::Index corner = 0;
  sp.barycentric.maxCoeff(&corner);
  return place(partner, Mark{s.head.F(sp.face, corner), Eigen::Vector3d::Zero(), "", -1});
}

ActionResult EditSession::dragCage(int vertex, const Eigen::Vector3d& delta, bool symmetric) {
  Impl& s = *m_impl;
  const State& st = s.state;
  auto fail = [&](const std::string& why) {
    s.lastError = why;
    return ActionResult{false, why};
  };
  if (!st.fit) return fail("place all 56 points before editing the cage");
  const int n = static_cast<int>(st.fit->inputCage.V.rows());
  if (vertex < 0 || vertex >= n)
    return fail("cage vertex " + std::to_string(vertex) + " is out of range (the cage has " +
                std::to_string(n) + ")");
  if (!delta.allFinite()) return fail("the drag is not finite");
  if (delta.norm() > 0.5 * headHeight()) return fail("the drag is longer than half the head");
  State next = st;
  next.drag.row(vertex) += delta.transpose();
  const int partner = symmetric ? mirrorCageVertex(vertex) : -1;
  if (partner >= 0 && partner != vertex)
    next.drag.row(partner) += Eigen::RowVector3d(-delta.x(), delta.y(), delta.z());
  // The edited cage must not fold or turn inside out, and the deformed generic must stay in it
  // (no more vertices outside than before any drag).
  const calibrate::Cage& c0 = st.fit->inputCage;
  const std::string problem = calibrate::cageEditProblem(
      c0, c0.V + next.drag, st.fit->deformed + s.bound.binding.H * next.drag, s.outsideBefore);
  if (!problem.empty()) return fail(problem);
  return commit(std::move(next), "dragged cage vertex " + std::to_string(vertex) +
                                     (partner >= 0 && partner != vertex
                                          ? " and its mirror " + std::to_string(partner)
                                          : std::string()));
}

ActionResult EditSession::undo() {
  Impl& s = *m_impl;
  if (s.undo.empty()) return {false, "nothing to undo"};
  s.redo.push_back(std::move(s.state));
  s.state = std::move(s.undo.back());
  s.undo.pop_back();
  ++s.version;
  autosave();
  return {true, "undone"};
}

ActionResult EditSession::redo() {
  Impl& s = *m_impl;
  if (s.redo.empty()) return {false, "nothing to redo"};
  s.undo.push_back(std::move(s.state));
  s.state = std::move(s.redo.back());
  s.redo.pop_back();
  ++s.version;
  autosave();
  return {true, "redone"};
}

void EditSession::autosave() const {
  const Impl& s = *m_impl;
  if (!s.config.autosave || s.config.out.empty()) return;
  fs::create_directories(s.config.out);
  writePartialLandmarks(s.config.out / "landmarks.autosave.json", s.state.marks,
                        s.config.input.filename().string());
}

namespace {
bool sameFolder(const fs::path& a, const fs::path& b) {
  auto norm = [](const fs::path& p) {
    std::error_code ec;
    fs::path n = fs::weakly_canonical(fs::absolute(p), ec);
    if (ec) n = fs::absolute(p).lexically_normal();
    return n.has_filename() ? n : n.parent_path();  // "out/" names "out"
  };
  return norm(a) == norm(b);
}
}  // namespace

ActionResult EditSession::save(const fs::path& dirIn) {
  Impl& s = *m_impl;
  const fs::path dir = dirIn.empty() ? s.config.out : dirIn;
  if (!hasFit())
    return {false,
            "cannot save the fit: " + std::to_string(calibrate::kLandmarkCount - placedCount()) +
                " points are not placed yet (the autosave keeps the marks)"};
  try {
    // Transactional like fit's --out: the folder is staged beside the target and swapped in
    // whole, so a failed or killed save keeps the previous save intact. The autosave lives in
    // --out too and is carried into the new folder.
    th::StagedFolder staged(dir, std::vector<std::string>{"face.json", "landmarks.autosave.json"},
                            "save");
    writePartialLandmarks(staged.path() / "input_landmarks.json", s.state.marks,
                          s.config.input.filename().string());
    th::Mesh c;
    c.V = cage();
    c.F = s.state.fit->inputCage.F;
    th::writeObj(staged.path() / "edited_cage.obj", c, nullptr,
                 "talkinghead edit: the input's cage with the user's corrections");
    calibrate::Cage edited = s.state.fit->inputCage;
    edited.V = c.V;
    face::writeFittedFaceFolder(staged.path(), s.generic, fitted(), s.bound.binding.cage, edited,
                                s.config.input);
    if (s.config.autosave && sameFolder(dir, s.config.out))
      writePartialLandmarks(staged.path() / "landmarks.autosave.json", s.state.marks,
                            s.config.input.filename().string());
    staged.commit();
  } catch (const std::exception& e) {
    return {false, std::string("save failed: ") + e.what()};
  }
  return {true, "saved " + dir.string()};
}

void writePartialLandmarks(const fs::path& path, const std::vector<std::optional<Mark>>& marks,
                           const std::string& meshName) {
  std::vector<calibrate::MarkedLandmark> points;
  const auto names = calibrate::requiredLandmarkNames();
  for (size_t i = 0; i < marks.size() && i < names.size(); ++i) {
    if (!marks[i]) continue;
    const Mark& m = *marks[i];
    const bool proposed = m.method == "auto";
    points.push_back({{std::string(names[i]), m.vertex, m.position},
                      proposed ? "auto" : "manual",
                      proposed ? m.confidence : -1});
  }
  calibrate::writeMarkedLandmarks(path, points, meshName);
}

std::vector<std::optional<Mark>> readPartialLandmarks(const fs::path& path, const th::Mesh& mesh) {
  // Complete files are checked as `fit` checks them, so a resumed session fits identically.
  const std::vector<std::optional<calibrate::Landmark>> read =
      calibrate::readPartialLandmarks(path, mesh);
  std::vector<std::optional<Mark>> marks(read.size());
  for (size_t i = 0; i < read.size(); ++i)
    if (read[i]) marks[i] = Mark{read[i]->vertex, read[i]->position, "", -1};
  // Untouched proposed points stay "auto" with their confidence (the file is valid by now).
  const nlohmann::json doc = th::readJsonFile(path);
  if (doc.contains("landmarks") && doc["landmarks"].is_array())
    for (const nlohmann::json& item : doc["landmarks"]) {
      if (!item.is_object() || !item.contains("name") || !item["name"].is_string()) continue;
      const int i = landmarkIndex(item["name"].get<std::string>());
      if (i < 0 || !marks[static_cast<size_t>(i)]) continue;
      if (item.value("method", nlohmann::json()) == "auto" && item.contains("confidence") &&
          item["confidence"].is_number()) {
        marks[static_cast<size_t>(i)]->method = "auto";
        marks[static_cast<size_t>(i)]->confidence =
            std::clamp(item["confidence"].get<double>(), 0.0, 1.0);
      }
    }
  return marks;
}

}  // namespace app
