#include "edit_scene.h"

#include <algorithm>
#include <set>

namespace app {
namespace {

// Palette: a distance ramp in [0, 128), then flat blocks wide enough to survive the mip chain.
constexpr int kPaletteWidth = 256;
constexpr float kSkinU = 144.0f / kPaletteWidth, kHeadU = 176.0f / kPaletteWidth,
                kCageU = 208.0f / kPaletteWidth, kGuideU = 240.0f / kPaletteWidth;

std::vector<uint8_t> palette() {
  std::vector<uint8_t> p(kPaletteWidth * 4, 255);
  auto set = [&](int x, float r, float g, float b) {
    p[4 * x] = static_cast<uint8_t>(std::clamp(r, 0.0f, 1.0f) * 255);
    p[4 * x + 1] = static_cast<uint8_t>(std::clamp(g, 0.0f, 1.0f) * 255);
    p[4 * x + 2] = static_cast<uint8_t>(std::clamp(b, 0.0f, 1.0f) * 255);
  };
  for (int x = 0; x < 128; ++x) {  // blue (on the head) → green → red (2 % of its height off)
    const float t = static_cast<float>(x) / 127.0f;
    if (t < 0.5f)
      set(x, 0.2f, 0.35f + 1.1f * t, 0.95f - 1.5f * t);
    else
      set(x, 0.2f + 1.6f * (t - 0.5f), 0.9f - 1.4f * (t - 0.5f), 0.2f);
  }
  for (int x = 128; x < 160; ++x) set(x, 0.80f, 0.60f, 0.50f);  // skin (plain fitted face)
  for (int x = 160; x < 192; ++x) set(x, 0.62f, 0.66f, 0.72f);  // head: cool grey
  for (int x = 192; x < 224; ++x) set(x, 1.00f, 0.85f, 0.20f);  // cage: amber
  for (int x = 224; x < 256; ++x) set(x, 0.70f, 0.75f, 0.55f);  // the generic guide
  return p;
}

}  // namespace

EditScene::EditScene(const EditSession& session) {
  const calibrate::Cage& gc = session.binding().cage;
  m_genericVertices = static_cast<int>(session.generic().mesh.V.rows());
  m_headVertices = static_cast<int>(session.head().V.rows());
  m_cageVertices = static_cast<int>(gc.V.rows());
  std::set<std::array<int, 2>> edges;
  for (Eigen::Index f = 0; f < gc.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = gc.F(f, k), b = gc.F(f, (k + 1) % 3);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  m_edges.assign(edges.begin(), edges.end());
  m_headBox = th::boundingBox(session.head().V);
  m_headHeight = m_headBox.extent().y();
  m_guideShift = Eigen::Vector3d(1.1 * m_headBox.extent().x(), 0, 0);
}

int EditScene::columnCount() const {
  return 2 * m_cageVertices + m_genericVertices + m_headVertices + calibrate::kLandmarkCount;
}

const th::MatX3d& EditScene::fitted(const EditSession& session) const {
  if (m_fittedVersion != session.version() || m_fitted.rows() == 0) {
    m_fitted = session.fitted();
    m_fittedVersion = session.version();
  }
  return m_fitted;
}

engine::Box EditScene::box(const EditSession& session) const {
  engine::Box b;
  const Eigen::Vector3d hi =
      session.hasFit() ? m_headBox.max : Eigen::Vector3d(m_headBox.max + m_guideShift);
  for (int c = 0; c < 3; ++c) {
    b.min[static_cast<size_t>(c)] = static_cast<float>(m_headBox.min(c));
    b.max[static_cast<size_t>(c)] = static_cast<float>(hi(c));
  }
  return b;
}

engine::DeformableMesh EditScene::mesh(const EditSession& session, const SceneView& view) const {
  engine::DeformableMesh m;
  const int G = m_genericVertices, Hn = m_headVertices, C = m_cageVertices;
  const int E = static_cast<int>(m_edges.size());
  const int L = calibrate::kLandmarkCount;
  const int total = G + C + Hn + L;
  m.rest.assign(3 * static_cast<size_t>(total), 0.0f);
  m.controlPointCount = columnCount();
  engine::SparseRows& cal = m.controlMap;
  cal.offsets.reserve(static_cast<size_t>(total) + 1);
  auto single = [&](int column) {
    cal.offsets.push_back(static_cast<uint32_t>(cal.columns.size()));
    cal.columns.push_back(static_cast<uint32_t>(column));
    cal.values.push_back(1.0f);
  };
  // Fitted generic: its committed position plus the largest weights of its row of H.
  if (m_previewRows.size() != static_cast<size_t>(G)) {
    const auto& H = session.binding().H;
    std::vector<int> order(static_cast<size_t>(C));
    const int k = std::min(kPreviewWeights, C);
    m_previewRows.assign(static_cast<size_t>(G), {});
    for (int i = 0; i < G; ++i) {
      for (int j = 0; j < C; ++j) order[static_cast<size_t>(j)] = j;
      std::partial_sort(order.begin(), order.begin() + k, order.end(),
                        [&](int a, int b) { return std::abs(H(i, a)) > std::abs(H(i, b)); });
      for (int t = 0; t < k; ++t)
        if (const double w = H(i, order[static_cast<size_t>(t)]); w != 0.0)
          m_previewRows[static_cast<size_t>(i)].emplace_back(
              static_cast<uint32_t>(order[static_cast<size_t>(t)]), static_cast<float>(w));
    }
  }
  for (int i = 0; i < G; ++i) {
    single(2 * C + i);
    for (const auto& [column, weight] : m_previewRows[static_cast<size_t>(i)]) {
      cal.columns.push_back(column);
      cal.values.push_back(weight);
    }
  }
  for (int j = 0; j < C; ++j) single(C + j);  // the cage's vertices, ends of its wireframe lines
  for (int i = 0; i < Hn; ++i) single(2 * C + G + i);
  for (int l = 0; l < L; ++l) single(2 * C + G + Hn + l);
  cal.offsets.push_back(static_cast<uint32_t>(cal.columns.size()));

  // Triangles and corner UVs (v = 0.5: the palette's only row).
  Eigen::VectorXd dist;
  if (view.distanceColours && session.hasFit()) {
    const th::MatX3d& V = fitted(session);
    dist.resize(V.rows());
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      dist[i] = session.headBvh().closest(V.row(i).transpose()).distance;
  }
  const double rampScale = 1.0 / (0.05 * session.headHeight());
  auto uOfFitted = [&](int v) {
    if (!session.hasFit()) return kGuideU;
    if (dist.size() == 0) return kSkinU;
    const double t = std::clamp(dist[v] * rampScale, 0.0, 1.0);
    return static_cast<float>((0.5 + 126.0 * t) / kPaletteWidth);
  };
  auto tri = [&](int a, int b, int c, float ua, float ub, float uc) {
    for (int v : {a, b, c}) m.triangles.push_back(static_cast<uint32_t>(v));
    for (float u : {ua, ub, uc}) m.cornerUv.insert(m.cornerUv.end(), {u, 0.5f});
  };
  const th::MatX3i& GF = session.generic().mesh.F;
  for (Eigen::Index f = 0; f < GF.rows(); ++f)
    tri(GF(f, 0), GF(f, 1), GF(f, 2), uOfFitted(GF(f, 0)), uOfFitted(GF(f, 1)),
        uOfFitted(GF(f, 2)));
  const int headFirst = G + C;
  const th::MatX3i& HF = session.head().F;
  for (Eigen::Index f = 0; f < HF.rows(); ++f)
    tri(headFirst + HF(f, 0), headFirst + HF(f, 1), headFirst + HF(f, 2), kHeadU, kHeadU, kHeadU);
  m.textureWidth = kPaletteWidth;
  m.textureHeight = 1;
  m.texture = palette();
  for (const auto& [a, b] : m_edges)
    m.lines.insert(m.lines.end(), {static_cast<uint32_t>(G + a), static_cast<uint32_t>(G + b)});
  m.lineColor = {0.80f, 0.64f, 0.16f,
                 1.0f};  // a darker amber than the palette's cage entry: unlit lines read brighter
  const auto fittedTriangles = static_cast<uint32_t>(GF.rows());
  m.parts = {{0, fittedTriangles, 0, 0},
             {fittedTriangles, 0, 0, static_cast<uint32_t>(E)},
             {fittedTriangles, static_cast<uint32_t>(HF.rows()), 0, 0}};
  return m;
}

std::vector<float> EditScene::cagePositions(const EditSession& session, const SceneView& view,
                                            const DragPreview& preview) const {
  const int C = m_cageVertices, G = m_genericVertices, Hn = m_headVertices;
  std::vector<float> out(3 * static_cast<size_t>(columnCount()), 0.0f);
  const Eigen::Vector3d hidden = m_headBox.center();
  auto put = [&](int column, const Eigen::Vector3d& p) {
    for (int c = 0; c < 3; ++c)
      out[3 * static_cast<size_t>(column) + static_cast<size_t>(c)] = static_cast<float>(p(c));
  };
  // The drag in progress, in fitted (rescaled) units.
  if (session.hasFit() && view.fitted && preview.vertex >= 0 && preview.vertex < C) {
    const Eigen::Vector3d s = session.rescaleFactor();
    put(preview.vertex, preview.delta.cwiseProduct(s));
    const int partner = preview.symmetric ? session.mirrorCageVertex(preview.vertex) : -1;
    if (partner >= 0 && partner != preview.vertex)
      put(partner, Eigen::Vector3d(-preview.delta.x(), preview.delta.y(), preview.delta.z())
                       .cwiseProduct(s));
  }
  const th::MatX3d cage = session.cage(preview);
  for (int j = 0; j < C; ++j)
    put(C + j, view.cage && cage.rows() == C ? Eigen::Vector3d(cage.row(j).transpose()) : hidden);
  // Fitted part: the committed fit, else the generic scaled to the head beside it (the guide).
  if (!view.fitted) {
    for (int i = 0; i < G; ++i) put(2 * C + i, hidden);
  } else if (session.hasFit()) {
    const th::MatX3d& V = fitted(session);
    for (int i = 0; i < G; ++i) put(2 * C + i, V.row(i).transpose());
  } else {
    const th::MatX3d& GV = session.generic().mesh.V;
    const th::Aabb gbox = th::boundingBox(GV);
    const double s = m_headHeight / std::max(gbox.extent().y(), 1e-12);
    for (int i = 0; i < G; ++i)
      put(2 * C + i,
          (GV.row(i).transpose() - gbox.center()) * s + m_headBox.center() + m_guideShift);
  }
  const th::MatX3d& HV = session.head().V;
  for (int i = 0; i < Hn; ++i)
    put(2 * C + G + i, view.head ? Eigen::Vector3d(HV.row(i).transpose()) : hidden);
  const auto& marks = session.marks();
  for (int l = 0; l < calibrate::kLandmarkCount; ++l)
    put(2 * C + G + Hn + l,
        marks[static_cast<size_t>(l)] ? marks[static_cast<size_t>(l)]->position : hidden);
  return out;
}

long EditScene::colourKey(const EditSession& session, const SceneView& view) const {
  if (!session.hasFit()) return -1;
  if (!view.distanceColours) return -2;
  return session.version();
}

std::vector<uint32_t> EditScene::markedVertices(const EditSession& session,
                                                const SceneView& view) const {
  std::vector<uint32_t> out;
  const int base = m_genericVertices + m_cageVertices + m_headVertices;
  if (view.head) {
    const auto& marks = session.marks();
    for (int l = 0; l < calibrate::kLandmarkCount; ++l)
      if (marks[static_cast<size_t>(l)]) out.push_back(static_cast<uint32_t>(base + l));
  }
  if (!session.hasFit() && view.fitted && !view.currentPoint.empty())
    if (const calibrate::Landmark* l = session.generic().landmarks.find(view.currentPoint);
        l && l->vertex >= 0)
      out.push_back(static_cast<uint32_t>(l->vertex));
  return out;
}

}  // namespace app
