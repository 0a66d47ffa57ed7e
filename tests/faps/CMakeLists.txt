add_executable(test_faps
  test_fap_table.cpp
  test_fap_reader.cpp
  test_fdp.cpp
  test_fapu.cpp
  test_face_rig.cpp
  test_end_to_end.cpp
  test_demo_stream.cpp
)
target_link_libraries(test_faps PRIVATE th_faps th_face th_test_support th_warnings)
target_compile_definitions(test_faps PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
add_dependencies(test_faps talkinghead)
gtest_discover_tests(test_faps DISCOVERY_TIMEOUT 60)
