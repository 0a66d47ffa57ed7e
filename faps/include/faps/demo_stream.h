#pragma once
// A deterministic demonstration FAP stream owned by the project (content for the README's main
// job and the render tests): blinks, a smile, raised brows, speech-like visemes through FAP 1,
// eye saccades and a slow head turn and nod. Values are FAPU counts.
#include "faps/fap_stream.h"

namespace faps {

FapStream demoStream(double seconds = 6.0, double fps = 25.0);

}  // namespace faps
