#include "calibrate/landmark_proposal.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "calibrate/fit.h"
#include "calibrate/landmark_rules.h"
#include "calibrate/parallel.h"
#include "common/stopwatch.h"

namespace calibrate {
namespace {

th::MatX3i largestComponentFaces(const th::Mesh& m) {
  const std::vector<int> label = th::connectedComponents(m.vertexCount(), m.F);
  std::vector<int> keep;
  for (int f = 0; f < m.F.rows(); ++f)
    if (label[static_cast<size_t>(m.F(f, 0))] == 0) keep.push_back(f);
  th::MatX3i F(static_cast<Eigen::Index>(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i) F.row(static_cast<Eigen::Index>(i)) = m.F.row(keep[i]);
  return F;
}

double rotationDegrees(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp((R.trace() - 1) / 2, -1.0, 1.0)) * 180 / 3.141592653589793;
}

bool isEarPoint(const std::string& n) {
  return n.rfind("10.", 0) == 0;
}

}  // namespace

LandmarkProposal proposeLandmarks(const th::Mesh& head, const th::Mesh& generic,
                                  const Landmarks& genericLandmarks, const ProposalOptions& o) {
  LandmarkProposal out;
  // Stages for the progress callback: frame, fit, rules, anchored fit (+3 when reframed).
  int stagesDone = 0, stagesTotal = 4;
  const auto stage = [&](const char* next) {
    if (o.progress) o.progress(next, stagesDone, stagesTotal);
    ++stagesDone;
  };
  stage("frame search");
  auto t = th::Clock::now();
  const th::MatX3i skinF = largestComponentFaces(generic);
  const AlignTarget skin(generic.V, skinF);
  const AlignTarget target(head.V, head.F);

  GenericShape shape;
  shape.skin = &skin;
  shape.height = headHeight(generic.V, genericLandmarks);
  std::vector<int> vertexOf;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int faceCount = 0;
  for (const Landmark& l : genericLandmarks.points) {
    int v = l.vertex;
    if (v < 0) {  // a position-only generic: its nearest vertex carries the point
      (generic.V.rowwise() - l.position.transpose()).rowwise().squaredNorm().minCoeff(&v);
    }
    vertexOf.push_back(v);
    if (!isEarPoint(l.name)) {
      c += generic.V.row(v).transpose();
      ++faceCount;
    }
  }
  c /= std::max(faceCount, 1);
  double radius = 0;
  for (size_t i = 0; i < vertexOf.size(); ++i)
    if (!isEarPoint(genericLandmarks.points[i].name))
      radius = std::max(radius, (generic.V.row(vertexOf[i]).transpose() - c).norm());
  shape.faceCentre = c;
  shape.faceRadius = 1.05 * radius;
  const double H = shape.height;

  if (o.knownFrame) {
    out.frame.toHead = *o.knownFrame;
    out.frame.faceOverlap = 1;
    out.frame.residual = 0;
  } else {
    out.frame = estimateHeadFrame(target, shape, o.frame);
    // Again from the head brought into the generic's frame by the first answer: the second
    // search starts where an unposed head's would, so a posed head ends where it would have.
    th::MatX3d V2(head.V.rows(), 3);
    for (int i = 0; i < head.V.rows(); ++i)
      V2.row(i) = out.frame.toHead.inverse(head.V.row(i).transpose()).transpose();
    const AlignTarget second(V2, head.F);
    const FrameResult f2 = estimateHeadFrame(second, shape, o.frame);
    const Similarity& T1 = out.frame.toHead;
    Similarity T;
    T.scale = T1.scale * f2.toHead.scale;
    T.R = T1.R * f2.toHead.R;
    T.t = T1.scale * (T1.R * f2.toHead.t) + T1.t;
    out.frame = f2;
    out.frame.toHead = T;
    out.frame.candidates *= 2;
    out.frame.tiltDegrees =
        std::acos(std::clamp((T.R.trace() - 1) / 2, -1.0, 1.0)) * 180 / 3.141592653589793;
  }
  out.frameSeconds = th::secondsSince(t);
  out.headHeight = out.frame.toHead.scale * H;
  const auto pct = [](double v) { return std::to_string(static_cast<int>(std::lround(v * 100))); };
  if (out.frame.faceOverlap < o.minFaceOverlap) {
    out.refusal = "the generic face's best alignment covers only " + pct(out.frame.faceOverlap) +
                  " % of its face region with head surface (at least " + pct(o.minFaceOverlap) +
                  " % needed)";
    return out;
  }
  if (out.frame.residual > o.maxFrameResidual) {
    out.refusal = "the head's shape is too far from a head's: residual " + pct(out.frame.residual) +
                  " % of the head height after alignment";
    return out;
  }
  if (out.frame.tiltDegrees > o.maxTiltDegrees) {
    out.refusal = "the best alignment is rotated " +
                  std::to_string(static_cast<int>(out.frame.tiltDegrees)) +
                  "° from +Y up / face toward +Z (at most " +
                  std::to_string(static_cast<int>(o.maxTiltDegrees)) + "° is resolved)";
    return out;
  }

  t = th::Clock::now();
  // Each point rides on a generic skin point: its landmark vertex, or the closest skin point
  // to its `carriedFrom` position (barycentric on a skin triangle).
  if (!o.carriedFrom.empty() && o.carriedFrom.size() != vertexOf.size())
    throw std::logic_error("ProposalOptions::carriedFrom: one position per landmark");
  std::vector<SurfacePoint> carriedOn(vertexOf.size());
  for (size_t i = 0; i < carriedOn.size(); ++i)
    if (!o.carriedFrom.empty() && o.carriedFrom[i])
      carriedOn[i] = skin.bvh().closest(*o.carriedFrom[i]);
  const auto carriedPoint = [&](const th::MatX3d& V, size_t i) -> Eigen::Vector3d {
    const SurfacePoint& sp = carriedOn[i];
    if (sp.face < 0) return V.row(vertexOf[i]).transpose();
    Eigen::Vector3d q = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) q += sp.barycentric[k] * V.row(skinF(sp.face, k)).transpose();
    return q;
  };
  const auto carry = [&](const NonrigidResult& r) {
    out.points.assign(genericLandmarks.points.size(), {});
    out.fitted = r.V;
    parallelFor(static_cast<long long>(vertexOf.size()), [&](long long i) {
      const size_t u = static_cast<size_t>(i);
      ProposedLandmark& p = out.points[u];
      p.name = genericLandmarks.points[u].name;
      const Eigen::Vector3d carried = out.frame.toHead.apply(carriedPoint(r.V, u));
      const SurfacePoint sp = target.bvh().closest(carried);
      p.position = sp.point;
      int best = 0;
      for (int k = 1; k < 3; ++k)
        if (sp.barycentric[k] > sp.barycentric[best]) best = k;
      p.vertex = head.F(sp.face, best);
      p.gap = sp.distance / out.headHeight;
      p.drift = (carriedPoint(r.V, u) - carriedPoint(r.Vprevious, u)).norm() / H;
      // 1 % of the head height of gap or drift costs a third of the confidence.
      p.confidence = std::exp(-(p.gap + p.drift) / 0.025);
    });
  };
  // Pass 2 runs only when the frame refitted to the rule points turned far from the one the
  // search found: the search's basin was wrong (a rotated head's ICP can settle 10–15° off),
  // and the rule points, found locally, were still right enough to say so.
  for (int pass = 0;; ++pass) {
    const Similarity searched = out.frame.toHead;
    stage("non-rigid fit");
    const NonrigidResult fit = fitNonrigid(generic.V, skinF, target, out.frame.toHead, o.nonrigid);
    // Bend: how much the face's own shape had to change (the rigid part of the move removed).
    {
      th::MatX3d A(faceCount, 3), B(faceCount, 3);
      int r = 0;
      for (size_t i = 0; i < vertexOf.size(); ++i)
        if (!isEarPoint(genericLandmarks.points[i].name)) {
          A.row(r) = generic.V.row(vertexOf[i]);
          B.row(r) = fit.V.row(vertexOf[i]);
          ++r;
        }
      const Similarity S = fitSimilarity(A, B);
      double e = 0;
      for (int i = 0; i < faceCount; ++i)
        e += (S.apply(A.row(i).transpose()) - B.row(i).transpose()).squaredNorm();
      out.bend = std::sqrt(e / std::max(faceCount, 1)) / H;
    }
    // Overlap after the fit: the deformed face region's vertices that lie on the head.
    {
      int all = 0, on = 0;
      for (int f = 0; f < skinF.rows(); f += 3) {
        const int v = skinF(f, 0);
        if ((generic.V.row(v).transpose() - shape.faceCentre).norm() > shape.faceRadius) continue;
        ++all;
        const SurfacePoint sp =
            target.bvh().closest(out.frame.toHead.apply(fit.V.row(v).transpose()));
        on += sp.face >= 0 && !target.onBoundary(sp) &&
              sp.distance / out.frame.toHead.scale < 0.01 * H;
      }
      out.fitOverlap = all > 0 ? static_cast<double>(on) / all : 0;
    }
    out.fitResidual = fit.residual / H;
    if (out.bend > o.maxBend) {
      out.refusal = "the generic face had to bend " + pct(out.bend) +
                    " % of the head height to lie on it (a face bends less than " + pct(o.maxBend) +
                    " %)";
      return out;
    }
    if (out.fitOverlap < o.minFitOverlap) {
      out.refusal = "after fitting, only " + pct(out.fitOverlap) +
                    " % of the generic's face lies on the surface (at least " +
                    pct(o.minFitOverlap) + " % needed)";
      return out;
    }

    carry(fit);
    if (o.rules) {
      std::vector<Eigen::Vector3d> carried;
      std::vector<std::string> names;
      for (const ProposedLandmark& p : out.points) {
        carried.push_back(p.position);
        names.push_back(p.name);
      }
      stage("rules");
      const std::vector<RuleAnchor> anchors =
          findRuleAnchors(head, out.frame.toHead, carried, names, genericLandmarks.positions(),
                          out.headHeight, o.lidRule);
      if (o.anchoredFit && !anchors.empty()) {
        // The frame again, from the anchors alone: the ICP's similarity is pulled by the neck and
        // scalp, which no two heads share (up to 10° of tilt on the shared heads).
        // Each eye ring counts as one point (its centroid), so that the eyes do not outweigh the
        // nose and the ears.
        std::vector<Eigen::Vector3d> ga, ha;
        Eigen::Vector3d ring[2][2] = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()},
                                      {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}};
        int ringCount[2] = {0, 0};
        for (const RuleAnchor& a : anchors) {
          const Eigen::Vector3d g = generic.V.row(vertexOf[static_cast<size_t>(a.index)]);
          if (a.eyeRing) {
            const int side = genericLandmarks.points[static_cast<size_t>(a.index)].position.x() > 0;
            ring[side][0] += g;
            ring[side][1] += a.position;
            ++ringCount[side];
          } else {
            ga.push_back(g);
            ha.push_back(a.position);
          }
        }
        for (int side = 0; side < 2; ++side)
          if (ringCount[side] > 0) {
            ga.push_back(ring[side][0] / ringCount[side]);
            ha.push_back(ring[side][1] / ringCount[side]);
          }
        if (o.anchorFrame && ga.size() >= 6) {
          th::MatX3d A(static_cast<Eigen::Index>(ga.size()), 3), B(A.rows(), 3);
          for (size_t k = 0; k < ga.size(); ++k) {
            A.row(static_cast<Eigen::Index>(k)) = ga[k].transpose();
            B.row(static_cast<Eigen::Index>(k)) = ha[k].transpose();
          }
          Similarity S = fitSimilarity(A, B);
          if (o.anchorFrameKeepsScale) {
            S.scale = out.frame.toHead.scale;
            S.t = B.colwise().mean().transpose() - S.scale * (S.R * A.colwise().mean().transpose());
          }
          out.frame.toHead = S;
          out.headHeight = out.frame.toHead.scale * H;
        }
        std::vector<NonrigidAnchor> na;
        for (const RuleAnchor& a : anchors)
          na.push_back(
              {vertexOf[static_cast<size_t>(a.index)], out.frame.toHead.inverse(a.position)});
        stage("anchored fit");
        carry(fitNonrigid(generic.V, skinF, target, out.frame.toHead, o.nonrigid, na));
      }
      for (const RuleAnchor& a : anchors) {
        ProposedLandmark& p = out.points[static_cast<size_t>(a.index)];
        p.position = a.position;
        p.vertex = a.vertex;
        p.rule = a.rule;
        p.gap = 0;
      }
    }
    if (pass == 0 &&
        rotationDegrees(searched.R.transpose() * out.frame.toHead.R) > o.maxFrameShiftDegrees) {
      out.reframed = true;
      stagesDone = std::max(stagesDone, 4);
      stagesTotal = 7;
      continue;
    }
    break;
  }
  out.skinFaces = skinF;
  if (o.progress) o.progress("done", stagesTotal, stagesTotal);
  out.fitSeconds = th::secondsSince(t);
  return out;
}

}  // namespace calibrate
