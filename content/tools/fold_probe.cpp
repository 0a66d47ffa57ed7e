// th_fold_probe: where a face's FAP zones fold triangles (content/README.md "Folds").
//   th_fold_probe MESH.obj (--fdp F.fdp | --build POINTS.json [--write F.fdp]) [--alone]
//                 [--without N,M,..] [--dump FILE] STREAM.fap...
// (--build makes the FDP by rule first, as `talkinghead fdp build` does; --without holds those
// FAPs at 0, to see which a fold needs; --dump writes the worst frame's inverted triangles.)
// Plays each stream through the CPU rig (head rotation left out, as in the test) and counts
// triangle-frames whose normal turns against its rest normal (n0·n1 <= 0). Each inverted
// triangle is charged to the FAP that moves its vertices most in that frame; the report lists,
// per stream, the frames with folds and the FAPs charged, with the values they had there.
// --alone also gives, per translational FAP, the largest value of each sign the streams send
// and the largest value that FAP alone can take before its zone folds (bisection), so a zone's
// fold-free range can be compared with what real streams need.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/obj_io.h"
#include "faps/face_rig.h"
#include "faps/fap_stream.h"
#include "faps/fap_table.h"
#include "faps/fapu.h"
#include "faps/high_level.h"
#include "faps/zone_builder.h"

namespace {

using Values = std::array<double, faps::kFapCount>;

std::vector<int> invertedTriangles(const th::Mesh& m, const th::MatX3d& out) {
  std::vector<int> bad;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a0 = m.V.row(m.F(f, 0)), b0 = m.V.row(m.F(f, 1)), c0 = m.V.row(m.F(f, 2));
    const Eigen::Vector3d a1 = out.row(m.F(f, 0)), b1 = out.row(m.F(f, 1)), c1 = out.row(m.F(f, 2));
    if ((b0 - a0).cross(c0 - a0).dot((b1 - a1).cross(c1 - a1)) <= 0)
      bad.push_back(static_cast<int>(f));
  }
  return bad;
}

// The FAP whose term value·D_n moves the triangle's vertices most.
int dominantFap(const faps::FaceRig& rig, const th::Mesh& m, int f, const Values& v) {
  int best = 0;
  double bestMove = 0;
  for (int n = 0; n < faps::kFapCount; ++n) {
    if (v[static_cast<size_t>(n)] == 0) continue;
    double move = 0;
    for (int c = 0; c < 3; ++c)
      move = std::max(move, std::abs(v[static_cast<size_t>(n)]) *
                                rig.basis.block<3, 1>(3 * m.F(f, c), n).norm());
    if (move > bestMove) {
      bestMove = move;
      best = n + 1;
    }
  }
  return best;
}

// The feature point nearest the triangle's first vertex, to say where a fold is.
std::string nearestPoint(const faps::Fdp& fdp, const th::Mesh& m, int f) {
  std::string best;
  double bestD = 1e300;
  for (const faps::FdpItem& item : fdp.items) {
    const double d = (m.V.row(item.controlVertex) - m.V.row(m.F(f, 0))).squaredNorm();
    if (d < bestD) {
      bestD = d;
      best = item.name;
    }
  }
  return best;
}

