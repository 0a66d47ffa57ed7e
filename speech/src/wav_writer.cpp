#include "speech/wav_writer.h"

#include <bit>

#include "common/error.h"

namespace speech {

namespace {
void put32(std::ostream& o, uint32_t v) {
  const char b[4] = {static_cast<char>(v & 0xff), static_cast<char>((v >> 8) & 0xff),
                     static_cast<char>((v >> 16) & 0xff), static_cast<char>((v >> 24) & 0xff)};
  o.write(b, 4);
}
void put16(std::ostream& o, uint16_t v) {
  const char b[2] = {static_cast<char>(v & 0xff), static_cast<char>((v >> 8) & 0xff)};
  o.write(b, 2);
}
constexpr int64_t kMaxDataBytes = 0xffffffffll - 36;
}  // namespace

WavWriter::WavWriter(const std::filesystem::path& path, int sampleRate)
    : m_path(path), m_out(path, std::ios::binary | std::ios::trunc) {
  if (!m_out) throw th::EnvironmentError("cannot write " + path.string());
  m_out.write("RIFF", 4);
  put32(m_out, 36);
  m_out.write("WAVEfmt ", 8);
  put32(m_out, 16);
  put16(m_out, 1);  // PCM
  put16(m_out, 1);  // mono
  put32(m_out, static_cast<uint32_t>(sampleRate));
  put32(m_out, static_cast<uint32_t>(sampleRate) * 2);
  put16(m_out, 2);
  put16(m_out, 16);
  m_out.write("data", 4);
  put32(m_out, 0);
}

void WavWriter::write(const int16_t* samples, size_t count) {
  if (m_done) throw std::logic_error("WavWriter::write after finish");
  if ((m_samples + static_cast<int64_t>(count)) * 2 > kMaxDataBytes)
    throw th::EnvironmentError(m_path.string() + ": the audio exceeds the WAV format's 4 GiB");
  static_assert(std::endian::native == std::endian::little, "WAV is little-endian");
  m_out.write(reinterpret_cast<const char*>(samples), static_cast<std::streamsize>(count * 2));
  m_samples += static_cast<int64_t>(count);
  if (!m_out) throw th::EnvironmentError("write failed for " + m_path.string() + " (disk full?)");
}

void WavWriter::finish() {
  if (m_done) return;
  m_done = true;
  const auto bytes = static_cast<uint32_t>(m_samples * 2);
  m_out.seekp(4);
  put32(m_out, 36 + bytes);
  m_out.seekp(40);
  put32(m_out, bytes);
  m_out.close();
  if (!m_out) throw th::EnvironmentError("write failed for " + m_path.string() + " (disk full?)");
}

}  // namespace speech
