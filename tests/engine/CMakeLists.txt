# Engine tests: headless rendering on lavapipe (CI forces it with VK_DRIVER_FILES), validation
# layer on, golden images in golden/ (regenerate with scripts/update-goldens.sh only).
if(NOT TARGET th_engine)
  return()
endif()
add_executable(test_engine
  test_renderer.cpp
  test_face_deformation.cpp
  test_default_face_render.cpp
  test_texture_transfer_render.cpp
  test_frame_writer.cpp
  test_render_command.cpp
  test_play_command.cpp
  test_mesh_packing.cpp
  test_owned_handles.cpp
)
target_link_libraries(test_engine PRIVATE th_engine th_app_engine th_test_support th_warnings)
# The packing and handle tests reach the engine's private headers (no device needed).
target_include_directories(test_engine PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
target_compile_definitions(test_engine PRIVATE TH_TALKINGHEAD_EXE="$<TARGET_FILE:talkinghead>")
add_dependencies(test_engine talkinghead)
if(TARGET th_default_face)
  add_dependencies(test_engine th_default_face)  # the built-in face the tests render
endif()
# GPU tests share one device (lavapipe uses both cores): never run two at once.
gtest_discover_tests(test_engine DISCOVERY_TIMEOUT 60
  PROPERTIES RESOURCE_LOCK gpu ENVIRONMENT "MESA_SHADER_CACHE_DIR=${CMAKE_BINARY_DIR}/mesa_shader_cache")
