#include "speech/speech_stream.h"

#include <algorithm>
#include <cmath>

namespace speech {

SpeechStream::SpeechStream(const Utterance& u, const SpeechStreamOptions& options)
    : m_mouth(u, options.coarticulation), m_live(u, options.liveliness), m_options(options) {
  m_frames = std::max(1, static_cast<int>(std::lround(u.duration * options.fps)));
  m_mask = mouthFaps();
  m_mask.set(0);
  if (options.liveliness.expression > 0 && options.liveliness.intensity > 0) m_mask.set(1);
  if (options.liveliness.blinks)
    for (int n : {19, 20, 21, 22}) m_mask.set(static_cast<size_t>(n - 1));
  if (options.liveliness.headMotion)
    for (int n : {48, 49, 50}) m_mask.set(static_cast<size_t>(n - 1));
}

faps::FapFrame SpeechStream::frame(int i) const {
  const double t = i / m_options.fps;
  const MouthFrame mouth = m_mouth.at(t, 1.0 / m_options.fps);
  std::array<double, faps::kFapCount> v = mouth.values;
  m_live.apply(t, mouth, v);
  faps::FapFrame f;
  f.frameNumber = i;
  f.mask = m_mask;
  for (size_t k = 2; k < v.size(); ++k)
    if (m_mask[k])
      f.values[k] = std::round(std::clamp(v[k], m_options.minValue[k], m_options.maxValue[k]));
  f.viseme = mouth.viseme;
  if (m_mask[1]) {
    f.expression.select1 = m_options.liveliness.expression;
    f.expression.intensity1 =
        static_cast<int>(std::lround(63.0 * std::clamp(m_options.liveliness.intensity, 0.0, 1.0)));
    f.expression.define = 1;
  }
  return f;
}

faps::FapStream SpeechStream::header() const {
  faps::FapStream s;
  s.version = "2.1";
  s.name = m_options.name;
  s.fps = m_options.fps;
  s.declaredFrameCount = m_frames;
  return s;
}

void writeSpeechFap(std::ostream& out, const SpeechStream& stream) {
  out << faps::formatFapHeader(stream.header(), static_cast<size_t>(stream.frameCount()));
  std::string chunk;
  for (int i = 0; i < stream.frameCount(); ++i) {
    faps::appendFapFrame(chunk, stream.frame(i));
    if (chunk.size() > (1u << 16)) {
      out << chunk;
      chunk.clear();
    }
  }
  out << chunk;
}

}  // namespace speech
