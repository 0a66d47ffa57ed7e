// `talkinghead fit --generic FACE --input HEAD.obj --landmarks HEAD.landmarks.json --out DIR`:
// fits the generic face to the head with cage-based harmonic coordinates (Tóth & Kunkli) and
// writes a face folder (fit_face.h).
#include <iostream>

#include "cli_checks.h"
#include "commands.h"
#include "common/error.h"
#include "face/face.h"
#include "face/fit_face.h"

namespace app {
namespace {

void registerFitCommand(CLI::App& cli) {
  CLI::App* cmd =
      cli.add_subcommand("fit", "Fit the generic face to a head (cages + harmonic coordinates)");
  static std::string generic, input, landmarks, out, topology, cacheDir, rescale = "axis";
  static bool noCache = false, paperOffset = false, noMeasure = false, quiet = false,
              compare = false;
  static std::string method = "refined";
  static bool noProjection = false;
  static double smoothness = calibrate::RefineOptions{}.smoothness;
  static int resolution = calibrate::HarmonicOptions{}.resolution;
  static std::string harmonic = calibrate::harmonicMethodName(calibrate::HarmonicOptions{}.method);
  cmd->add_option("--generic", generic,
                  "generic face folder (or its face.json); default: the built-in generic face");
  cmd->add_option("--input", input, "input head (OBJ, glTF or GLB)")->required();
  cmd->add_option("--landmarks", landmarks, "the head's 56 landmarks (JSON)")->required();
  cmd->add_option("--out", out, "output face folder")->required();
  cmd->add_option(
      "--cage-topology", topology,
      "base cage topology JSON (the seed's cage_topology.json); default: derived from the generic");
  cmd->add_option("--cache-dir", cacheDir, "binding cache folder (default: ~/.cache/talkinghead)");
  cmd->add_flag("--no-cache", noCache, "always recompute the generic's harmonic coordinates");
  cmd->add_option("--harmonic", harmonic,
                  "harmonic coordinates: grid (default) or boundary (boundary elements)")
      ->check(CLI::IsMember({"boundary", "grid"}));
  cmd->add_option("--resolution", resolution,
                  "grid: harmonic grid cells along the cage's longest side")
      ->check(CLI::Range(8, 128));
  cmd->add_option("--rescale", rescale, "final bounding-box rescale: axis (paper), uniform or none")
      ->check(CLI::IsMember({"axis", "uniform", "none"}));
  cmd->add_flag(
      "--paper-offset", paperOffset,
      "input cage exactly on the input surface (the paper) instead of offset like the generic's");
  cmd->add_option("--method", method,
                  "refined (default: the paper's cage optimised to hug the head, a small surface "
                  "projection, parts moved rigidly, folds repaired) or paper (exactly the paper)")
      ->check(CLI::IsMember({"refined", "paper"}));
  cmd->add_option("--smoothness", smoothness, "refined: cage smoothness weight α (scale-free)")
      ->check(FiniteRange(0.0, 1e3));
  cmd->add_flag("--no-projection", noProjection, "refined: skip the final surface projection");
  cmd->add_flag("--compare", compare, "refined: also measure the paper's result in report.json");
  cmd->add_flag("--no-measure", noMeasure, "skip the fit-quality measurement");
  cmd->add_flag("--quiet", quiet, "no progress bar");
  cmd->callback([] {
    face::FitRequest r;
    r.generic = face::faceOrDefault(generic, "--generic");
    r.input = input;
    r.landmarks = landmarks;
    r.out = out;
    if (!topology.empty()) r.cageTopology = topology;
    r.cacheDir =
        noCache ? std::filesystem::path()
                : (cacheDir.empty() ? face::defaultCacheDir() : std::filesystem::path(cacheDir));
    r.options.harmonic.resolution = resolution;
    r.options.harmonic.method =
        harmonic == "grid" ? calibrate::HarmonicMethod::Grid : calibrate::HarmonicMethod::Boundary;
    r.options.matchOffset = !paperOffset;
    r.options.rescale = rescale == "axis"      ? calibrate::Rescale::PerAxis
                        : rescale == "uniform" ? calibrate::Rescale::Uniform
                                               : calibrate::Rescale::None;
    r.options.method =
        method == "paper" ? calibrate::FitMethod::Paper : calibrate::FitMethod::Refined;
    r.compare = compare;
    r.options.projectToSurface = !noProjection;
    r.options.refine.smoothness = smoothness;
    r.measure = !noMeasure;
    r.progress = !quiet;
    const face::FitReport rep = face::fitFace(r);
    std::cout << "wrote " << out << " (fit " << rep.timings.at("fit_total") << " s, cache "
              << rep.bind.cacheNote << ")\n";
    for (const std::string& n : rep.genericCage.notes) std::cout << "  generic_cage: " << n << "\n";
    for (const std::string& n : rep.fit.inputCage.notes) std::cout << "  input_cage: " << n << "\n";
    if (const auto& q = rep.quality) {
      std::cout << "  fitted→input mean " << q->percentOfHeight(q->distance.ab.mean) << "% max "
                << q->percentOfHeight(q->distance.ab.max) << "%, Hausdorff "
                << q->percentOfHeight(q->distance.hausdorff)
                << "% of the head height, landmarks within " << q->landmarkMaxPercentOfHeight
                << "%, " << q->invertedTriangles << " inverted triangles ("
                << (rep.options.method == calibrate::FitMethod::Refined ? "refined" : "paper")
                << ")\n";
      if (const auto& p = rep.qualityPaper)
        std::cout << "  paper method: fitted→input mean " << p->percentOfHeight(p->distance.ab.mean)
                  << "% max " << p->percentOfHeight(p->distance.ab.max) << "%\n";
    }
  });
}

const CommandRegistrar kRegistrar(50, registerFitCommand);
}  // namespace

}  // namespace app
