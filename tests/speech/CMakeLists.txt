# speech/: viseme map, phoneme readers, coarticulation, espeak-ng synthesis; `say` end to end.
add_executable(test_speech test_speech_core.cpp test_espeak_synth.cpp)
target_link_libraries(test_speech PRIVATE th_speech th_test_support th_warnings)
gtest_discover_tests(test_speech DISCOVERY_TIMEOUT 60)

add_executable(test_say test_say.cpp)
target_link_libraries(test_say PRIVATE th_app th_speech th_test_support th_warnings)
target_compile_definitions(test_say PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
add_dependencies(test_say talkinghead)
if(TARGET th_default_face)
  add_dependencies(test_say th_default_face)
endif()
gtest_discover_tests(test_say DISCOVERY_TIMEOUT 60
  PROPERTIES RESOURCE_LOCK gpu ENVIRONMENT "MESA_SHADER_CACHE_DIR=${CMAKE_BINARY_DIR}/mesa_shader_cache")
