// `talkinghead animate --model FACE --fap STREAM --out DIR [--frames A:B]`: plays a FAP stream on
// a face with the CPU reference deformer and writes one OBJ per frame (vertex order and UVs kept).
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli_values.h"
#include "commands.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/obj_io.h"
#include "common/staged_folder.h"
#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"
#include "interrupt.h"
#include "play_options.h"

namespace app {

namespace {
struct AnimateArgs {
  std::string model, fap, out, frames;
  PlayOptions play;
};

void registerAnimateCommand(CLI::App& cli) {
  auto a = std::make_shared<AnimateArgs>();  // owned by the callback
  CLI::App* cmd =
      cli.add_subcommand("animate", "Deform a face by a FAP stream on the CPU; one OBJ per frame");
  cmd->add_option("--model", a->model,
                  "face folder (or its face.json); default: the built-in generic face");
  cmd->add_option("--fap", a->fap, "the .fap stream")->required();
  cmd->add_option("--out", a->out, "output folder for frame_NNNNN.obj")->required();
  cmd->add_option("--frames", a->frames, "inclusive frame range A:B (0-based)");
  addPlayOptions(*cmd, a->play);
  cmd->callback([a] {
    // Read and validate everything before writing anything.
    const faps::FapStream stream = faps::readFap(a->fap, a->play.read);
    const face::Face face = face::loadFace(face::faceOrDefault(a->model, "--model"));
    const faps::FaceRig rig = face::buildRig(face, a->play.rig);
    const auto resolved = faps::resolveFrames(stream, a->play.resolve);
    const auto [first, last] = parseFrameRange(a->frames, static_cast<int>(resolved.size()));
    // Transactional like render --out: the frames go into a staging folder swapped in whole
    // with frames.json (its marker), so a shorter rerun never leaves stale frames behind and
    // an interrupted one leaves the earlier folder as it was.
    th::StagedFolder staged(a->out, "frames.json", "--out");
    installInterruptHandlers();
    th::Mesh frameMesh = face.mesh;
    th::MatX3d positions;
    for (int i = first; i <= last; ++i) {
      throwIfInterrupted();
      rig.deform(faps::lowLevelValues(resolved[static_cast<size_t>(i)]), positions);
      frameMesh.V = positions;
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.obj", i);
      th::writeObj(staged.path() / name, frameMesh, nullptr,
                   "talkinghead animate: " + a->fap + " frame " + std::to_string(i));
    }
    th::writeJsonFile(staged.path() / "frames.json", {{"format", "talkinghead-frames"},
                                                      {"first", first},
                                                      {"last", last},
                                                      {"fps", stream.fps},
                                                      {"pattern", "frame_%05d.obj"}});
    staged.commit();
    std::cout << "wrote " << (last - first + 1) << " frames to " << a->out << "\n";
  });
}

const CommandRegistrar kRegistrar(20, registerAnimateCommand);
}  // namespace

}  // namespace app
