// `talkinghead fap from-arkit CAPTURE --out STREAM.fap [--model FACE] [--fps F]` and
// `talkinghead fap to-arkit STREAM --out CAPTURE.csv [--model FACE]`: ARKit blendshape captures
// ↔ FAP streams through faps/arkit.h (app/arkit_capture.h documents the accepted columns).
#include <iostream>
#include <memory>

#include "arkit_capture.h"
#include "commands.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "face/face.h"
#include "faps/high_level.h"
#include "play_options.h"

namespace app {

namespace {
struct FromArkitArgs {
  std::string capture, out, model;
  double fps = 0, timecodeRate = 60;
};
struct ToArkitArgs {
  std::string stream, toOut, toModel;
  PlayOptions play;
};

void registerFapArkitCommands(CLI::App& cli) {
  CLI::App* fap = cli.get_subcommand("fap");  // made by cmd_fap.cpp (registered before: order 10)
  CLI::App* from = fap->add_subcommand(
      "from-arkit", "Turn an ARKit capture (Live Link Face CSV, JSON lines) into a FAP stream");
  auto f = std::make_shared<FromArkitArgs>();  // owned by the callback
  from->add_option("CAPTURE", f->capture, "Live Link Face .csv or JSON-lines capture")->required();
  from->add_option("--out", f->out, "output .fap")->required();
  from->add_option("--model", f->model,
                   "face whose rig should play the stream (FAPs it lacks are listed)");
  from->add_option("--fps", f->fps, "resample to this frame rate (default: the capture's)")
      ->check(CLI::Range(1.0, 1000.0));
  from->add_option("--timecode-rate", f->timecodeRate, "frames per second of HH:MM:SS:FF timecodes")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  from->callback([f] {
    const ArkitCapture c = readArkitCapture(f->capture, f->timecodeRate);
    const faps::FapStream stream = arkitToFap(c, f->fps, f->capture);
    if (!f->model.empty()) {
      const face::Face face = face::loadFace(face::faceOrDefault(f->model, "--model"));
      const faps::FaceRig rig = face::buildRig(face);
      const auto used = stream.fapsUsed();
      std::string missing;
      for (int n = 1; n <= faps::kFapCount; ++n)
        if (used[static_cast<size_t>(n - 1)] && !rig.active[static_cast<size_t>(n - 1)])
          missing += " " + std::to_string(n);
      if (!missing.empty()) std::cerr << "note: the face does not animate FAPs" << missing << "\n";
    }
    faps::writeFap(f->out, stream);
    std::cout << "wrote " << f->out << ": " << stream.frames.size() << " frames at " << stream.fps
              << " fps from " << c.times.size() << " capture rows\n";
  });

  CLI::App* to = fap->add_subcommand(
      "to-arkit", "Fit ARKit blendshape weights to a FAP stream (least squares); Live Link CSV");
  auto t = std::make_shared<ToArkitArgs>();
  to->add_option("STREAM", t->stream, "the .fap stream")->required();
  to->add_option("--out", t->toOut, "output .csv")->required();
  to->add_option("--model", t->toModel,
                 "face whose FAPU weigh the fit (default: the built-in face)");
  to->callback([t] {
    const faps::FapStream s = faps::readFap(t->stream, t->play.read);
    const face::Face face = face::loadFace(face::faceOrDefault(t->toModel, "--model"));
    const faps::FaceRig rig = face::buildRig(face);
    std::vector<std::array<double, faps::kFapCount>> frames;
    for (const auto& frame : faps::resolveFrames(s, t->play.resolve))
      frames.push_back(faps::lowLevelValues(frame));
    const ArkitCapture c = fapToArkit(frames, s.fps, rig);
    th::writeFileAtomically(t->toOut, formatArkitCsv(c));
    std::cout << "wrote " << t->toOut << ": " << c.times.size() << " rows\n";
  });
}

const CommandRegistrar kRegistrar(11, registerFapArkitCommands);
}  // namespace

}  // namespace app
