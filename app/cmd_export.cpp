// `talkinghead export --model FACE --out FILE.glb|.gltf [--fap STREAM] [--targets SETS]
//  [--normals] [--quantize] [--no-texture] [--drop-empty]`: the face as a glTF 2.0 scene with morph
//  targets
// and, with --fap, the stream baked as an animation (app/gltf_export.h).
#include <chrono>
#include <iostream>
#include <memory>

#include "commands.h"
#include "common/error.h"
#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"
#include "gltf_export.h"
#include "play_options.h"

namespace app {

namespace {
struct ExportArgs {
  std::string model, fap, out, targets = "faps";
  bool normals = false, noTexture = false, dropEmpty = false, quantize = false;
  PlayOptions play;
};

void registerExportCommand(CLI::App& cli) {
  CLI::App* cmd = cli.add_subcommand(
      "export", "Write a face as glTF 2.0 (GLB or .gltf) with morph targets and a baked stream");
  auto a = std::make_shared<ExportArgs>();  // owned by the callback
  cmd->add_option("--model", a->model,
                  "face folder (or its face.json); default: the built-in generic face");
  cmd->add_option("--out", a->out, "output .glb or .gltf")->required();
  cmd->add_option("--fap", a->fap, "a .fap stream to bake as the animation");
  cmd->add_option("--targets", a->targets,
                  "comma-separated morph target sets: faps, visemes, oculus, arkit, vrm "
                  "(default faps)");
  cmd->add_flag("--normals", a->normals, "write NORMAL and per-target normal deltas");
  cmd->add_flag(
      "--quantize", a->quantize,
      "KHR_mesh_quantization: int16 positions/targets/normals, uint16 UVs, uint8 weights");
  cmd->add_flag("--no-texture", a->noTexture, "leave out the face's texture");
  cmd->add_flag("--drop-empty", a->dropEmpty, "leave out morph targets that move nothing");
  addPlayOptions(*cmd, a->play);
  cmd->callback([a] {
    const auto t0 = std::chrono::steady_clock::now();
    // Validate everything before writing anything.
    GltfExportOptions options;
    options.sets = parseTargetSets(a->targets, "--targets");
    options.normals = a->normals;
    options.texture = !a->noTexture;
    options.dropEmpty = a->dropEmpty;
    options.quantize = a->quantize;
    {
      std::string ext = std::filesystem::path(a->out).extension().string();
      for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (ext != ".glb" && ext != ".gltf")
        throw th::InputError(a->out, 0, "the output must end in .glb or .gltf", "--out");
    }
    const face::Face face = face::loadFace(face::faceOrDefault(a->model, "--model"));
    const faps::FaceRig rig = face::buildRig(face, a->play.rig);
    BakedStream baked;
    if (!a->fap.empty()) {
      const faps::FapStream stream = faps::readFap(a->fap, a->play.read);
      if (stream.fps <= 0)
        throw th::InputError(a->fap, 0, "the stream's frame rate must be positive", "fps");
      const auto resolved = faps::resolveFrames(stream, a->play.resolve);
      if (static_cast<double>(resolved.size()) / stream.fps > 3600.0)
        throw th::InputError(a->fap, 0, "the stream is longer than one hour; not baked", "frames");
      baked.source = a->fap;
      baked.fps = stream.fps;
      baked.maskedPolicy = a->play.resolve.maskPolicy == faps::MaskPolicy::Hold ? "hold" : "zero";
      for (const auto& f : resolved) baked.frames.push_back(faps::lowLevelValues(f));
      // The weights channel drives the FAP targets: make sure they are there.
      if (std::find(options.sets.begin(), options.sets.end(), TargetSet::Faps) ==
          options.sets.end())
        options.sets.insert(options.sets.begin(), TargetSet::Faps);
    }
    const th::GltfBuilder doc =
        buildFaceGltf(face, rig, options, a->fap.empty() ? nullptr : &baked);
    doc.write(a->out);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const size_t targetCount = doc.json()["meshes"][0]["extras"]["targetNames"].size();
    std::cout << "wrote " << a->out << ": " << targetCount << " morph targets, "
              << doc.json()["meshes"][0]["primitives"].size() << " primitives"
              << (a->fap.empty() ? ""
                                 : ", " + std::to_string(baked.frames.size()) + " frames baked")
              << " (" << seconds << " s)\n";
  });
}

const CommandRegistrar kRegistrar(25, registerExportCommand);
}  // namespace

}  // namespace app
