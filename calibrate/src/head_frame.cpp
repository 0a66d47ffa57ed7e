#include "calibrate/head_frame.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "calibrate/parallel.h"

namespace calibrate {
namespace {

unsigned long long edgeKey(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<unsigned long long>(static_cast<unsigned>(a)) << 32) |
         static_cast<unsigned>(b);
}

struct Pairs {
  th::MatX3d src, dst;  // generic point, head point (generic frame, head frame)
  double score = 0;     // truncated mean square, fraction² of the height
  double overlap = 0;   // face samples on the head
};

Eigen::Matrix3d eulerYXZ(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

// Centroid and RMS radius of samples.
std::pair<Eigen::Vector3d, double> spread(const th::MatX3d& P) {
  const Eigen::Vector3d c = P.colwise().mean().transpose();
  double r2 = 0;
  for (int i = 0; i < P.rows(); ++i) r2 += (P.row(i).transpose() - c).squaredNorm();
  return {c, std::sqrt(r2 / std::max<Eigen::Index>(P.rows(), 1))};
}

struct Correspondence {
  Eigen::Vector3d other = Eigen::Vector3d::Zero();
  double distance = 0;
  bool ok = false;
};

// One ICP round's pairs for transform T: generic samples → head, head samples → generic.
Pairs makePairs(const AlignTarget& head, const GenericShape& generic, const SurfaceSamples& gs,
                const std::vector<char>& gFace, const SurfaceSamples& hs, const Similarity& T,
                const FrameOptions& o, bool faceOnly) {
  const int ng = static_cast<int>(gs.P.rows()), nh = static_cast<int>(hs.P.rows());
  std::vector<Correspondence> fwd(static_cast<size_t>(ng)), bwd(static_cast<size_t>(nh));
  parallelFor(ng, [&](long long i) {
    const Eigen::Vector3d y = T.apply(gs.P.row(i).transpose());
    const SurfacePoint sp = head.bvh().closest(y);
    Correspondence& c = fwd[static_cast<size_t>(i)];
    c.other = sp.point;
    c.distance = sp.distance / T.scale;
    c.ok = sp.face >= 0 && head.normal(sp.face).dot(T.R * gs.N.row(i).transpose()) > 0.5 &&
           !head.onBoundary(sp) && (!faceOnly || gFace[static_cast<size_t>(i)]);
  });
  parallelFor(nh, [&](long long i) {
    const Eigen::Vector3d x = T.inverse(hs.P.row(i).transpose());
    const SurfacePoint sp = generic.skin->bvh().closest(x);
    Correspondence& c = bwd[static_cast<size_t>(i)];
    c.other = sp.point;
    c.distance = sp.distance;
    const Eigen::Vector3d n = head.normalSign() * hs.N.row(i).transpose();
    c.ok = sp.face >= 0 && generic.skin->normal(sp.face).dot(T.R.transpose() * n) > 0.5 &&
           !generic.skin->onBoundary(sp) &&
           (!faceOnly || (sp.point - generic.faceCentre).norm() < generic.faceRadius);
  });
  const double cap = o.truncation * generic.height;
  Pairs p;
  double score = 0;
  int faceAll = 0, faceOn = 0;
  for (int i = 0; i < ng; ++i) {
    const Correspondence& c = fwd[static_cast<size_t>(i)];
    const double e = c.ok ? std::min(c.distance, cap) : cap;
    score += e * e / ng;
    if (gFace[static_cast<size_t>(i)]) {
      ++faceAll;
      faceOn += c.ok && c.distance < o.onSurface * generic.height;
    }
  }
  for (int i = 0; i < nh; ++i) {
    const Correspondence& c = bwd[static_cast<size_t>(i)];
    const double e = c.ok ? std::min(c.distance, cap) : cap;
    score += e * e / nh;
  }
  p.score = score / 2 / (generic.height * generic.height);
  p.overlap = faceAll > 0 ? static_cast<double>(faceOn) / faceAll : 0;
  // Trimmed: the best 75 % of generic→head pairs (the generic's neck and scalp may have no
  // counterpart) and 60 % of head→generic ones (a scan may carry shoulders, hair, a plinth).
  const auto keep = [](const std::vector<Correspondence>& cs, double share) {
    std::vector<double> d;
    for (const Correspondence& c : cs)
      if (c.ok) d.push_back(c.distance);
    if (d.empty()) return -1.0;
    const size_t k = std::min(d.size() - 1, static_cast<size_t>(share * cs.size()));
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    return d[k];
  };
  const double fCut = keep(fwd, 0.75), bCut = keep(bwd, 0.6);
  std::vector<Eigen::Vector3d> src, dst;
  for (int i = 0; i < ng; ++i) {
    const Correspondence& c = fwd[static_cast<size_t>(i)];
    // The face region counts faceWeight times: the face, not the skull and neck, carries
    // the landmarks, and whole-head proportions differ more between heads than faces do.
    const int copies = gFace[static_cast<size_t>(i)] ? o.faceWeight : 1;
    if (c.ok && c.distance <= fCut)
      for (int k = 0; k < copies; ++k) {
        src.push_back(gs.P.row(i).transpose());
        dst.push_back(c.other);
      }
  }
  for (int i = 0; i < nh; ++i) {
    const Correspondence& c = bwd[static_cast<size_t>(i)];
    if (c.ok && c.distance <= bCut) {
      src.push_back(c.other);
      dst.push_back(hs.P.row(i).transpose());
    }
  }
  p.src.resize(static_cast<Eigen::Index>(src.size()), 3);
  p.dst.resize(static_cast<Eigen::Index>(dst.size()), 3);
  for (size_t i = 0; i < src.size(); ++i) {
    p.src.row(static_cast<Eigen::Index>(i)) = src[i];
    p.dst.row(static_cast<Eigen::Index>(i)) = dst[i];
  }
  return p;
}

struct Candidate {
  Similarity T;
  double score = 1e300, overlap = 0;
};

// Mean truncated square distance of the head's samples, mirrored in the generic's mid-plane
// (x = faceCentre.x in the generic's frame), to the head: 0 for a symmetric head in its frame;
// a roll or yaw away from it shows, which the ICP's own residual hardly does.
double asymmetry(const AlignTarget& head, const GenericShape& generic, const SurfaceSamples& hs,
                 const Similarity& T, const FrameOptions& o) {
  const int n = static_cast<int>(hs.P.rows());
  std::vector<double> e(static_cast<size_t>(n));
  const double cap = o.truncation * generic.height;
  parallelFor(n, [&](long long i) {
    Eigen::Vector3d q = T.inverse(hs.P.row(i).transpose());
    q.x() = 2 * generic.faceCentre.x() - q.x();
    const SurfacePoint sp = head.bvh().closest(T.apply(q));
    e[static_cast<size_t>(i)] = std::min(sp.distance / T.scale, cap);
  });
  double s = 0;
  for (const double d : e) s += d * d / n;
  return s / (generic.height * generic.height);
}

Candidate runIcp(const AlignTarget& head, const GenericShape& generic, const SurfaceSamples& gs,
                 const std::vector<char>& gFace, const SurfaceSamples& hs, Similarity T,
                 int iterations, const FrameOptions& o, bool faceOnly = false) {
  Candidate best;
  for (int it = 0; it <= iterations; ++it) {
    const Pairs p = makePairs(head, generic, gs, gFace, hs, T, o, faceOnly);
    if (p.score < best.score || faceOnly) best = {T, p.score, p.overlap};
    if (it == iterations || p.src.rows() < 10) break;
    const Similarity next = fitSimilarity(p.src, p.dst);
    // A similarity that collapses or explodes (a degenerate pairing) ends this candidate.
    if (!(next.scale > 0.2 * T.scale && next.scale < 5 * T.scale)) break;
    T = next;
  }
  return best;
}

std::vector<char> faceRegion(const SurfaceSamples& gs, const GenericShape& g) {
  std::vector<char> in(static_cast<size_t>(gs.P.rows()));
  for (int i = 0; i < gs.P.rows(); ++i)
    in[static_cast<size_t>(i)] = (gs.P.row(i).transpose() - g.faceCentre).norm() < g.faceRadius;
  return in;
}

}  // namespace

Similarity fitSimilarity(const th::MatX3d& src, const th::MatX3d& dst) {
  Similarity T;
  if (src.rows() < 3 || src.rows() != dst.rows()) return T;
  const Eigen::Matrix<double, 3, Eigen::Dynamic> a = src.transpose(), b = dst.transpose();
  const Eigen::Matrix4d M = Eigen::umeyama(a, b, true);
  const double s = M.block<3, 3>(0, 0).determinant();
  if (!(s > 0) || !M.allFinite()) {
    T.t = b.rowwise().mean() - a.rowwise().mean();
    return T;
  }
  T.scale = std::cbrt(s);
  T.R = M.block<3, 3>(0, 0) / T.scale;
  T.t = M.block<3, 1>(0, 3);
  return T;
}

AlignTarget::AlignTarget(const th::MatX3d& V, const th::MatX3i& F) : m_bvh(V, F) {
  // Directed edges without their opposite are open; an edge used once either way is open.
  std::unordered_map<unsigned long long, int> uses;
  uses.reserve(static_cast<size_t>(F.rows()) * 3);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++uses[edgeKey(F(f, k), F(f, (k + 1) % 3))];
  m_openVertex.assign(static_cast<size_t>(V.rows()), 0);
  for (const auto& [key, n] : uses)
    if (n == 1) {
      m_openEdges.insert(key);
      m_openVertex[static_cast<size_t>(key >> 32)] = 1;
      m_openVertex[static_cast<size_t>(key & 0xffffffffULL)] = 1;
    }
  // Outward when the area-weighted normals point away from the centroid on the whole.
  const Eigen::Vector3d c = V.colwise().mean().transpose();
  double s = 0;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), d = V.row(F(f, 2));
    s += (b - a).cross(d - a).dot((a + b + d) / 3 - c);
  }
  m_sign = s < 0 ? -1 : 1;
}

