#pragma once
// Options shared by every command that plays a FAP stream (animate, render, play).
#include <CLI/CLI.hpp>

#include "faps/face_rig.h"
#include "faps/fap_stream.h"

namespace app {

struct PlayOptions {
  faps::FapReadOptions read;
  faps::ResolveOptions resolve;
  faps::RigOptions rig;
};

void addPlayOptions(CLI::App& cmd, PlayOptions& options);

}  // namespace app
