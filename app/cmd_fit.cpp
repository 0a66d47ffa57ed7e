// `talkinghead fit --generic FACE --input HEAD.obj --landmarks HEAD.landmarks.json --out DIR`:
// fits the generic face to the head with cage-based harmonic coordinates (Tóth & Kunkli) and
// writes a face folder (fit_face.h).
#include <iostream>
#include <memory>

#include <unistd.h>

#include "cli_checks.h"
#include "commands.h"
#include "common/error.h"
#include "common/json_file.h"
#include "face/auto_landmarks.h"
#include "face/face.h"
#include "face/fit_face.h"
#include "interrupt.h"

namespace app {
namespace {

struct FitArgs {
  std::string generic, input, landmarks, out, topology, cacheDir, rescale = "axis";
  bool noCache = false, paperOffset = false, noMeasure = false, quiet = false, compare = false;
  std::string method = "refined";
  bool noProjection = false, noTextureTransfer = false, seatAnimation = false;
  int textureSize = 2048;
  double smoothness = calibrate::RefineOptions{}.smoothness;
  int resolution = calibrate::HarmonicOptions{}.resolution;
  std::string harmonic = calibrate::harmonicMethodName(calibrate::HarmonicOptions{}.method);
};

void registerFitCommand(CLI::App& cli) {
  auto a = std::make_shared<FitArgs>();  // owned by the callback
  CLI::App* cmd =
      cli.add_subcommand("fit", "Fit the generic face to a head (cages + harmonic coordinates)");
  cmd->add_option("--generic", a->generic,
                  "generic face folder (or its face.json); default: the built-in generic face");
  cmd->add_option("--input", a->input, "input head (OBJ, glTF or GLB)")->required();
  cmd->add_option("--landmarks", a->landmarks,
                  "the head's 56 landmarks (JSON), or `auto`: proposed from the head's geometry "
                  "(as `talkinghead landmarks`; the proposal is kept in the folder and report)")
      ->required();
  cmd->add_option("--out", a->out, "output face folder")->required();
  cmd->add_option(
      "--cage-topology", a->topology,
      "base cage topology JSON (the seed's cage_topology.json); default: derived from the generic");
  cmd->add_option("--cache-dir", a->cacheDir,
                  "binding cache folder (default: ~/.cache/talkinghead)");
  cmd->add_flag("--no-cache", a->noCache, "always recompute the generic's harmonic coordinates");
  cmd->add_option("--harmonic", a->harmonic,
                  "harmonic coordinates: grid (default) or boundary (boundary elements)")
      ->check(CLI::IsMember({"boundary", "grid"}));
  cmd->add_option("--resolution", a->resolution,
                  "grid: harmonic grid cells along the cage's longest side")
      ->check(CLI::Range(8, 128));
  cmd->add_option("--rescale", a->rescale,
                  "final bounding-box rescale: axis (paper), uniform or none")
      ->check(CLI::IsMember({"axis", "uniform", "none"}));
  cmd->add_flag(
      "--paper-offset", a->paperOffset,
      "input cage exactly on the input surface (the paper) instead of offset like the generic's");
  cmd->add_option("--method", a->method,
                  "refined (default: the paper's cage optimised to hug the head, a small surface "
                  "projection, parts moved rigidly, folds repaired) or paper (exactly the paper)")
      ->check(CLI::IsMember({"refined", "paper"}));
  cmd->add_option("--smoothness", a->smoothness, "refined: cage smoothness weight α (scale-free)")
      ->check(FiniteRange(0.0, 1e3));
  cmd->add_flag("--no-projection", a->noProjection, "refined: skip the final surface projection");
  cmd->add_flag("--seat-animation", a->seatAnimation,
                "refined: also keep the inner parts clear of the skin in the rig's poses "
                "(blink, jaw, lips, visemes, expressions); docs/fitted-face.md");
  cmd->add_flag("--compare", a->compare, "refined: also measure the paper's result in report.json");
  cmd->add_flag("--no-measure", a->noMeasure, "skip the fit-quality measurement");
  cmd->add_option("--texture-size", a->textureSize,
                  "side of the texture baked from a coloured input (texels)")
      ->check(CLI::Range(64, 8192))
      ->capture_default_str();
  cmd->add_flag("--no-texture-transfer", a->noTextureTransfer,
                "keep the generic's texture even when the input carries colour");
  cmd->add_flag("--quiet", a->quiet, "no progress bar");
  cmd->callback([a] {
    face::FitRequest r;
    r.generic = face::faceOrDefault(a->generic, "--generic");
    r.input = a->input;
    r.landmarks = a->landmarks;
    r.out = a->out;
    if (!a->topology.empty()) r.cageTopology = a->topology;
    r.cacheDir = a->noCache ? std::filesystem::path()
                            : (a->cacheDir.empty() ? face::defaultCacheDir()
                                                   : std::filesystem::path(a->cacheDir));
    r.options.harmonic.resolution = a->resolution;
    r.options.harmonic.method = a->harmonic == "grid" ? calibrate::HarmonicMethod::Grid
                                                      : calibrate::HarmonicMethod::Boundary;
    r.options.matchOffset = !a->paperOffset;
    r.options.rescale = a->rescale == "axis"      ? calibrate::Rescale::PerAxis
                        : a->rescale == "uniform" ? calibrate::Rescale::Uniform
                                                  : calibrate::Rescale::None;
    r.options.method =
        a->method == "paper" ? calibrate::FitMethod::Paper : calibrate::FitMethod::Refined;
    r.compare = a->compare;
    r.options.projectToSurface = !a->noProjection;
    r.options.seatForAnimation = a->seatAnimation;
    r.options.refine.smoothness = a->smoothness;
    r.measure = !a->noMeasure;
    r.progress = !a->quiet;
    r.textureTransfer = !a->noTextureTransfer;
    r.textureSize = a->textureSize;
    // SIGINT/SIGTERM stop the fit at the next stage boundary; the staging folder is removed.
    installInterruptHandlers();
    r.checkpoint = throwIfInterrupted;
    // --landmarks auto: the proposal goes through a temporary file (the fit reads landmarks
    // from a file, with every check a marked file gets), removed whatever happens.
    std::filesystem::path proposalFile;
    struct Remove {
      std::filesystem::path& p;
      ~Remove() {
        std::error_code ec;
        if (!p.empty()) std::filesystem::remove(p, ec);
      }
    } removeProposal{proposalFile};
    if (a->landmarks == "auto") {
      const face::AutoLandmarks proposal = face::proposeHeadLandmarks(r.input, r.generic);
      proposalFile = std::filesystem::temp_directory_path() /
                     ("talkinghead-proposal-" + std::to_string(::getpid()) + ".json");
      th::writeJsonFile(proposalFile, proposal.json);
      r.landmarks = proposalFile;
      r.landmarkProposal =
          face::FitRequest::Proposal{proposal.json, face::proposalSummary(proposal)};
      std::cout << "proposed landmarks in " << proposal.seconds << " s\n";
    }
    const face::FitReport rep = face::fitFace(r);
    std::cout << "wrote " << a->out << " (fit " << rep.timings.at("fit_total") << " s, cache "
              << rep.bind.cacheNote << ")\n";
    if (rep.texture.baked)
      std::cout << "  texture: " << rep.texture.source << " baked at " << rep.texture.size << "², "
                << static_cast<int>(rep.texture.coveredFraction * 100 + 0.5)
                << " % of the skin's texels coloured from the input\n";
    for (const std::string& n : rep.genericCage.notes) std::cout << "  generic_cage: " << n << "\n";
    for (const std::string& n : rep.fit.inputCage.notes) std::cout << "  input_cage: " << n << "\n";
    if (const auto& q = rep.quality) {
      std::cout << "  outer skin: fitted→input mean " << q->percentOfHeight(q->outerSkin.ab.mean)
                << "% max " << q->percentOfHeight(q->outerSkin.ab.max) << "%, input→fitted mean "
                << q->percentOfHeight(q->outerSkin.ba.mean) << "%, Hausdorff "
                << q->percentOfHeight(q->outerSkin.hausdorff) << "% of the head height\n";
      if (!q->crossings.empty()) {
        std::cout << "  inner parts, edges through the skin:";
        for (const face::PartCrossings& c : q->crossings)
          std::cout << " " << c.name << " " << c.crossing << "/" << c.edges;
        std::cout << "\n";
      }
      std::cout << "  whole mesh: fitted→input mean " << q->percentOfHeight(q->distance.ab.mean)
                << "% max " << q->percentOfHeight(q->distance.ab.max) << "%, Hausdorff "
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
