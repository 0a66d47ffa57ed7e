# speech: text → voice (libespeak-ng), timed phonemes → visemes → coarticulated FAP streams.
# Depends on faps (viseme and expression tables, the .fap writer) and common; no GPU.
pkg_check_modules(ESPEAK_NG REQUIRED IMPORTED_TARGET espeak-ng)
add_library(th_speech STATIC
  src/phonemes.cpp
  src/viseme_map.cpp
  src/coarticulation.cpp
  src/liveliness.cpp
  src/speech_stream.cpp
  src/wav_writer.cpp
  src/espeak_synth.cpp
  src/lip_sync_metrics.cpp
)
target_include_directories(th_speech PUBLIC include)
target_link_libraries(th_speech PUBLIC th_faps th_common PRIVATE PkgConfig::ESPEAK_NG th_warnings)
