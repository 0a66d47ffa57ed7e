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

Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& d) {
  const Eigen::Vector3d a =
      std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return d.cross(a).normalized();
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
  m_lineHalfWidth = 0.0015 * m_headBox.extent().norm();
  m_guideShift = Eigen::Vector3d(1.1 * m_headBox.extent().x(), 0, 0);
}

int EditScene::columnCount() const {
  return 2 * m_cageVertices + m_headVertices + calibrate::kLandmarkCount;
}

uint32_t EditScene::cagePointVertex(int j) const {
  return static_cast<uint32_t>(m_genericVertices + m_headVertices +
                               8 * static_cast<int>(m_edges.size()) + j);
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
  const int total = G + Hn + 8 * E + C + L;
  m.rest.assign(3 * static_cast<size_t>(total), 0.0f);
  m.cageCount = columnCount();
  m.coefficientCount = 1;
  m.basis.assign(3 * static_cast<size_t>(total), 0.0f);
  engine::SparseRows& cal = m.calibration;
  cal.offsets.reserve(static_cast<size_t>(total) + 1);
  auto single = [&](int column) {
    cal.offsets.push_back(static_cast<uint32_t>(cal.columns.size()));
    cal.columns.push_back(static_cast<uint32_t>(column));
    cal.values.push_back(1.0f);
  };
  // Fitted generic: the binding's rows (zeros dropped: exact).
  const auto& H = session.binding().H;
  for (int i = 0; i < G; ++i) {
    cal.offsets.push_back(static_cast<uint32_t>(cal.columns.size()));
    for (int j = 0; j < C; ++j)
      if (const double w = H(i, j); w != 0.0) {
        cal.columns.push_back(static_cast<uint32_t>(j));
        cal.values.push_back(static_cast<float>(w));
      }
  }
  for (int i = 0; i < Hn; ++i) single(2 * C + i);
  const th::MatX3d cageRef = session.binding().cage.V;
  for (const auto& [a, b] : m_edges) {
    const Eigen::Vector3d d = (cageRef.row(b) - cageRef.row(a)).transpose();
    const Eigen::Vector3d p = anyPerpendicular(d.normalized()), q = d.normalized().cross(p);
    for (const Eigen::Vector3d& o : {p, q})
      for (int s = 0; s < 4; ++s) {
        const int v = static_cast<int>(cal.offsets.size());
        single(C + ((s == 0 || s == 1) ? a : b));
        const double sign = (s == 0 || s == 3) ? 1.0 : -1.0;
        for (int c = 0; c < 3; ++c)
          m.basis[3 * static_cast<size_t>(v) + static_cast<size_t>(c)] =
              static_cast<float>(sign * m_lineHalfWidth * o(c));
      }
  }
  for (int j = 0; j < C; ++j) single(C + j);
  for (int k = 0; k < L; ++k) single(2 * C + Hn + k);
  cal.offsets.push_back(static_cast<uint32_t>(cal.columns.size()));

  // Triangles and corner UVs (v = 0.5: the palette's only row).
  const Eigen::VectorXd dist =
      view.distanceColours && session.hasFit() ? session.distanceToHead() : Eigen::VectorXd();
  const double rampScale = 1.0 / (0.02 * session.headHeight());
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
  const th::MatX3i& HF = session.head().F;
  for (Eigen::Index f = 0; f < HF.rows(); ++f)
    tri(G + HF(f, 0), G + HF(f, 1), G + HF(f, 2), kHeadU, kHeadU, kHeadU);
  for (int e = 0; e < E; ++e)
    for (int r = 0; r < 2; ++r) {
      const int v0 = G + Hn + 8 * e + 4 * r;
      tri(v0, v0 + 1, v0 + 2, kCageU, kCageU, kCageU);
      tri(v0, v0 + 2, v0 + 3, kCageU, kCageU, kCageU);
      tri(v0, v0 + 2, v0 + 1, kCageU, kCageU, kCageU);  // the back side
      tri(v0, v0 + 3, v0 + 2, kCageU, kCageU, kCageU);
    }
  m.textureWidth = kPaletteWidth;
  m.textureHeight = 1;
  m.texture = palette();
  return m;
}

std::vector<float> EditScene::cagePositions(const EditSession& session, const SceneView& view,
                                            const DragPreview& preview) const {
  const int C = m_cageVertices, Hn = m_headVertices;
  std::vector<float> out(3 * static_cast<size_t>(columnCount()), 0.0f);
  const Eigen::Vector3d hidden = m_headBox.center();
  auto put = [&](int column, const Eigen::Vector3d& p) {
    for (int c = 0; c < 3; ++c)
      out[3 * static_cast<size_t>(column) + static_cast<size_t>(c)] = static_cast<float>(p(c));
  };
  // Fitted part: the GPU cage after the fit, else the generic's own cage scaled to the head and
  // set beside it (the guide).
  if (session.hasFit()) {
    const th::MatX3d gpu = session.gpuCage(preview);
    for (int j = 0; j < C; ++j)
      put(j, view.fitted ? Eigen::Vector3d(gpu.row(j).transpose()) : hidden);
  } else {
    const th::MatX3d& gc = session.binding().cage.V;
    const th::Aabb gbox = th::boundingBox(session.generic().mesh.V);
    const double s = m_headHeight / std::max(gbox.extent().y(), 1e-12);
    for (int j = 0; j < C; ++j) {
      const Eigen::Vector3d p =
          (gc.row(j).transpose() - gbox.center()) * s + m_headBox.center() + m_guideShift;
      put(j, view.fitted ? p : hidden);
    }
  }
  const th::MatX3d cage = session.cage(preview);
  for (int j = 0; j < C; ++j)
    put(C + j, view.cage && cage.rows() == C ? Eigen::Vector3d(cage.row(j).transpose()) : hidden);
  const th::MatX3d& HV = session.head().V;
  for (int i = 0; i < Hn; ++i)
    put(2 * C + i, view.head ? Eigen::Vector3d(HV.row(i).transpose()) : hidden);
  const auto& marks = session.marks();
  for (int k = 0; k < calibrate::kLandmarkCount; ++k)
    put(2 * C + Hn + k,
        marks[static_cast<size_t>(k)] ? marks[static_cast<size_t>(k)]->position : hidden);
  return out;
}

engine::FrameInput EditScene::frame(const SceneView& view) const {
  engine::FrameInput f;
  f.coefficients = {view.cage ? 1.0f : 0.0f};
  return f;
}

std::vector<uint32_t> EditScene::markedVertices(const EditSession& session,
                                                const SceneView& view) const {
  std::vector<uint32_t> out;
  const int base = static_cast<int>(cagePointVertex(0)) + m_cageVertices;
  if (view.head) {
    const auto& marks = session.marks();
    for (int k = 0; k < calibrate::kLandmarkCount; ++k)
      if (marks[static_cast<size_t>(k)]) out.push_back(static_cast<uint32_t>(base + k));
  }
  if (view.cage && session.hasFit())
    for (int j = 0; j < m_cageVertices; ++j) out.push_back(cagePointVertex(j));
  if (!session.hasFit() && view.fitted && !view.currentPoint.empty())
    if (const calibrate::Landmark* l = session.generic().landmarks.find(view.currentPoint);
        l && l->vertex >= 0)
      out.push_back(static_cast<uint32_t>(l->vertex));
  return out;
}

}  // namespace app
