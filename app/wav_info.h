#pragma once
// RIFF/WAVE header reader: enough to check an audio track against a FAP stream's length and
// to play PCM audio (16-bit integer or 32-bit float, any channel count).
#include <cstdint>
#include <filesystem>
#include <vector>

namespace app {

struct WavInfo {
  int sampleRate = 0;
  int channels = 0;
  int bitsPerSample = 0;
  int format = 0;          // 1 PCM, 3 IEEE float
  int64_t frameCount = 0;  // samples per channel
  int64_t dataOffset = 0;  // byte offset of the sample data in the file
  double durationSeconds() const { return sampleRate > 0 ? double(frameCount) / sampleRate : 0.0; }
};

// Throws th::InputError naming the file and the broken field.
WavInfo readWavInfo(const std::filesystem::path& path);

// Throws th::InputError when |audio − stream| exceeds max(2 frame periods, 0.1 s).
void checkAudioMatchesStream(const std::filesystem::path& wav, const WavInfo& info,
                             double streamSeconds, double fps);

}  // namespace app
