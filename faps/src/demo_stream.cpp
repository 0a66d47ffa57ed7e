#include "faps/demo_stream.h"

#include <cmath>
#include <numbers>

namespace faps {
namespace {

// Smooth bump: 0 outside [start, start + length], 1 in the middle, raised-cosine edges.
double bump(double t, double start, double length) {
  if (t <= start || t >= start + length) return 0.0;
  return 0.5 - 0.5 * std::cos(2 * std::numbers::pi * (t - start) / length);
}

}  // namespace

FapStream demoStream(double seconds, double fps) {
  FapStream s;
  s.version = "2.1";
  s.name = "talkinghead demo";
  s.fps = fps;
  const int count = std::max(1, static_cast<int>(std::lround(seconds * fps)));
  s.declaredFrameCount = count;
  // Visemes of a short utterance ("hello, world"): (viseme, start s, length s).
  struct Syllable {
    int viseme;
    double start, length;
  };
  const Syllable speech[] = {{8, 0.6, 0.25},  {11, 0.8, 0.3}, {8, 1.05, 0.2},
                             {13, 1.2, 0.35}, {14, 1.9, 0.3}, {13, 2.15, 0.3},
                             {9, 2.4, 0.25},  {8, 2.6, 0.2},  {4, 2.75, 0.25}};
  for (int i = 0; i < count; ++i) {
    const double t = i / fps;
    FapFrame f;
    f.frameNumber = i;
    auto set = [&](int fap, double value) {
      f.mask.set(static_cast<size_t>(fap - 1));
      f.values[static_cast<size_t>(fap - 1)] = std::round(value);
    };
    // Viseme: the strongest active syllable, blended with the next by its envelope.
    int best = 0;
    double bestWeight = 0;
    for (const Syllable& syl : speech) {
      const double w = bump(t, syl.start, syl.length);
      if (w > bestWeight) {
        bestWeight = w;
        best = syl.viseme;
      }
    }
    f.mask.set(0);
    f.viseme = {best, 0, static_cast<int>(std::lround(63 * bestWeight)), 0};
    // Blinks at 1.5 s and 4.2 s (eyelids close by one IRISD0 = 1024).
    const double blink = std::max(bump(t, 1.5, 0.25), bump(t, 4.2, 0.25));
    set(19, 1024 * blink);
    set(20, 1024 * blink);
    set(21, 200 * blink);
    set(22, 200 * blink);
    // A smile from 3.2 s to 5.6 s.
    const double smile = bump(t, 3.2, 2.4);
    for (int fap : {6, 7, 53, 54}) set(fap, 260 * smile);
    for (int fap : {12, 13, 59, 60}) set(fap, 300 * smile);
    set(41, 300 * smile);
    set(42, 300 * smile);
    // Brows up with the greeting.
    const double brows = bump(t, 0.4, 1.2);
    for (int fap : {31, 32, 33, 34, 35, 36}) set(fap, 220 * brows);
    // Eye saccades: look left, then right.
    const double gaze = 1200 * (bump(t, 2.0, 1.0) - bump(t, 3.5, 1.0));
    set(23, gaze);
    set(24, gaze);
    // Head: slow turn and a small nod.
    set(49, 9000 * std::sin(2 * std::numbers::pi * t / seconds));
    set(48, 3000 * bump(t, 4.4, 1.2));
    set(50, 1500 * std::sin(4 * std::numbers::pi * t / seconds));
    s.frames.push_back(f);
  }
  return s;
}

}  // namespace faps
