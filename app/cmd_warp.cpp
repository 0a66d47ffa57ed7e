// `talkinghead warp --model FACE --out DIR [--strength S]`: writes a smoothly warped copy of a
// face's mesh with its landmarks (same vertex indices) — a ready-made input head for `fit`.
#include <iostream>
#include <memory>

#include "cli_checks.h"
#include "commands.h"
#include "common/obj_io.h"
#include "common/staged_folder.h"
#include "face/face.h"
#include "synthetic_head.h"

namespace app {
namespace {

struct WarpArgs {
  std::string model, out;
  double strength = 1.0;
};

void registerWarpCommand(CLI::App& cli) {
  auto a = std::make_shared<WarpArgs>();  // owned by the callback
  CLI::App* cmd =
      cli.add_subcommand("warp", "Make a synthetic input head by smoothly warping a face");
  cmd->add_option("--model", a->model, "face folder (or its face.json)")->required();
  cmd->add_option("--out", a->out, "output folder (head.obj, head.landmarks.json)")->required();
  cmd->add_option("--strength", a->strength, "warp strength (0 = identity)")
      ->check(FiniteRange(0.0, 3.0));
  cmd->callback([a] {
    // Written as a whole (common/staged_folder.h): an existing head folder is replaced only by a
    // complete new one, and an unwritable --out fails before any work.
    th::StagedFolder staged(a->out, "head.obj", "--out");
    const face::Face face = face::loadFace(a->model);
    th::Mesh head = face.mesh;
    head.V = warpHead(face.mesh.V, a->strength);
    // An input head is plain geometry: no UVs or materials.
    head.UV.resize(0, 2);
    head.FUV.resize(0, 3);
    head.materialLibrary.clear();
    head.materialName.clear();
    calibrate::Landmarks landmarks = face.landmarks;
    for (calibrate::Landmark& l : landmarks.points)
      if (l.vertex >= 0) l.position = head.V.row(l.vertex).transpose();
    const std::filesystem::path& dir = staged.path();
    th::writeObj(dir / "head.obj", head, nullptr, "talkinghead warp of " + face.manifest.name);
    calibrate::writeLandmarks(dir / "head.landmarks.json", landmarks, "head.obj");
    staged.commit();
    std::cout << "wrote " << (std::filesystem::path(a->out) / "head.obj").string()
              << " and head.landmarks.json\n";
  });
}

const CommandRegistrar kRegistrar(40, registerWarpCommand);
}  // namespace

}  // namespace app
