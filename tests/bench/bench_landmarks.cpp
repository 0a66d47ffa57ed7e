// bench_landmarks: automatic landmarks (issue 19) against the shared heads' marks and against
// warped, re-triangulated copies of the generic (whose true points are known). Not a test:
// prints tables, run by hand on a quiet machine.
//
//   bench_landmarks [--generic FACE] [--heads a,b,...] [--poses N] [--seed S] [--no-unseen]
//                   [--no-refuse] [--no-rules] [--no-lid-rule] [--no-anchored-fit]
//                   [--no-anchor-frame] [--anchor-frame-scale] [--anchor-weight W] [--fit DIR]
//                   [--learn OUT] [--no-proposal-table] [--pose-detail] [--frame-refined N]
//                   [--frame-fine N]
//
// Per head: per-point error median / p90 / max as % of the head height (top of head to 2.1, the
// file's head_height_top_to_2.1), the worst points, wall time. Then per point over all heads
// (median, max), and, with --poses N > 0, the same heads under N random poses each (rotation
// within ±30° about a random axis, scale 0.01–100×, translation), errors measured after undoing
// the pose. With --fit DIR, each shared head is also fitted twice with `talkinghead fit` (into
// DIR/<head>/{hand,auto}): from its marks and from `--landmarks auto`, and the outer-skin
// fit→input mean distance (report.json quality.outer_skin.a_to_b.percent_of_height.mean), its
// ratio and the inverted triangles are printed.
//
// With --learn OUT: where on the generic the shared heads' marks sit. Each shared head is
// proposed from the generic's landmark vertices; each true point, taken into the generic's
// frame, is projected onto the fitted generic and read back on the generic at rest (the same
// triangle and barycentric). The mean over the heads is the point's `carriedFrom`
// (landmark_proposal.h). Printed: every head proposed again from the mean over the *other*
// heads (leave one out), against the proposal from the landmark vertices; OUT (a landmarks file
// of positions on the generic, the face folder's `proposal`, face.h) gets the mean over all.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "calibrate/fit.h"
#include "calibrate/landmark_proposal.h"
#include "calibrate/triangle_bvh.h"
#include "common/json_file.h"
#include "common/obj_io.h"
#include "common/stopwatch.h"
#include "face/face.h"
#include "synthetic_head.h"