std::string fapName(int n) {
  return n == 0 ? "rotation" : std::to_string(n) + " " + std::string(faps::fapInfo(n).name);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 4) {
      std::cerr << "usage: th_fold_probe MESH.obj (--fdp F.fdp | --build POINTS.json) [--alone] "
                   "STREAM.fap...\n";
      return 2;
    }
    const th::Mesh m = th::readObj(argv[1]);
    faps::Fdp fdp;
    std::string fdpName;  // the file the FDP came from, for error messages
    bool alone = false;
    std::vector<std::string> streams;
    std::vector<int> without;  // FAPs held at 0 (which ones a fold needs)
    std::string dumpPath;      // the worst frame's inverted triangles: index, centroid, nearest FP
    for (int i = 2; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--fdp" && i + 1 < argc) {
        fdpName = argv[++i];
        fdp = faps::readFdp(fdpName, m.vertexCount());
      } else if (a == "--build" && i + 1 < argc) {
        fdpName = argv[++i];
        fdp = faps::buildFdp(m, faps::readFeaturePointVertices(fdpName, m), "mesh", fdpName);
      } else if (a == "--write" && i + 1 < argc) {
        faps::writeFdp(argv[++i], fdp);
      } else if (a == "--without" && i + 1 < argc) {
        for (const char* q = argv[++i]; *q;) {
          const int fap = std::atoi(q);
          if (fap < 1 || fap > faps::kFapCount)
            throw std::invalid_argument("--without: FAP numbers 1..68");
          without.push_back(fap);
          while (*q && *q != ',') ++q;
          if (*q) ++q;
        }
      } else if (a == "--dump" && i + 1 < argc) {
        dumpPath = argv[++i];
      } else if (a == "--alone") {
        alone = true;
      } else {
        streams.push_back(a);
      }
    }
    const faps::FeaturePoints points = faps::featurePointsFromFdp(fdp, m.V);
    const faps::FaceRig rig =
        faps::buildFaceRig(m.V, m.F, fdp, points, faps::measureFapu(points, fdpName), fdpName);
    faps::FapReadOptions read;
    read.allowFractional = true;
    read.allowFrameCountMismatch = true;
    Values maxPos{}, maxNeg{};
    th::MatX3d out;
    for (const std::string& file : streams) {
      const auto frames = faps::resolveFrames(faps::readFap(file, read));
      long inverted = 0;
      int foldedFrames = 0;
      std::map<int, std::pair<long, double>> charged;  // FAP → (triangle-frames, max |value|)
      std::map<int, int> limitedFrames;                // FAP → frames its range of motion clamped
      std::string worst;
      size_t worstCount = 0;
      for (size_t k = 0; k < frames.size(); ++k) {
        Values v = faps::lowLevelValues(frames[k]);
        v[47] = v[48] = v[49] = 0;
        for (int n : without) v[static_cast<size_t>(n - 1)] = 0;
        for (int n = 0; n < faps::kFapCount; ++n) {
          maxPos[static_cast<size_t>(n)] =
              std::max(maxPos[static_cast<size_t>(n)], v[static_cast<size_t>(n)]);
          maxNeg[static_cast<size_t>(n)] =
              std::min(maxNeg[static_cast<size_t>(n)], v[static_cast<size_t>(n)]);
        }
        const Values lim = rig.limited(v);
        for (int n = 0; n < faps::kFapCount; ++n)
          if (lim[static_cast<size_t>(n)] != v[static_cast<size_t>(n)]) ++limitedFrames[n + 1];
        rig.deform(v, out);
        const std::vector<int> bad = invertedTriangles(m, out);
        if (bad.empty()) continue;
        ++foldedFrames;
        inverted += static_cast<long>(bad.size());
        std::map<int, int> here;
        std::map<std::string, int> where;
        for (int f : bad) {
          where[nearestPoint(fdp, m, f)]++;
          const int n = dominantFap(rig, m, f, v);
          ++here[n];
          auto& [count, value] = charged[n];
          ++count;
          if (n > 0) value = std::max(value, std::abs(v[static_cast<size_t>(n - 1)]));
        }
        if (!dumpPath.empty() && bad.size() > worstCount) {
          std::FILE* dump = std::fopen(dumpPath.c_str(), "w");
          for (int f : bad) {
            if (!dump) break;
            const Eigen::Vector3d c =
                (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))) / 3.0;
            std::fprintf(dump, "%d %.3f %.3f %.3f %s\n", f, c.x(), c.y(), c.z(),
                         nearestPoint(fdp, m, f).c_str());
          }
          if (dump) std::fclose(dump);
        }
        if (bad.size() > worstCount) {
          worstCount = bad.size();
          worst = "frame " + std::to_string(k) + ":";
          for (auto [n, count] : here)
            worst += " [" + fapName(n) + " = " +
                     (n ? std::to_string(static_cast<int>(v[static_cast<size_t>(n - 1)])) : "") +
                     ": " + std::to_string(count) + "]";
          worst += "\n      near FP:";
          for (const auto& [name, count] : where) worst += " " + name + "×" + std::to_string(count);
        }
      }
      std::printf("%s: %zu frames, %ld inverted triangle-frames (%.4f %%), %d frames with folds\n",
                  file.c_str(), frames.size(), inverted,
                  100.0 * static_cast<double>(inverted) /
                      (static_cast<double>(m.faceCount()) * static_cast<double>(frames.size())),
                  foldedFrames);
      for (auto [n, cv] : charged)
        std::printf("    FAP %-28s %6ld triangle-frames, |value| up to %.0f\n", fapName(n).c_str(),
                    cv.first, cv.second);
      if (!worst.empty()) std::printf("    worst %s\n", worst.c_str());
      for (auto [n, count] : limitedFrames)
        std::printf("    range of motion of FAP %s [%g, %g] clamps %d of %zu frames\n",
                    fapName(n).c_str(), rig.minValue[static_cast<size_t>(n - 1)],
                    rig.maxValue[static_cast<size_t>(n - 1)], count, frames.size());
    }
    if (alone) {
      std::printf(
          "\nFAP alone: streams' extreme values vs the value at which its zone first folds\n");
      for (const faps::FapInfo& info : faps::fapTable()) {
        if (info.kind == faps::FapKind::HighLevel || info.kind == faps::FapKind::EyeRotation ||
            info.kind == faps::FapKind::HeadRotation || info.number == 27 || info.number == 28)
          continue;
        const size_t i = static_cast<size_t>(info.number - 1);
        double limit[2] = {0, 0};
        for (int s = 0; s < 2; ++s) {
          const double sign = s == 0 ? 1 : -1;
          auto folds = [&](double value) {
            Values v{};
            v[i] = sign * value;
            rig.deform(v, out);
            return !invertedTriangles(m, out).empty();
          };
          double lo = 0, hi = 8000;
          if (!folds(hi)) {
            limit[s] = hi;
            continue;
          }
          for (int it = 0; it < 14; ++it) (folds(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
          limit[s] = lo;
        }
        std::printf(
            "  FAP %-28s streams %+6.0f / %+6.0f   fold-free alone up to %+6.0f / %+6.0f%s\n",
            fapName(info.number).c_str(), maxPos[i], maxNeg[i], limit[0], -limit[1],
            (maxPos[i] > limit[0] || -maxNeg[i] > limit[1]) ? "   <-- streams exceed it" : "");
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "th_fold_probe: " << e.what() << "\n";
    return 1;
  }
}
