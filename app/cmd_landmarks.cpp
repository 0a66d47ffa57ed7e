// `talkinghead landmarks --input HEAD --out L.json [--generic FACE]`: proposes the head's 56
// landmarks from its geometry alone (face/auto_landmarks.h) and writes them atomically; a mesh
// that is not a head is refused ("no face found: …", exit 2) and nothing is written.
#include <algorithm>
#include <iostream>
#include <memory>

#include "commands.h"
#include "common/json_file.h"
#include "face/auto_landmarks.h"
#include "face/face.h"

namespace app {
namespace {

struct LandmarksArgs {
  std::string input, out, generic;
  bool quiet = false;
};

void registerLandmarksCommand(CLI::App& cli) {
  auto a = std::make_shared<LandmarksArgs>();  // owned by the callback
  CLI::App* cmd = cli.add_subcommand(
      "landmarks", "Propose a head's 56 landmarks from its geometry (automatic marking)");
  cmd->add_option("--input", a->input, "head (OBJ, glTF or GLB), any units and pose")->required();
  cmd->add_option("--out", a->out, "landmarks JSON to write")->required();
  cmd->add_option("--generic", a->generic,
                  "generic face folder (or its face.json); default: the built-in generic face");
  cmd->add_flag("--quiet", a->quiet, "no progress bar on stderr, no summary on stdout");
  cmd->callback([a] {
    calibrate::ProposalOptions options;
    if (!a->quiet)
      options.progress = [](const char* stage, int done, int total) {
        const int width = 20, filled = width * done / std::max(total, 1);
        std::cerr << "\rlandmarks [" << std::string(static_cast<size_t>(filled), '#')
                  << std::string(static_cast<size_t>(width - filled), ' ') << "] " << done << "/"
                  << total << " " << stage << "          " << (done == total ? "\n" : "")
                  << std::flush;
      };
    const face::AutoLandmarks r =
        face::proposeHeadLandmarks(a->input, face::faceOrDefault(a->generic, "--generic"), options);
    th::writeJsonFile(a->out, r.json);
    if (a->quiet) return;
    const calibrate::LandmarkProposal& p = r.proposal;
    std::cout << "wrote " << a->out << " (56 points + 12.1–12.8, " << r.seconds << " s; tilt "
              << p.frame.tiltDegrees << "°, scale " << p.frame.toHead.scale << ")\n";
    const nlohmann::json s = face::proposalSummary(r);
    std::cout << "  least confident:";
    for (const auto& d : s["least_confident"])
      std::cout << " " << d["name"].get<std::string>() << " " << d["confidence"].get<double>();
    std::cout << "\n";
  });
}

const CommandRegistrar kRegistrar(55, registerLandmarksCommand);
}  // namespace

}  // namespace app