namespace {
namespace fs = std::filesystem;
const fs::path kShared = TH_SHARED_DIR;

struct Head {
  std::string name;
  th::Mesh mesh;
  calibrate::Landmarks truth;
  double height = 1;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double x = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(x);
  return i + 1 < v.size() ? v[i] + (x - static_cast<double>(i)) * (v[i + 1] - v[i]) : v[i];
}

struct Run {
  std::vector<double> err;  // % of the head height, canonical order
  double seconds = 0;
  std::string refusal;
  calibrate::LandmarkProposal proposal;
};

calibrate::ProposalOptions gOptions;

Run run(const Head& h, const th::Mesh& mesh, const face::Face& generic, const Eigen::Matrix3d& R,
        double s, const Eigen::Vector3d& t) {
  Run r;
  const auto t0 = th::Clock::now();
  r.proposal = calibrate::proposeLandmarks(mesh, generic.mesh, generic.landmarks, gOptions);
  r.seconds = th::secondsSince(t0);
  r.refusal = r.proposal.refusal;
  if (!r.refusal.empty()) return r;
  for (size_t i = 0; i < r.proposal.points.size(); ++i) {
    const Eigen::Vector3d back = R.transpose() * (r.proposal.points[i].position - t) / s;
    r.err.push_back(100 * (back - h.truth.points[i].position).norm() / h.height);
  }
  return r;
}

// The true points on the generic at rest, read through the head's proposal (see --learn).
std::vector<Eigen::Vector3d> truthOnGeneric(const Head& h, const face::Face& generic,
                                            const calibrate::LandmarkProposal& p) {
  // On the outer skin only: a mark must not be read back from the mouth bag or a socket.
  const std::vector<face::VertexKind> kind =
      face::vertexKinds(generic.manifest.parts, generic.mesh.vertexCount());
  std::vector<int> outer;
  for (int f = 0; f < p.skinFaces.rows(); ++f) {
    bool all = true;
    for (int k = 0; k < 3; ++k)
      all = all && kind[static_cast<size_t>(p.skinFaces(f, k))] == face::VertexKind::OuterSkin;
    if (all) outer.push_back(f);
  }
  th::MatX3i F(static_cast<Eigen::Index>(outer.size()), 3);
  for (size_t i = 0; i < outer.size(); ++i)
    F.row(static_cast<Eigen::Index>(i)) = p.skinFaces.row(outer[i]);
  const calibrate::TriangleBvh fitted(p.fitted, F);
  std::vector<Eigen::Vector3d> out;
  for (const calibrate::Landmark& l : h.truth.points) {
    const calibrate::SurfacePoint sp = fitted.closest(p.frame.toHead.inverse(l.position));
    Eigen::Vector3d q = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      q += sp.barycentric[k] * generic.mesh.V.row(F(sp.face, k)).transpose();
    out.push_back(q);
  }
  return out;
}

void printSummary(const char* label, const std::vector<double>& e) {
  std::printf("%-34s median %.2f p90 %.2f max %.2f\n", label, quantile(e, 0.5), quantile(e, 0.9),
              quantile(e, 1));
}

// The heads the shipped table is learned from: those whose licence lets derived figures go
// into the repository (ICT-FaceKit MIT, MakeHuman CC0, Lee Perry-Smith CC BY 3.0, credited in
// content/README.md). standardizeme_example (non-commercial) is never learned from, so its
// figures are held out by construction.
bool learnable(const std::string& name) {
  return name.rfind("ict_", 0) == 0 || name == "makehuman_base" || name == "lee_perry_smith";
}

int learn(const std::vector<Head>& heads, const face::Face& generic, const std::string& outPath) {
  const std::vector<std::optional<Eigen::Vector3d>> shipped = gOptions.carriedFrom;
  gOptions.carriedFrom.clear();
  struct Sample {
    const Head* head;
    int source;  // heads of one source (equal vertex and triangle counts: the ICT identities)
    bool train;
    std::vector<Eigen::Vector3d> onGeneric;
    std::vector<double> plainErr;
  };
  std::vector<Sample> samples;
  const auto names = calibrate::requiredLandmarkNames();
  const size_t P = names.size();
  // A point is learned when every training head's mark of it came from the fit of the seed
  // generic alone ("fit"; the ICT identities say "same vertex as ict_neutral"): its definition is
  // that generic's proportions, which the generic here need not share. Anatomical points (found
  // by a rule or by hand on any head) keep the generic's own vertex.
  std::vector<bool> learned(P, true);
  for (const Head& h : heads) {
    if (h.name.rfind("unseen", 0) == 0) continue;
    Run r = run(h, h.mesh, generic, Eigen::Matrix3d::Identity(), 1, Eigen::Vector3d::Zero());
    if (!r.refusal.empty()) {
      std::printf("%-24s REFUSED: %s (left out)\n", h.name.c_str(), r.refusal.c_str());
      continue;
    }
    Sample sm{&h, static_cast<int>(samples.size()), learnable(h.name),
              truthOnGeneric(h, generic, r.proposal), r.err};
    for (const Sample& o : samples)
      if (o.head->mesh.vertexCount() == h.mesh.vertexCount() &&
          o.head->mesh.F.rows() == h.mesh.F.rows())
        sm.source = o.source;
    if (sm.train) {
      const fs::path lm = kShared / "data" / "heads" / (h.name + ".landmarks.json");
      const nlohmann::json doc = th::readJsonFile(lm);
      for (const nlohmann::json& item : doc.at("landmarks")) {
        const std::string method = item.value("method", "");
        if (method == "fit" || method.rfind("same vertex", 0) == 0) continue;
        const auto it = std::find(names.begin(), names.end(), item.at("name").get<std::string>());
        if (it != names.end()) learned[static_cast<size_t>(it - names.begin())] = false;
      }
    }
    samples.push_back(std::move(sm));
  }
  // The mean over the training sources (each source's heads averaged first) without `skip`'s.
  const auto learnWithout = [&](int skip) {
    std::vector<std::optional<Eigen::Vector3d>> m(P);
    for (size_t i = 0; i < P; ++i) {
      if (!learned[i]) continue;
      std::map<int, std::pair<Eigen::Vector3d, int>> bySource;
      for (const Sample& sm : samples) {
        if (!sm.train || sm.source == skip) continue;
        auto& [sum, count] =
            bySource.try_emplace(sm.source, Eigen::Vector3d::Zero(), 0).first->second;
        sum += sm.onGeneric[i];
        ++count;
      }
      if (bySource.empty()) continue;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& [src, sc] : bySource) mean += sc.first / sc.second;
      m[i] = mean / static_cast<double>(bySource.size());
    }
    return m;
  };
  std::string list;
  for (size_t i = 0; i < P; ++i)
    if (learned[i]) list += " " + std::string(names[i]);
  std::printf("learned points (marked by the seed generic's fit on every training head):%s\n",
              list.c_str());
  std::printf("each head proposed from points learned without its source (held out)\n");
  std::printf("%-24s %22s   %22s   %22s\n", "head", "landmark vertices", "learned, held out",
              "the face's table");
  std::vector<double> before, after, withShipped;
  std::map<std::string, std::vector<double>> perBefore, perAfter;
  for (const Sample& sm : samples) {
    gOptions.carriedFrom = learnWithout(sm.train ? sm.source : -1);
    const Run r = run(*sm.head, sm.head->mesh, generic, Eigen::Matrix3d::Identity(), 1,
                      Eigen::Vector3d::Zero());
    Run s2;
    if (!shipped.empty()) {
      gOptions.carriedFrom = shipped;
      s2 = run(*sm.head, sm.head->mesh, generic, Eigen::Matrix3d::Identity(), 1,
               Eigen::Vector3d::Zero());
    }
    gOptions.carriedFrom.clear();
    if (!r.refusal.empty()) {
      std::printf("%-24s REFUSED: %s\n", sm.head->name.c_str(), r.refusal.c_str());
      continue;
    }
    const std::vector<double>& b = sm.plainErr;
    std::printf("%-24s %6.2f %6.2f %6.2f     %6.2f %6.2f %6.2f", sm.head->name.c_str(),
                quantile(b, 0.5), quantile(b, 0.9), quantile(b, 1), quantile(r.err, 0.5),
                quantile(r.err, 0.9), quantile(r.err, 1));
    if (!s2.err.empty())
      std::printf("     %6.2f %6.2f %6.2f", quantile(s2.err, 0.5), quantile(s2.err, 0.9),
                  quantile(s2.err, 1));
    std::printf("\n");
    before.insert(before.end(), b.begin(), b.end());
    after.insert(after.end(), r.err.begin(), r.err.end());
    withShipped.insert(withShipped.end(), s2.err.begin(), s2.err.end());
    for (size_t i = 0; i < P; ++i) {
      perBefore[std::string(names[i])].push_back(b[i]);
      perAfter[std::string(names[i])].push_back(r.err[i]);
    }
  }
  printSummary("all, from the landmark vertices:", before);
  printSummary("all, learned, held out:", after);
  if (!withShipped.empty()) printSummary("all, the face's table:", withShipped);
  std::printf("\nper point: name  median/max from the vertices  median/max learned (held out)\n");
  for (size_t i = 0; i < P; ++i) {
    const std::string nm(names[i]);
    std::printf("  %-5s %6.2f %6.2f   %6.2f %6.2f%s\n", nm.c_str(), quantile(perBefore[nm], 0.5),
                quantile(perBefore[nm], 1), quantile(perAfter[nm], 0.5), quantile(perAfter[nm], 1),
                learned[i] ? "  learned" : "");
  }
  const std::vector<std::optional<Eigen::Vector3d>> all = learnWithout(-1);
  std::vector<calibrate::MarkedLandmark> points;
  int trainSources = 0;
  for (size_t k = 0; k < samples.size(); ++k)
    trainSources += samples[k].train && samples[k].source == static_cast<int>(k);
  for (size_t i = 0; i < P; ++i)
    if (all[i])
      points.push_back({{std::string(names[i]), -1, *all[i]},
                        "learned: mean over " + std::to_string(trainSources) +
                            " sources of the shared heads (bench_landmarks --learn)",
                        -1});
  calibrate::writeMarkedLandmarks(outPath, points, generic.manifest.mesh.filename().string());
  std::printf("\nwrote %s\n", outPath.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string genericArg, headsArg =
                              "ict_identity_s1,ict_identity_s7,ict_neutral,lee_perry_smith,"
                              "makehuman_base,standardizeme_example";
  int poses = 0;
  std::string fitDir, learnOut;
  unsigned seed = 19;
  bool unseen = true, oracle = false, noTable = false, poseDetail = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--generic")
      genericArg = next();
    else if (a == "--heads")
      headsArg = next();
    else if (a == "--poses")
      poses = std::stoi(next());
    else if (a == "--seed")
      seed = static_cast<unsigned>(std::stoul(next()));
    else if (a == "--no-unseen")
      unseen = false;
    else if (a == "--fit")
      fitDir = next();
    else if (a == "--learn")
      learnOut = next();
    else if (a == "--no-proposal-table")
      noTable = true;  // carry every point from its landmark vertex
    else if (a == "--no-rules")
      gOptions.rules = false;
    else if (a == "--no-lid-rule")
      gOptions.lidRule = false;
    else if (a == "--anchor-frame-scale")
      gOptions.anchorFrameKeepsScale = false;
    else if (a == "--no-anchor-frame")
      gOptions.anchorFrame = false;
    else if (a == "--no-anchored-fit")
      gOptions.anchoredFit = false;
    else if (a == "--pose-detail")
      poseDetail = true;  // per pose: the points off by more than 5 %, and the fit's figures
    else if (a == "--frame-refined")
      gOptions.frame.refined = std::stoi(next());
    else if (a == "--frame-fine")
      gOptions.frame.fineSamples = std::stoi(next());
    else if (a == "--anchor-weight")
      gOptions.nonrigid.anchorWeight = std::stod(next());
    else if (a == "--oracle-frame")
      oracle = true;  // start from the true points' Procrustes
    else if (a == "--no-refuse") {
      // Every head goes through (its figures are printed): for setting the refusal thresholds.
      gOptions.minFaceOverlap = gOptions.minFitOverlap = 0;
      gOptions.maxFrameResidual = gOptions.maxBend = 1e9;
      gOptions.maxTiltDegrees = 180;
    } else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  const face::Face generic = face::loadFace(face::faceOrDefault(genericArg, "--generic"));
  if (!noTable) gOptions.carriedFrom = generic.proposal;
  std::vector<Head> heads;
  std::stringstream ss(headsArg);
  for (std::string name; std::getline(ss, name, ',');) {
    const fs::path obj = kShared / "data" / "heads" / (name + ".obj");
    const fs::path lm = kShared / "data" / "heads" / (name + ".landmarks.json");
    if (!fs::exists(obj)) {
      std::fprintf(stderr, "skipping %s: %s not found\n", name.c_str(), obj.c_str());
      continue;
    }
    Head h;
    h.name = name;
    h.mesh = th::readObj(obj);
    h.truth = calibrate::readLandmarks(lm, h.mesh);
    h.height = th::readJsonFile(lm).at("head_height_top_to_2.1").get<double>();
    heads.push_back(std::move(h));
  }
  if (unseen)
    for (const double strength : {0.6, 1.4}) {
      // The generic warped and re-triangulated: its true points are the warped landmark
      // vertices, moved onto the new surface (no vertex is shared with the generic).
      Head h;
      h.name = "unseen_warp_" + std::to_string(strength).substr(0, 3);
      th::Mesh warped = generic.mesh;
      warped.V = app::warpHead(generic.mesh.V, strength);
      h.mesh = app::retriangulate(warped);
      h.truth = generic.landmarks;
      const calibrate::TriangleBvh rest(generic.mesh.V, generic.mesh.F);
      for (size_t i = 0; i < h.truth.points.size(); ++i) {
        calibrate::Landmark& l = h.truth.points[i];
        l.position = warped.V.row(l.vertex).transpose();
        l.vertex = -1;
        if (i < gOptions.carriedFrom.size() && gOptions.carriedFrom[i]) {
          // A point the face's table carries from elsewhere: that surface point, warped.
          const calibrate::SurfacePoint sp = rest.closest(*gOptions.carriedFrom[i]);
          l.position.setZero();
          for (int k = 0; k < 3; ++k)
            l.position += sp.barycentric[k] * warped.V.row(generic.mesh.F(sp.face, k)).transpose();
        }
      }
      h.height = calibrate::headHeight(warped.V, h.truth);
      heads.push_back(std::move(h));
    }

  if (!learnOut.empty()) return learn(heads, generic, learnOut);
  const auto names = calibrate::requiredLandmarkNames();
  std::map<std::string, std::vector<double>> perPoint;
  std::vector<double> all, allShared, times;
  std::printf("%-24s %7s %7s %7s %7s  %s\n", "head", "median", "p90", "max", "sec",
              "worst points (% of head height)");
  for (const Head& h : heads) {
    if (oracle)
      gOptions.knownFrame =
          calibrate::fitSimilarity(generic.landmarks.positions(), h.truth.positions());
    const Run r = run(h, h.mesh, generic, Eigen::Matrix3d::Identity(), 1, Eigen::Vector3d::Zero());
    gOptions.knownFrame.reset();
    times.push_back(r.seconds);
    if (!r.refusal.empty()) {
      std::printf("%-24s REFUSED: %s\n", h.name.c_str(), r.refusal.c_str());
      continue;
    }
    std::vector<int> order(r.err.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return r.err[static_cast<size_t>(a)] > r.err[static_cast<size_t>(b)];
    });
    std::string worst;
    for (int k = 0; k < 5; ++k) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s %.2f  ",
                    std::string(names[static_cast<size_t>(order[k])]).c_str(),
                    r.err[static_cast<size_t>(order[k])]);
      worst += buf;
    }
    std::printf("%-24s %7.2f %7.2f %7.2f %7.2f  %s\n", h.name.c_str(), quantile(r.err, 0.5),
                quantile(r.err, 0.9), quantile(r.err, 1), r.seconds, worst.c_str());
    std::printf(
        "%-24s   frame: tilt %.1f° residual %.2f %% overlap %.0f %%; fit residual %.2f %% "
        "overlap %.0f %% bend %.2f %%; %.2f + %.2f s\n",
        "", r.proposal.frame.tiltDegrees, 100 * r.proposal.frame.residual,
        100 * r.proposal.frame.faceOverlap, 100 * r.proposal.fitResidual,
        100 * r.proposal.fitOverlap, 100 * r.proposal.bend, r.proposal.frameSeconds,
        r.proposal.fitSeconds);
    {
      std::string ruled;
      for (size_t i = 0; i < r.err.size(); ++i)
        if (!r.proposal.points[i].rule.empty()) {
          char buf[64];
          std::snprintf(buf, sizeof buf, " %s %.2f", r.proposal.points[i].name.c_str(), r.err[i]);
          ruled += buf;
        }
      std::printf("%-24s   found on the geometry:%s\n", "", ruled.c_str());
      std::string eyes;
      for (size_t i = 0; i < r.err.size(); ++i)
        if (r.proposal.points[i].name.rfind("3.", 0) == 0) {
          char buf[64];
          std::snprintf(buf, sizeof buf, " %s %.2f", r.proposal.points[i].name.c_str(), r.err[i]);
          eyes += buf;
        }
      std::printf("%-24s   eye points:%s\n", "", eyes.c_str());
    }
    {
      std::vector<double> rigid;
      for (size_t i = 0; i < r.err.size(); ++i)
        rigid.push_back(100 *
                        (r.proposal.frame.toHead.apply(generic.landmarks.points[i].position) -
                         h.truth.points[i].position)
                            .norm() /
                        h.height);
      const calibrate::Similarity& T = r.proposal.frame.toHead;
      // The best similarity from the generic's points to the true ones: what no rigid stage
      // can beat (the generic's and the head's shapes and point definitions differ).
      const calibrate::Similarity P =
          calibrate::fitSimilarity(generic.landmarks.positions(), h.truth.positions());
      std::vector<double> best;
      for (size_t i = 0; i < r.err.size(); ++i)
        best.push_back(
            100 *
            (P.apply(generic.landmarks.points[i].position) - h.truth.points[i].position).norm() /
            h.height);
      std::printf(
          "%-24s   Procrustes of the points: median %.2f max %.2f; scale %.4f t %.3f %.3f %.3f; "
          "rotation from the found %.1f°\n",
          "", quantile(best, 0.5), quantile(best, 1), P.scale, P.t.x(), P.t.y(), P.t.z(),
          std::acos(std::clamp(((P.R.transpose() * T.R).trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI);
      std::printf("%-24s   rigid only: median %.2f max %.2f; scale %.4f t %.3f %.3f %.3f\n", "",
                  quantile(rigid, 0.5), quantile(rigid, 1), T.scale, T.t.x(), T.t.y(), T.t.z());
    }
    for (size_t i = 0; i < r.err.size(); ++i) {
      perPoint[std::string(names[i])].push_back(r.err[i]);
      all.push_back(r.err[i]);
      if (h.name.rfind("unseen", 0) != 0) allShared.push_back(r.err[i]);
    }
  }
  std::printf(
      "\nall points, shared heads: median %.2f p90 %.2f max %.2f; all heads: median %.2f "
      "p90 %.2f max %.2f; time max %.2f s\n",
      quantile(allShared, 0.5), quantile(allShared, 0.9), quantile(allShared, 1),
      quantile(all, 0.5), quantile(all, 0.9), quantile(all, 1), quantile(times, 1));
  std::printf("\nper point (all heads): name median max\n");
  for (const std::string_view n : names) {
    const std::vector<double>& e = perPoint[std::string(n)];
    std::printf("  %-5s %6.2f %6.2f\n", std::string(n).c_str(), quantile(e, 0.5), quantile(e, 1));
  }

  if (!fitDir.empty()) {
    std::printf(
        "\nfit from the proposal vs from the marks (outer skin fit→input mean, %% of the "
        "head height; inverted triangles):\n");
    std::printf("  %-24s %9s %9s %7s %9s %9s\n", "head", "marks", "proposal", "ratio", "inv.marks",
                "inv.prop");
    std::vector<double> ratios;
    for (const Head& h : heads) {
      if (h.name.rfind("unseen", 0) == 0) continue;
      const fs::path obj = kShared / "data" / "heads" / (h.name + ".obj");
      const fs::path lm = kShared / "data" / "heads" / (h.name + ".landmarks.json");
      double mean[2] = {-1, -1};
      long inverted[2] = {-1, -1};
      for (int k = 0; k < 2; ++k) {
        const fs::path out = fs::path(fitDir) / h.name / (k == 0 ? "hand" : "auto");
        const std::string cmd = std::string(TH_TALKINGHEAD_EXE) + " fit --quiet --input '" +
                                obj.string() + "' --landmarks " +
                                (k == 0 ? "'" + lm.string() + "'" : std::string("auto")) +
                                " --out '" + out.string() + "' > /dev/null 2>&1";
        if (std::system(cmd.c_str()) != 0 || !fs::exists(out / "report.json")) continue;
        const nlohmann::json rep = th::readJsonFile(out / "report.json");
        mean[k] =
            rep.at("quality").at("outer_skin").at("a_to_b").at("percent_of_height").at("mean");
        inverted[k] = rep.at("quality").at("inverted_triangles");
      }
      const double ratio = mean[0] > 0 && mean[1] >= 0 ? mean[1] / mean[0] : -1;
      if (ratio >= 0) ratios.push_back(ratio);
      std::printf("  %-24s %9.3f %9.3f %7.2f %9ld %9ld\n", h.name.c_str(), mean[0], mean[1], ratio,
                  inverted[0], inverted[1]);
    }
    std::printf("  ratio median %.2f max %.2f (target ≤ 1.2)\n", quantile(ratios, 0.5),
                quantile(ratios, 1));
  }

  if (poses > 0) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<double> posed;
    int refused = 0, runs = 0;
    std::printf("\nunder random poses (rotation ≤ 30°, scale 0.01–100×, translation):\n");
    for (const Head& h : heads) {
      std::vector<double> errs;
      for (int k = 0; k < poses; ++k) {
        Eigen::Vector3d axis(u(rng), u(rng), u(rng));
        axis.normalize();
        const double angle = 30 * std::abs(u(rng)) * M_PI / 180;
        const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
        const double s = std::pow(10.0, 2 * u(rng));
        const Eigen::Vector3d t = 50 * s * h.height * Eigen::Vector3d(u(rng), u(rng), u(rng));
        th::Mesh m = h.mesh;
        for (int i = 0; i < m.V.rows(); ++i)
          m.V.row(i) = (s * (R * h.mesh.V.row(i).transpose()) + t).transpose();
        const Run r = run(h, m, generic, R, s, t);
        ++runs;
        if (!r.refusal.empty()) {
          ++refused;
          std::printf("  %s pose %d (%.0f°, ×%.3g) REFUSED: %s\n", h.name.c_str(), k,
                      angle * 180 / M_PI, s, r.refusal.c_str());
          continue;
        }
        errs.insert(errs.end(), r.err.begin(), r.err.end());
        // The found frame against the pose: its rotation error, residual and overlap.
        const double frameError =
            std::acos(std::clamp(((R.transpose() * r.proposal.frame.toHead.R).trace() - 1) / 2,
                                 -1.0, 1.0)) *
            180 / M_PI;
        std::printf(
            "  %-24s %4.0f° ×%-8.3g median %.2f p90 %.2f max %.2f  %.2f s  (frame %.1f° from "
            "the pose's, residual %.2f %%, overlap %.0f %%)\n",
            h.name.c_str(), angle * 180 / M_PI, s, quantile(r.err, 0.5), quantile(r.err, 0.9),
            quantile(r.err, 1), r.seconds, frameError, 100 * r.proposal.frame.residual,
            100 * r.proposal.frame.faceOverlap);
        if (poseDetail) {
          std::printf("      axis %.6f %.6f %.6f angle %.6f° scale %.6g t %.6g %.6g %.6g%s\n",
                      axis.x(), axis.y(), axis.z(), angle * 180 / M_PI, s, t.x(), t.y(), t.z(),
                      r.proposal.reframed ? "; reframed" : "");
          for (size_t i = 0; i < r.err.size(); ++i)
            if (r.err[i] > 5)
              std::printf("      %s %.2f %s\n", r.proposal.points[i].name.c_str(), r.err[i],
                          r.proposal.points[i].rule.c_str());
          std::printf("      fit residual %.2f %% overlap %.0f %% bend %.2f %%\n",
                      100 * r.proposal.fitResidual, 100 * r.proposal.fitOverlap,
                      100 * r.proposal.bend);
        }
        std::vector<double> eyes;
        for (size_t i = 0; i < r.err.size(); ++i)
          if (r.proposal.points[i].name.rfind("3.", 0) == 0) eyes.push_back(r.err[i]);
        std::printf("  %-24s   eye points 3.x: median %.2f max %.2f\n", "", quantile(eyes, 0.5),
                    quantile(eyes, 1));
      }
      posed.insert(posed.end(), errs.begin(), errs.end());
    }
    std::printf("posed, all: median %.2f p90 %.2f max %.2f; %d of %d refused\n",
                quantile(posed, 0.5), quantile(posed, 0.9), quantile(posed, 1), refused, runs);
  }
  return 0;
}
