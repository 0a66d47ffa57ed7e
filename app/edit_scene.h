#pragma once
// What `talkinghead edit` draws, as ONE engine::DeformableMesh whose calibration map carries
// every part, so a drag is one setControlPoints() and the next frame shows it:
//
//   part            vertices              row of the map (columns of the "cage" vector)
//   fitted generic  #G                    e(2C + i) + H_k(i, ·) on columns [0, C)
//   cage wireframe  #C                    e(C + j); its edges are the mesh's lines
//   head            #V_head               e(2C + #G + i)
//   landmark points 56                    e(2C + #G + #V_head + k) (point overlay)
//
// Columns: [0, C) the drag in progress (S·delta on the dragged vertex and its mirror, else 0),
// [C, 2C) the edited input cage, [2C, 2C + #G) the committed fitted positions
// (EditSession::fitted(), exact), then the head and the marks. So a committed state is drawn
// exactly, and a drag in progress adds H_k·(S·delta) on the GPU in the very next frame, where
// H_k keeps each row's kPreviewWeights largest weights (it misses only the dragged vertex's
// smallest weights; the release commits the exact H·D). A full dense H·C' per frame is
// 13 M multiply-adds for the default face, too slow for lavapipe at 60 fps.
//
// Parts (engine::MeshPart): fitted, cage (lines only), head. A hidden part is not drawn
// (visibleParts) and its columns collapse to one point; the head is frozen: a drag reuses its
// pixels instead of redrawing it (Renderer::setFrozenParts). Colours come from a small palette
// texture addressed by corner UVs: a distance ramp for the fitted face (its distance to the head, 0
// … 5 % of the head height), and flat colours for the head, the cage and the generic guide. Before
// the fit, the fitted part shows the generic itself (scaled to the head, beside it) as a guide with
// the current point marked.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "edit_session.h"
#include "engine/camera.h"
#include "engine/deformable_mesh.h"

namespace app {

struct SceneView {
  bool head = true, fitted = true, cage = true;
  bool distanceColours = true;
  std::string currentPoint;  // marked on the guide before the fit
};

class EditScene {
 public:
  explicit EditScene(const EditSession& session);

  // The mesh with the current colours (re-upload after an action to refresh the distance
  // colours; drags alone only need cagePositions()).
  engine::DeformableMesh mesh(const EditSession& session, const SceneView& view) const;
  std::vector<float> cagePositions(const EditSession& session, const SceneView& view,
                                   const DragPreview& preview = {}) const;
  // Changes exactly when mesh() would return other colours (the rest is the same mesh).
  long colourKey(const EditSession& session, const SceneView& view) const;
  std::vector<uint32_t> markedVertices(const EditSession& session, const SceneView& view) const;
  // What the camera frames: the head, and the guide beside it before the fit.
  engine::Box box(const EditSession& session) const;
  int columnCount() const;
  uint32_t fittedVertex(int i) const { return static_cast<uint32_t>(i); }
  static constexpr int kPreviewWeights = 48;
  // mesh()'s parts (engine::MeshPart), in this order, and the bits that show them.
  static constexpr uint32_t kFittedPart = 1u << 0, kCagePart = 1u << 1, kHeadPart = 1u << 2;
  static uint32_t visibleParts(const SceneView& view) {
    return (view.fitted ? kFittedPart : 0u) | (view.cage ? kCagePart : 0u) |
           (view.head ? kHeadPart : 0u);
  }
  // Parts that drags never move: the renderer keeps their pixels (Renderer::setFrozenParts).
  static constexpr uint32_t kStaticParts = kHeadPart;

 private:
  int m_genericVertices = 0, m_headVertices = 0, m_cageVertices = 0;
  std::vector<std::array<int, 2>> m_edges;
  double m_headHeight = 1;
  Eigen::Vector3d m_guideShift = Eigen::Vector3d::Zero();
  th::Aabb m_headBox;
  // fitted() for the session version it was computed for (H·D is a large product).
  mutable int m_fittedVersion = -1;
  mutable th::MatX3d m_fitted;
  const th::MatX3d& fitted(const EditSession& session) const;
  // H_k's rows (the session's H never changes), built on the first mesh(): the partial sorts
  // were half of every colour refresh.
  mutable std::vector<std::vector<std::pair<uint32_t, float>>> m_previewRows;
};

}  // namespace app
