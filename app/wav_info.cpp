#include "wav_info.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "common/error.h"

namespace app {

namespace {
uint32_t le32(const unsigned char* p) {
  return p[0] | (p[1] << 8) | (p[2] << 16) | (uint32_t(p[3]) << 24);
}
uint16_t le16(const unsigned char* p) {
  return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
}  // namespace

WavInfo readWavInfo(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw th::InputError(name, 0, "cannot open the WAV file");
  unsigned char riff[12];
  if (!in.read(reinterpret_cast<char*>(riff), 12) || std::memcmp(riff, "RIFF", 4) != 0 ||
      std::memcmp(riff + 8, "WAVE", 4) != 0)
    throw th::InputError(name, 0, "not a RIFF/WAVE file", "header");
  WavInfo info;
  bool haveFormat = false;
  int blockAlign = 0;
  for (int chunks = 0; chunks < 1000; ++chunks) {
    unsigned char head[8];
    if (!in.read(reinterpret_cast<char*>(head), 8)) break;
    const uint32_t size = le32(head + 4);
    const std::string id(reinterpret_cast<char*>(head), 4);
    if (id == "fmt ") {
      if (size < 16 || size > 1024) throw th::InputError(name, 0, "bad fmt chunk size", "fmt");
      std::vector<unsigned char> fmt(size);
      if (!in.read(reinterpret_cast<char*>(fmt.data()), size))
        throw th::InputError(name, 0, "truncated fmt chunk", "fmt");
      info.format = le16(&fmt[0]);
      info.channels = le16(&fmt[2]);
      info.sampleRate = static_cast<int>(le32(&fmt[4]));
      blockAlign = le16(&fmt[12]);
      info.bitsPerSample = le16(&fmt[14]);
      if (info.format == 0xFFFE && size >= 26)
        info.format = le16(&fmt[24]);  // WAVE_FORMAT_EXTENSIBLE
      haveFormat = true;
      if (size & 1) in.ignore(1);
    } else if (id == "data") {
      if (!haveFormat) throw th::InputError(name, 0, "data chunk before fmt chunk", "data");
      if (info.channels <= 0 || info.sampleRate <= 0 || blockAlign <= 0)
        throw th::InputError(name, 0, "invalid channel count, sample rate or block size", "fmt");
      if (!((info.format == 1 && info.bitsPerSample == 16) ||
            (info.format == 3 && info.bitsPerSample == 32)))
        throw th::InputError(
            name, 0,
            "unsupported sample format (16-bit PCM or 32-bit float expected, got format " +
                std::to_string(info.format) + ", " + std::to_string(info.bitsPerSample) + " bits)",
            "fmt");
      info.dataOffset = static_cast<int64_t>(in.tellg());
      std::error_code ec;
      const auto fileSize = static_cast<int64_t>(std::filesystem::file_size(path, ec));
      int64_t bytes = size;
      if (!ec) bytes = std::min<int64_t>(bytes, fileSize - info.dataOffset);  // truncated files
      info.frameCount = bytes / blockAlign;
      return info;
    } else {
      in.ignore(static_cast<std::streamsize>(size) + (size & 1));
    }
  }
  throw th::InputError(name, 0, "no data chunk", "data");
}

void checkAudioMatchesStream(const std::filesystem::path& wav, const WavInfo& info,
                             double streamSeconds, double fps) {
  const double tolerance = std::max(2.0 / fps, 0.1);
  const double audio = info.durationSeconds();
  if (std::abs(audio - streamSeconds) > tolerance) {
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "audio lasts %.3f s but the FAP stream lasts %.3f s (more than %.3f s apart); "
                  "pass --allow-audio-mismatch to pad or cut the audio",
                  audio, streamSeconds, tolerance);
    throw th::InputError(wav.string(), 0, msg);
  }
}

}  // namespace app
