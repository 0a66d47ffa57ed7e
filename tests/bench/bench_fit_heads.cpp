// bench_fit_heads: fit quality of `paper` and `refined` on every shared head (issue 7), plus heads
// the project has not seen (the default face warped by other strengths, re-triangulated).
// Not a test: prints a table, run by hand on a quiet machine.
//
//   bench_fit_heads [--generic FACE|default] [--heads a,b,...] [--no-check] [--no-unseen] [--unseen
//   S,...]
//   [--out DIR]
//                   [--worst-landmarks N] [name=value ...]
//                   (refined options, e.g. refine.smoothness=1e-2)
//
// Per head and method: fit→input and input→fit mean/max, two-sided Hausdorff (% of the head
// height, top of head to 2.1, calibrate/measure.h), landmark error, triangles inverted w.r.t. the
// generic's rest pose, and the method's fit time (warm binding cache, measurement excluded);
// then fit→input over the generic's outer skin alone and the inner parts' edges through the
// fitted skin (report.json quality.outer_skin, quality.inner_parts: both equal the whole mesh's
// and 0 for a generic that declares no parts, as the seed's).
// Under each row: where input→fit comes from (report.json → quality.b_to_a_split): samples
// past the fitted face's open border, behind its skin, and in front of it (share of the samples
// and of the sum, maxima).
// The independent check re-measures every fit with a second implementation that shares nothing
// with calibrate/measure.h: its own sampling (vertices + area-uniform face points, another
// seed), its own point–triangle distance (plane projection + segment distances, not Ericson's
// Voronoi tests) and a brute-force loop over all triangles (bounding-sphere culling, no BVH).
// It prints the independent figures and, on the same points, the largest difference between
// the brute-force distance and calibrate::TriangleBvh::closest.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "calibrate/fit.h"
#include "calibrate/measure.h"
#include "calibrate/triangle_bvh.h"
#include "common/json_file.h"
#include "common/obj_io.h"
#include "common/stopwatch.h"
#include "face/face.h"
#include "face/fit_face.h"
#include "synthetic_head.h"

namespace {
namespace fs = std::filesystem;
const fs::path kShared = TH_SHARED_DIR;

// ---- The independent distance ------------------------------------------------------------

double segmentDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).squaredNorm();
}

// Projects p onto the triangle's plane; inside (by the signs of the three edge cross products)
// → the plane distance, else the nearest of the three edges.
double triangleDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 > 0) {
    const Eigen::Vector3d q = p - n * ((p - a).dot(n) / n2);
    const double s0 = (b - a).cross(q - a).dot(n), s1 = (c - b).cross(q - b).dot(n),
                 s2 = (a - c).cross(q - c).dot(n);
    if (s0 >= 0 && s1 >= 0 && s2 >= 0) return (p - q).squaredNorm();
  }
  return std::min({segmentDistanceSquared(p, a, b), segmentDistanceSquared(p, b, c),
                   segmentDistanceSquared(p, c, a)});
}

struct BruteForce {
  const th::Mesh& m;
  std::vector<Eigen::Vector3d> centre;
  std::vector<double> radius;
  explicit BruteForce(const th::Mesh& mesh) : m(mesh) {
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
      const Eigen::Vector3d o = (a + b + c) / 3;
      centre.push_back(o);
      radius.push_back(std::sqrt(
          std::max({(a - o).squaredNorm(), (b - o).squaredNorm(), (c - o).squaredNorm()})));
    }
  }
  double distance(const Eigen::Vector3d& p) const {
    double best = std::numeric_limits<double>::infinity();
    for (size_t f = 0; f < centre.size(); ++f) {
      const double lower = (p - centre[f]).norm() - radius[f];
      if (lower > 0 && lower * lower >= best) continue;
      const auto fi = static_cast<Eigen::Index>(f);
      best = std::min(best, triangleDistanceSquared(p, m.V.row(m.F(fi, 0)), m.V.row(m.F(fi, 1)),
                                                    m.V.row(m.F(fi, 2))));
    }
    return std::sqrt(best);
  }
};

