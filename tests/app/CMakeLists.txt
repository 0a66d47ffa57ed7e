add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE th_common th_test_support th_warnings)
target_compile_definitions(test_cli PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
add_dependencies(test_cli talkinghead)
gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 60)

add_executable(test_fit_refined test_fit_refined.cpp)
target_link_libraries(test_fit_refined PRIVATE th_app th_test_support th_warnings)
gtest_discover_tests(test_fit_refined DISCOVERY_TIMEOUT 60)

if(TARGET th_engine)
  # `talkinghead edit` (scripted) and its session; the command needs the engine.
  add_executable(test_edit test_edit.cpp)
  target_link_libraries(test_edit PRIVATE th_app th_test_support th_warnings)
  target_compile_definitions(test_edit PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
  add_dependencies(test_edit talkinghead)
  if(TARGET th_default_face)
    add_dependencies(test_edit th_default_face)
  endif()
  gtest_discover_tests(test_edit DISCOVERY_TIMEOUT 60
    PROPERTIES RESOURCE_LOCK gpu ENVIRONMENT "MESA_SHADER_CACHE_DIR=${CMAKE_BINARY_DIR}/mesa_shader_cache")
endif()
