add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE th_common th_test_support th_warnings)
target_compile_definitions(test_cli PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
add_dependencies(test_cli talkinghead)
gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 60)

# Issue 22: the error contract, hostile inputs, transactional face folders, the cache.
add_executable(test_reliability test_reliability.cpp)
target_link_libraries(test_reliability PRIVATE th_app th_test_support th_warnings)
target_compile_definitions(test_reliability PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
add_dependencies(test_reliability talkinghead)
if(TARGET th_default_face)
  add_dependencies(test_reliability th_default_face)
endif()
# Fault injection: an LD_PRELOAD shim failing the n-th write or rename (fault_shim.c).
enable_language(C)
add_library(th_fault_shim MODULE fault_shim.c)
target_link_libraries(th_fault_shim PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(test_reliability th_fault_shim)
target_compile_definitions(test_reliability PRIVATE TH_FAULT_SHIM="$<TARGET_FILE:th_fault_shim>")
gtest_discover_tests(test_reliability DISCOVERY_TIMEOUT 60)

# The edit-script decoder (GPU-free: the scripted edit's untrusted input).
add_executable(test_edit_script test_edit_script.cpp)
target_link_libraries(test_edit_script PRIVATE th_app th_test_support th_warnings)
gtest_discover_tests(test_edit_script DISCOVERY_TIMEOUT 60)

# Texture transfer in `fit` (issue 16): a project-made textured head, bad colour inputs.
add_executable(test_texture_transfer test_texture_transfer.cpp)
target_link_libraries(test_texture_transfer PRIVATE th_app th_test_support th_warnings)
target_compile_definitions(test_texture_transfer PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
add_dependencies(test_texture_transfer talkinghead)
if(TARGET th_default_face)
  add_dependencies(test_texture_transfer th_default_face)
endif()
gtest_discover_tests(test_texture_transfer DISCOVERY_TIMEOUT 60)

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
if(TARGET th_engine)
  # edit on the GPU: goldens (tests/engine/golden/edit_*.png), GPU == CPU, the window under Xvfb.
  add_executable(test_edit_render test_edit_render.cpp)
  target_include_directories(test_edit_render PRIVATE ${PROJECT_SOURCE_DIR}/tests/engine)
  target_link_libraries(test_edit_render PRIVATE th_app_engine th_engine th_test_support th_warnings)
  target_compile_definitions(test_edit_render PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
  add_dependencies(test_edit_render talkinghead)
  if(TARGET th_default_face)
    add_dependencies(test_edit_render th_default_face)
  endif()
  gtest_discover_tests(test_edit_render DISCOVERY_TIMEOUT 60
    PROPERTIES RESOURCE_LOCK gpu ENVIRONMENT "MESA_SHADER_CACHE_DIR=${CMAKE_BINARY_DIR}/mesa_shader_cache")
endif()

add_executable(test_batch test_batch.cpp)
target_link_libraries(test_batch PRIVATE th_app th_test_support th_warnings)
target_compile_definitions(test_batch PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
add_dependencies(test_batch talkinghead)
gtest_discover_tests(test_batch DISCOVERY_TIMEOUT 60
  PROPERTIES RESOURCE_LOCK gpu ENVIRONMENT "MESA_SHADER_CACHE_DIR=${CMAKE_BINARY_DIR}/mesa_shader_cache")
if(TARGET th_default_face AND TARGET th_engine)
  # docs/batch.md's GNU parallel, Slurm array and Kubernetes Indexed Job recipes.
  add_test(NAME batch_recipes
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch_recipes.sh $<TARGET_FILE:talkinghead>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/batch_recipes ${TH_DEFAULT_FACE_DIR})
  set_tests_properties(batch_recipes PROPERTIES RESOURCE_LOCK gpu
    ENVIRONMENT "MESA_SHADER_CACHE_DIR=${CMAKE_BINARY_DIR}/mesa_shader_cache")
endif()
# `talkinghead export` (glTF): the GLB against the rig; every GLB goes to build/test_gltf for the
# node checks below (the gtest cases are their fixture).
add_executable(test_gltf_export test_gltf_export.cpp)
target_link_libraries(test_gltf_export PRIVATE th_app th_test_support th_warnings)
target_compile_definitions(test_gltf_export PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
add_dependencies(test_gltf_export talkinghead)
if(TARGET th_default_face)
  add_dependencies(test_gltf_export th_default_face)
endif()
gtest_discover_tests(test_gltf_export DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_SETUP gltf_files)
# The GLBs above, checked by the Khronos glTF-Validator (0 errors, 0 warnings) and loaded by
# three.js (names, animation, posed vertices against the rig). Skip when node tools are absent.
foreach(check validate three_check)
  add_test(NAME gltf_node_${check}
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/node/run_check.sh ${check}.mjs ${CMAKE_BINARY_DIR}/test_gltf)
  set_tests_properties(gltf_node_${check} PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED gltf_files)
endforeach()
# Poses an exported GLB as an OBJ in the face's vertex order (scripts/render-gltf-preview.sh).
add_executable(th_gltf_pose gltf_pose.cpp)
target_include_directories(th_gltf_pose PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(th_gltf_pose PRIVATE th_common th_warnings)
add_executable(test_arkit_capture test_arkit_capture.cpp)
target_link_libraries(test_arkit_capture PRIVATE th_app th_test_support th_warnings)
target_compile_definitions(test_arkit_capture PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
add_dependencies(test_arkit_capture talkinghead)
if(TARGET th_default_face)
  add_dependencies(test_arkit_capture th_default_face)
endif()
gtest_discover_tests(test_arkit_capture DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_SETUP gltf_files)

# The exit-code rule per subcommand (README "Errors and outputs").
add_executable(test_exit_codes test_exit_codes.cpp)
target_link_libraries(test_exit_codes PRIVATE th_common th_test_support th_warnings)
target_compile_definitions(test_exit_codes PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>"
  TH_DEFAULT_FACE_DIR="${TH_DEFAULT_FACE_DIR}")
if(TARGET th_engine)
  target_compile_definitions(test_exit_codes PRIVATE TH_WITH_ENGINE)
endif()
add_dependencies(test_exit_codes talkinghead)
if(TARGET th_default_face)
  add_dependencies(test_exit_codes th_default_face)
endif()
gtest_discover_tests(test_exit_codes DISCOVERY_TIMEOUT 60)

# The one parser of sizes, frame ranges and cameras.
add_executable(test_cli_values test_cli_values.cpp)
target_link_libraries(test_cli_values PRIVATE th_app th_test_support th_warnings)
if(TARGET th_app_engine)
  target_link_libraries(test_cli_values PRIVATE th_app_engine)
  target_compile_definitions(test_cli_values PRIVATE TH_WITH_ENGINE)
endif()
gtest_discover_tests(test_cli_values DISCOVERY_TIMEOUT 60)