struct Independent {
  double mean = 0, max = 0, bvhDisagreement = 0;
  Eigen::Vector3d worst = Eigen::Vector3d::Zero();  // the sample at the max
};
Independent independent(const th::Mesh& from, const th::Mesh& to) {
  // Every referenced vertex plus twice as many area-uniform points (calibrate's sampler; the
  // distances below are brute force, independent of its BVH).
  calibrate::SamplingOptions sampling;
  sampling.edges = false;
  sampling.samples = 2 * from.V.rows();
  sampling.seed = 12345;
  const std::vector<Eigen::Vector3d> pts = calibrate::samplePoints(from, sampling);
  const BruteForce brute(to);
  const calibrate::TriangleBvh bvh(to.V, to.F);
  Independent r;
  for (const Eigen::Vector3d& p : pts) {
    const double d = brute.distance(p);
    r.mean += d;
    if (d > r.max) r.max = d, r.worst = p;
    r.bvhDisagreement = std::max(r.bvhDisagreement, std::abs(d - bvh.closest(p).distance));
  }
  r.mean /= static_cast<double>(pts.size());
  return r;
}

// ---- Heads --------------------------------------------------------------------------------

struct Head {
  std::string name;
  fs::path obj, landmarks;
};

// The default face warped by `strength` and re-triangulated, its landmarks carried along.
Head unseenHead(const fs::path& dir, double strength) {
  const face::Face face = face::loadFace(face::defaultFacePath());
  th::Mesh surface = face.mesh;
  surface.V = app::warpHead(face.mesh.V, strength);
  const th::Mesh head = app::retriangulate(surface);
  std::ostringstream name;
  name << "default_warp_" << strength;
  Head h{name.str(), dir / (name.str() + ".obj"), dir / (name.str() + ".landmarks.json")};
  th::writeObj(h.obj, head);
  calibrate::Landmarks marks = face.landmarks;
  for (calibrate::Landmark& l : marks.points) {
    l.position = surface.V.row(l.vertex).transpose();
    l.vertex = -1;
  }
  calibrate::writeLandmarks(h.landmarks, marks, h.obj.filename().string());
  return h;
}

void setOption(calibrate::FitOptions& o, const std::string& key, double v) {
  const auto reach = [](double x) {
    return x != 0 ? calibrate::RepairReach::Corners : calibrate::RepairReach::Neighbourhood;
  };
  std::map<std::string, double*> d = {
      {"refine.iterations", nullptr},
      {"refine.smoothness", &o.refine.smoothness},
      {"refine.landmarkWeight", &o.refine.landmarkWeight},
      {"refine.maxDistance", &o.refine.maxDistance},
      {"refine.minNormalDot", &o.refine.minNormalDot},
      {"refine.pointToPoint", &o.refine.pointToPoint},
      {"project.stiffness", &o.project.stiffness},
      {"project.maxDistance", &o.project.maxDistance},
      {"project.minNormalDot", &o.project.minNormalDot},
      {"project.landmarkWeight", &o.project.landmarkWeight},
      {"project.holdWeight", &o.project.holdWeight},
      {"slide.radius", &o.slide.radius},
      {"slide.onSurface", &o.slide.onSurface},
      {"slide.shareStep", &o.slide.shareStep},
  };
  if (key == "refine.iterations") {
    o.refine.iterations = static_cast<int>(v);
  } else if (key == "project.passes") {
    o.project.passes = static_cast<int>(v);
  } else if (key == "weights") {
    o.refineWeightsPerVertex = static_cast<int>(v);
  } else if (key == "project.foldRetries") {
    o.project.foldRetries = static_cast<int>(v);
  } else if (key == "repair") {
    o.repairFolds = v != 0;
  } else if (key == "repairTowardCage") {
    o.repairTowardCage = v != 0;
  } else if (key == "slide.raiseSteps") {
    o.slide.raiseSteps = static_cast<int>(v);
  } else if (key == "slide.passes") {
    o.slide.passes = static_cast<int>(v);
  } else if (key == "slide.shareRounds") {
    o.slide.shareRounds = static_cast<int>(v);
  } else if (key == "slide.tighten") {
    o.slideTighten.rounds = static_cast<int>(v);
  } else if (key == "slide") {
    o.slideToLandmarks = v != 0;
  } else if (key == "untangle") {
    o.untangleFolds = v != 0;
  } else if (key == "tighten.rounds") {
    o.tighten.rounds = static_cast<int>(v);
  } else if (key == "tighten.passes") {
    o.tighten.project.passes = static_cast<int>(v);
  } else if (key == "tighten.guard") {
    o.tighten.foldGuard = v != 0;
  } else if (key == "tighten.landmarkWeight") {
    o.tighten.project.landmarkWeight = v;
  } else if (key == "tighten.stiffness") {
    o.tighten.project.stiffness = v;
  } else if (key == "tighten.faceSamples") {
    o.tighten.project.faceSampleWeight = v;
  } else if (key == "slide.tighten.faceSamples") {
    o.slideTighten.project.faceSampleWeight = v;
  } else if (key == "sample.rounds") {
    o.sampleTighten.rounds = static_cast<int>(v);
  } else if (key == "sample.weight") {
    o.sampleTighten.project.faceSampleWeight = v;
  } else if (key == "sample.passes") {
    o.sampleTighten.project.passes = static_cast<int>(v);
  } else if (key == "sample.guard") {
    o.sampleTighten.foldGuard = v != 0;
  } else if (key == "sample.stiffness") {
    o.sampleTighten.project.stiffness = v;
  } else if (key == "tighten.corners") {
    o.tighten.repairReach = reach(v);
  } else if (key == "slide.tighten.corners") {
    o.slideTighten.repairReach = reach(v);
  } else if (key == "sample.corners") {
    o.sampleTighten.repairReach = reach(v);
  } else if (key == "sample.hold") {
    o.sampleTighten.holdLandmarks = v != 0;
  } else if (key == "slide.tighten.hold") {
    o.slideTighten.holdLandmarks = v != 0;
  } else if (key == "slide.tighten.stiffness") {
    o.slideTighten.project.stiffness = v;
  } else if (key == "slide.tighten.passes") {
    o.slideTighten.project.passes = static_cast<int>(v);
  } else if (key == "neck") {
    o.closeNeck = v != 0;
  } else if (key == "projection") {
    o.projectToSurface = v != 0;
  } else if (auto it = d.find(key); it != d.end() && it->second) {
    *it->second = v;
  } else {
    throw std::invalid_argument("unknown option " + key);
  }
}

