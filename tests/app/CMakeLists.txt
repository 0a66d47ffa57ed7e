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
