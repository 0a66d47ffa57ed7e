// `talkinghead export --model FACE --out FILE.glb|.gltf [--fap STREAM] [--targets SETS]
//  [--normals] [--quantize] [--no-texture] [--drop-empty]`: the face as a glTF 2.0 scene with morph
//  targets
// and, with --fap, the stream baked as an animation (app/gltf_export.h).
#include <chrono>
#include <iostream>

#include "commands.h"
#include "common/error.h"
#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"
#include "gltf_export.h"
#include "play_options.h"

namespace app {

namespace {
void registerExportCommand(CLI::App& cli) {
  CLI::App* cmd = cli.add_subcommand(
      "export", "Write a face as glTF 2.0 (GLB or .gltf) with morph targets and a baked stream");
  static std::string model, fap, out, targets = "faps";
  static bool normals = false, noTexture = false, dropEmpty = false, quantize = false;
  static PlayOptions play;
  cmd->add_option("--model", model,
                  "face folder (or its face.json); default: the built-in generic face");
  cmd->add_option("--out", out, "output .glb or .gltf")->required();
  cmd->add_option("--fap", fap, "a .fap stream to bake as the animation");
  cmd->add_option("--targets", targets,
                  "comma-separated morph target sets: faps, visemes, oculus, arkit, vrm "
                  "(default faps)");
  cmd->add_flag("--normals", normals, "write NORMAL and per-target normal deltas");
  cmd->add_flag(
      "--quantize", quantize,
      "KHR_mesh_quantization: int16 positions/targets/normals, uint16 UVs, uint8 weights");
  cmd->add_flag("--no-texture", noTexture, "leave out the face's texture");
  cmd->add_flag("--drop-empty", dropEmpty, "leave out morph targets that move nothing");
  addPlayOptions(*cmd, play);
  cmd->callback([] {
    const auto t0 = std::chrono::steady_clock::now();
    // Validate everything before writing anything.
    GltfExportOptions options;
    options.sets = parseTargetSets(targets, "--targets");
    options.normals = normals;
    options.texture = !noTexture;
    options.dropEmpty = dropEmpty;
    options.quantize = quantize;
    {
      std::string ext = std::filesystem::path(out).extension().string();
      for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (ext != ".glb" && ext != ".gltf")
        throw th::InputError(out, 0, "the output must end in .glb or .gltf", "--out");
    }
    const face::Face face = face::loadFace(face::faceOrDefault(model, "--model"));
    const faps::FaceRig rig = face::buildRig(face, play.rig);
    BakedStream baked;
    if (!fap.empty()) {
      const faps::FapStream stream = faps::readFap(fap, play.read);
      if (stream.fps <= 0)
        throw th::InputError(fap, 0, "the stream's frame rate must be positive", "fps");
      const auto resolved = faps::resolveFrames(stream, play.resolve);
      if (static_cast<double>(resolved.size()) / stream.fps > 3600.0)
        throw th::InputError(fap, 0, "the stream is longer than one hour; not baked", "frames");
      baked.source = fap;
      baked.fps = stream.fps;
      baked.maskedPolicy = play.resolve.maskPolicy == faps::MaskPolicy::Hold ? "hold" : "zero";
      for (const auto& f : resolved) baked.frames.push_back(faps::lowLevelValues(f));
      // The weights channel drives the FAP targets: make sure they are there.
      if (std::find(options.sets.begin(), options.sets.end(), TargetSet::Faps) ==
          options.sets.end())
        options.sets.insert(options.sets.begin(), TargetSet::Faps);
    }
    const th::GltfBuilder doc = buildFaceGltf(face, rig, options, fap.empty() ? nullptr : &baked);
    doc.write(out);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const size_t targetCount = doc.json()["meshes"][0]["extras"]["targetNames"].size();
    std::cout << "wrote " << out << ": " << targetCount << " morph targets, "
              << doc.json()["meshes"][0]["primitives"].size() << " primitives"
              << (fap.empty() ? "" : ", " + std::to_string(baked.frames.size()) + " frames baked")
              << " (" << seconds << " s)\n";
  });
}

const CommandRegistrar kRegistrar(25, registerExportCommand);
}  // namespace

}  // namespace app
