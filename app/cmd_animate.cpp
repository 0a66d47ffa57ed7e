// `talkinghead animate --model FACE --fap STREAM --out DIR [--frames A:B]`: plays a FAP stream on
// a face with the CPU reference deformer and writes one OBJ per frame (vertex order and UVs kept).
#include <cstdio>
#include <iostream>

#include "cli_values.h"
#include "commands.h"
#include "common/error.h"
#include "common/obj_io.h"
#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"
#include "play_options.h"

namespace app {

namespace {
void registerAnimateCommand(CLI::App& cli) {
  CLI::App* cmd =
      cli.add_subcommand("animate", "Deform a face by a FAP stream on the CPU; one OBJ per frame");
  static std::string model, fap, out, frames;
  static PlayOptions play;
  cmd->add_option("--model", model,
                  "face folder (or its face.json); default: the built-in generic face");
  cmd->add_option("--fap", fap, "the .fap stream")->required();
  cmd->add_option("--out", out, "output folder for frame_NNNNN.obj")->required();
  cmd->add_option("--frames", frames, "inclusive frame range A:B (0-based)");
  addPlayOptions(*cmd, play);
  cmd->callback([] {
    // Read and validate everything before writing anything.
    const faps::FapStream stream = faps::readFap(fap, play.read);
    const face::Face face = face::loadFace(face::faceOrDefault(model, "--model"));
    const faps::FaceRig rig = face::buildRig(face, play.rig);
    const auto resolved = faps::resolveFrames(stream, play.resolve);
    const auto [first, last] = parseFrameRange(frames, static_cast<int>(resolved.size()));
    th::Mesh frameMesh = face.mesh;
    th::MatX3d positions;
    for (int i = first; i <= last; ++i) {
      rig.deform(faps::lowLevelValues(resolved[static_cast<size_t>(i)]), positions);
      frameMesh.V = positions;
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.obj", i);
      th::writeObj(std::filesystem::path(out) / name, frameMesh, nullptr,
                   "talkinghead animate: " + fap + " frame " + std::to_string(i));
    }
    std::cout << "wrote " << (last - first + 1) << " frames to " << out << "\n";
  });
}

const CommandRegistrar kRegistrar(20, registerAnimateCommand);
}  // namespace

}  // namespace app