Eigen::Vector3d AlignTarget::normal(int face) const {
  return m_sign * faceNormal(m_bvh.vertices(), m_bvh.faces(), face);
}

bool AlignTarget::onBoundary(const SurfacePoint& p) const {
  if (p.face < 0) return true;
  const th::MatX3i& F = m_bvh.faces();
  constexpr double eps = 1e-7;
  for (int k = 0; k < 3; ++k) {
    const int v = F(p.face, k);
    if (p.barycentric[k] > 1 - eps && m_openVertex[static_cast<size_t>(v)]) return true;
    // On the edge opposite corner k.
    if (p.barycentric[k] < eps &&
        m_openEdges.count(edgeKey(F(p.face, (k + 1) % 3), F(p.face, (k + 2) % 3))))
      return true;
  }
  return false;
}

FrameResult estimateHeadFrame(const AlignTarget& head, const GenericShape& generic,
                              const FrameOptions& o) {
  const TriangleBvh& gb = generic.skin->bvh();
  const SurfaceSamples gCoarse = sampleSurface(gb.vertices(), gb.faces(), o.coarseSamples);
  const SurfaceSamples gFine = sampleSurface(gb.vertices(), gb.faces(), o.fineSamples);
  const SurfaceSamples hCoarse =
      sampleSurface(head.bvh().vertices(), head.bvh().faces(), o.coarseSamples);
  const SurfaceSamples hFine =
      sampleSurface(head.bvh().vertices(), head.bvh().faces(), o.fineSamples);
  FrameResult result;
  if (gFine.P.rows() == 0 || hFine.P.rows() == 0) return result;
  const std::vector<char> faceCoarse = faceRegion(gCoarse, generic),
                          faceFine = faceRegion(gFine, generic);
  const auto [gc, gr] = spread(gFine.P);
  const auto [hc, hr] = spread(hFine.P);

  const double a = o.maxTiltDegrees * 2 / 3 * std::numbers::pi / 180;
  std::vector<Candidate> coarse;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) {
        Similarity T;
        T.R = eulerYXZ(i * a, j * a, k * a);
        T.scale = hr / gr;
        T.t = hc - T.scale * (T.R * gc);
        Candidate c = runIcp(head, generic, gCoarse, faceCoarse, hCoarse, T, o.coarseIterations, o);
        c.score += asymmetry(head, generic, hCoarse, c.T, o);
        coarse.push_back(c);
      }
  result.candidates = static_cast<int>(coarse.size());
  std::sort(coarse.begin(), coarse.end(),
            [](const Candidate& x, const Candidate& y) { return x.score < y.score; });
  Candidate best;
  for (int c = 0; c < std::min<int>(o.refined, static_cast<int>(coarse.size())); ++c) {
    Candidate r = runIcp(head, generic, gFine, faceFine, hFine, coarse[static_cast<size_t>(c)].T,
                         o.fineIterations, o);
    r.score += asymmetry(head, generic, hFine, r.T, o);
    if (r.score < best.score) best = r;
  }
  // Then the face alone decides: the generic's face region against what it lies on (the
  // skull and neck, whose proportions differ most between heads, no longer pull it).
  if (o.faceIterations > 0) {
    const Candidate f =
        runIcp(head, generic, gFine, faceFine, hFine, best.T, o.faceIterations, o, true);
    best.T = f.T;
    best.overlap = f.overlap;
  }
  result.toHead = best.T;
  result.residual = std::sqrt(best.score);
  result.faceOverlap = best.overlap;
  const double cosAngle = std::clamp((best.T.R.trace() - 1) / 2, -1.0, 1.0);
  result.tiltDegrees = std::acos(cosAngle) * 180 / std::numbers::pi;
  return result;
}

}  // namespace calibrate
