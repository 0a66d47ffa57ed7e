# libFuzzer targets for the untrusted-input readers (built only with -DTH_FUZZ=ON and clang).
# scripts/fuzz.sh builds and runs them briefly on the committed seed corpus.
foreach(name fuzz_fap_reader fuzz_fdp_reader fuzz_obj_reader fuzz_gltf_reader)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE th_faps th_common th_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
# The calibration's readers: landmarks JSON (the 56, and the one reader under it with its partial
# and feature-point forms) and the binding cache's payload.
foreach(name fuzz_landmarks_reader fuzz_landmarks_json_reader fuzz_binding_cache_reader)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE th_calibrate th_common th_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_include_directories(fuzz_landmarks_json_reader PRIVATE ${PROJECT_SOURCE_DIR}/tests/calibrate)
# The ARKit capture reader (app/arkit_capture.cpp, compiled in: it needs only faps and common).
add_executable(fuzz_arkit_capture_reader fuzz_arkit_capture_reader.cpp ${PROJECT_SOURCE_DIR}/app/arkit_capture.cpp)
target_include_directories(fuzz_arkit_capture_reader PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(fuzz_arkit_capture_reader PRIVATE th_faps th_common th_warnings)
target_link_options(fuzz_arkit_capture_reader PRIVATE -fsanitize=fuzzer)
# The edit script (app/edit_script.cpp, compiled in: it needs only common).
add_executable(fuzz_edit_script_reader fuzz_edit_script_reader.cpp ${PROJECT_SOURCE_DIR}/app/edit_script.cpp)
target_include_directories(fuzz_edit_script_reader PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(fuzz_edit_script_reader PRIVATE th_common th_warnings)
target_link_options(fuzz_edit_script_reader PRIVATE -fsanitize=fuzzer)
# The face manifest (face.json) of face/face.h.
add_executable(fuzz_face_manifest_reader fuzz_face_manifest_reader.cpp)
target_link_libraries(fuzz_face_manifest_reader PRIVATE th_face th_warnings)
target_link_options(fuzz_face_manifest_reader PRIVATE -fsanitize=fuzzer)
