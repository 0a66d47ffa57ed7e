#pragma once
// A mono 16-bit PCM RIFF/WAVE file written as samples come (header sizes patched at the end).
// Errors: th::EnvironmentError (cannot open, write failed, over the format's 4 GiB).
#include <cstdint>
#include <filesystem>
#include <fstream>

namespace speech {

class WavWriter {
 public:
  WavWriter(const std::filesystem::path& path, int sampleRate);
  void write(const int16_t* samples, size_t count);
  void finish();  // patches the sizes and closes; further writes are errors
  int64_t samples() const { return m_samples; }

 private:
  std::filesystem::path m_path;
  std::ofstream m_out;
  int64_t m_samples = 0;
  bool m_done = false;
};

}  // namespace speech