struct Row {
  double f2iMean, f2iMax, i2fMean, i2fMax, hausdorff, landmark, seconds;
  int inverted;
  double outerMean, outerMax;  // fit→input over the generic's outer skin (face_parts.h)
  int crossing;                // inner parts' edges through the fitted skin, all parts
};
Row rowOf(const nlohmann::json& rep) {
  const auto& q = rep["quality"];
  const auto pct = [&](const char* side, const char* what) {
    return q[side]["percent_of_height"][what].get<double>();
  };
  return {pct("a_to_b", "mean"),
          pct("a_to_b", "max"),
          pct("b_to_a", "mean"),
          pct("b_to_a", "max"),
          q["hausdorff_percent_of_height"].get<double>(),
          q["landmark_max_percent_of_height"].get<double>(),
          rep["timings_s"]["fit_total"].get<double>(),
          q["inverted_triangles"].get<int>(),
          q["outer_skin"]["a_to_b"]["percent_of_height"]["mean"].get<double>(),
          q["outer_skin"]["a_to_b"]["percent_of_height"]["max"].get<double>(),
          [&] {
            int n = 0;
            for (const auto& part : q["inner_parts"]) n += part["edges_crossing_skin"].get<int>();
            return n;
          }()};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    fs::path generic = fs::path(TH_SOURCE_DIR) / "content/standardizeme";
    std::vector<std::string> names = {"lee_perry_smith", "makehuman_base",
                                      "ict_neutral",     "ict_identity_s1",
                                      "ict_identity_s7", "standardizeme_example"};
    bool check = true, unseen = true;
    std::vector<double> strengths = {0.6, 1.6};
    int worstLandmarks = 0;
    fs::path out = fs::temp_directory_path() / "bench_fit_heads";
    calibrate::FitOptions refined;
    refined.method = calibrate::FitMethod::Refined;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--generic" && i + 1 < argc) {
        generic = argv[++i];
        if (generic == "default") generic = face::defaultFacePath();
      } else if (a == "--heads" && i + 1 < argc) {
        names.clear();
        std::stringstream ss(argv[++i]);
        for (std::string n; std::getline(ss, n, ',');) names.push_back(n);
      } else if (a == "--no-check") {
        check = false;
      } else if (a == "--worst-landmarks" && i + 1 < argc) {
        worstLandmarks = std::atoi(argv[++i]);
      } else if (a == "--unseen" && i + 1 < argc) {
        strengths.clear();
        std::stringstream ss(argv[++i]);
        for (std::string n; std::getline(ss, n, ',');) strengths.push_back(std::stod(n));
      } else if (a == "--no-unseen") {
        unseen = false;
      } else if (a == "--out" && i + 1 < argc) {
        out = argv[++i];
      } else if (const auto eq = a.find('='); eq != std::string::npos) {
        setOption(refined, a.substr(0, eq), std::stod(a.substr(eq + 1)));
      } else {
        std::fprintf(stderr, "usage: see the comment at the top of bench_fit_heads.cpp\n");
        return 2;
      }
    }
    fs::create_directories(out);
    std::vector<Head> heads;
    for (const std::string& n : names)
      heads.push_back({n, kShared / "data/heads" / (n + ".obj"),
                       kShared / "data/heads" / (n + ".landmarks.json")});
    if (unseen && !face::defaultFacePath().empty() && fs::exists(face::defaultFacePath()))
      for (double s : strengths) heads.push_back(unseenHead(out, s));
    std::printf(
        "generic %s; %% of head height (top of head to 2.1); times: fit with a warm cache\n",
        generic.string().c_str());
    std::printf("%-22s %-7s %14s %14s %6s %7s %5s %6s %14s %5s", "head", "method",
                "fit→in mean/max", "in→fit mean/max", "Haus.", "landm.", "inv", "time",
                "outer mean/max", "cross");
    if (check) std::printf(" | %14s %14s %8s", "indep. f→i", "indep. i→f", "bvh-diff");
    std::printf("\n");
    for (const Head& h : heads) {
      if (!fs::exists(h.obj)) {
        std::printf("%-22s skipped (%s missing)\n", h.name.c_str(), h.obj.string().c_str());
        continue;
      }
      const th::Mesh input = th::readObj(h.obj);
      for (const bool isRefined : {false, true}) {
        face::FitRequest r;
        r.generic = generic;
        r.input = h.obj;
        r.landmarks = h.landmarks;
        r.out = out / h.name / (isRefined ? "refined" : "paper");
        r.cacheDir = out / "cache";
        r.options.method = calibrate::FitMethod::Paper;
        if (isRefined) r.options = refined;
        face::fitFace(r);  // warms the cache
        const nlohmann::json rep = face::fitFace(r).toJson();
        const Row row = rowOf(rep);
        std::printf("%-22s %-7s %6.3f/%6.2f  %6.3f/%6.2f  %6.2f %7.4f %5d %5.2fs %6.3f/%6.2f  %5d",
                    h.name.c_str(), isRefined ? "refined" : "paper", row.f2iMean, row.f2iMax,
                    row.i2fMean, row.i2fMax, row.hausdorff, row.landmark, row.inverted, row.seconds,
                    row.outerMean, row.outerMax, row.crossing);
        if (isRefined) {
          std::printf(" (refine %.2fs", rep["timings_s"]["refine"].get<double>());
          if (rep["refine"].contains("stage_seconds")) {
            std::printf(" =");
            for (const auto& [name, sec] : rep["refine"]["stage_seconds"].items())
              std::printf(" %s %.2f", name.c_str(), sec.get<double>());
          }
          if (rep["refine"].contains("fold_repair"))
            std::printf(", %d new folds repaired toward %s, %d vertices pulled",
                        rep["refine"]["fold_repair"]["new_inversions_before"].get<int>(),
                        rep["refine"]["fold_repair"]["toward"].get<std::string>().c_str(),
                        rep["refine"]["fold_repair"]["vertices_pulled"].get<int>());
          if (rep["refine"].contains("landmark_slide"))
            std::printf(", slide: %.2fs, %d attempts, min share %.2f",
                        rep["refine"]["landmark_slide"]["seconds"].get<double>(),
                        rep["refine"]["landmark_slide"]["attempts"].get<int>(),
                        rep["refine"]["landmark_slide"]["min_share"].get<double>());
          std::printf(")");
        }
        if (check) {
          const th::Mesh fitted = th::readObj(r.out / "mesh.obj");
          const double height = rep["quality"]["height"].get<double>();
          const Independent a = independent(fitted, input), b = independent(input, fitted);
          std::printf(" | %6.3f/%6.2f  %6.3f/%6.2f  %8.1e", 100 * a.mean / height,
                      100 * a.max / height, 100 * b.mean / height, 100 * b.max / height,
                      std::max(a.bvhDisagreement, b.bvhDisagreement));
          // Where the fit→input max lies: the nearest fitted feature point.
          const calibrate::Landmarks marks =
              calibrate::readLandmarks(r.out / "landmarks.json", fitted);
          const calibrate::Landmark* near = nullptr;
          for (const calibrate::Landmark& l : marks.points)
            if (!near || (l.position - a.worst).norm() < (near->position - a.worst).norm())
              near = &l;
          // …and how far below the top of the head (100 % = the chin 2.1, more = the neck).
          // …and where across and front to back (0 % = the bounding box's −x / back side).
          const th::Aabb box = th::boundingBox(input.V);
          const Eigen::Vector3d rel = 100 * (a.worst - box.min).cwiseQuotient(box.max - box.min);
          if (near)
            std::printf(
                " max %.0f%% below the top (x %.0f%%, z %.0f%% of the box), nearest FP %s at "
                "%.1f%%",
                100 * (box.max.y() - a.worst.y()) / height, rel.x(), rel.z(), near->name.c_str(),
                100 * (near->position - a.worst).norm() / height);
        }
        std::printf("\n");
        {
          // Where input→fit comes from (report.json → quality.b_to_a_split).
          const auto& split = rep["quality"]["b_to_a_split"];
          const auto percent = [&](const char* name, const char* what) {
            const auto& p = split[name];
            return p["samples"].get<long long>() > 0 ? p["percent_of_height"][what].get<double>()
                                                     : 0.0;
          };
          std::printf(
              "    in→fit: past the border %.1f%% of samples, %.1f%% of the sum, max %.2f;"
              " behind the skin %.1f%%, %.1f%%, max %.2f; in front: mean/max %.3f/%.2f\n",
              100 * split["share_of_samples"]["beyond_border"].get<double>(),
              100 * split["share_of_mean"]["beyond_border"].get<double>(),
              percent("beyond_border", "max"),
              100 * split["share_of_samples"]["behind"].get<double>(),
              100 * split["share_of_mean"]["behind"].get<double>(), percent("behind", "max"),
              percent("in_front", "mean"), percent("in_front", "max"));
        }
        if (rep["quality"].contains("neck")) {
          // How the fitted neck meets the input's cut (report.json → quality.neck).
          const auto& n = rep["quality"]["neck"];
          std::printf(
              "    neck: rim→input mean/max %.3f/%.2f, rim→cut mean/max %.2f/%.2f, rim up to "
              "%.2f above the cut, cap down to %.2f below it",
              n["rim_to_input_percent_of_height"]["mean"].get<double>(),
              n["rim_to_input_percent_of_height"]["max"].get<double>(),
              n["rim_to_cut_percent_of_height"]["mean"].get<double>(),
              n["rim_to_cut_percent_of_height"]["max"].get<double>(),
              n["rim_above_cut_max_percent_of_height"].get<double>(),
              n["cap_below_cut_max_percent_of_height"].get<double>());
          if (rep["refine"].contains("neck"))
            std::printf(" (stage: %d projected, %d clamped, %d pulled back, %.3fs)",
                        rep["refine"]["neck"]["projected"].get<int>(),
                        rep["refine"]["neck"]["clamped_to_cut"].get<int>(),
                        rep["refine"]["neck"]["pulled_back_for_folds"].get<int>(),
                        rep["refine"]["neck"]["seconds"].get<double>());
          std::printf("\n");
        }
        if (worstLandmarks > 0) {
          // Which feature points miss their landmarks most (fitted vertex vs input landmark).
          const th::Mesh fitted = th::readObj(r.out / "mesh.obj");
          const calibrate::Landmarks got =
              calibrate::readLandmarks(r.out / "landmarks.json", fitted);
          const calibrate::Landmarks want = calibrate::readLandmarks(h.landmarks, input);
          const double height = rep["quality"]["height"].get<double>();
          std::vector<std::pair<double, std::string>> errors;
          for (const calibrate::Landmark& l : want.points)
            if (const calibrate::Landmark* g = got.find(l.name))
              errors.emplace_back(100 * (g->position - l.position).norm() / height, l.name);
          std::sort(errors.rbegin(), errors.rend());
          std::printf("    worst landmarks:");
          for (size_t k = 0; k < errors.size() && k < static_cast<size_t>(worstLandmarks); ++k)
            std::printf(" %s %.2f%%", errors[k].second.c_str(), errors[k].first);
          std::printf("\n");
        }
        std::fflush(stdout);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
