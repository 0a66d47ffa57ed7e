# The `talkinghead` executable: the only target that links engine, calibrate and faps.
# Library part: the shared CLI helpers (also used by tests).
add_library(th_app STATIC
  batch.cpp
  edit_script.cpp
  edit_session.cpp
  cli_values.cpp
  interrupt.cpp
  gltf_export.cpp
  arkit_capture.cpp
  play_options.cpp
  synthetic_head.cpp
  wav_info.cpp
)
target_include_directories(th_app PUBLIC .)
target_link_libraries(th_app PUBLIC th_face th_faps th_calibrate th_speech th_common CLI11::CLI11 PRIVATE th_warnings)

# Subcommands register themselves (commands.h); compile them into the executable directly so
# the linker keeps every registrar.
file(GLOB TH_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
if(NOT TARGET th_engine)
  # render/play need the Vulkan engine.
  list(FILTER TH_COMMAND_SOURCES EXCLUDE REGEX "cmd_(render|play|bench|edit)\\.cpp$")
endif()
add_executable(talkinghead main.cpp ${TH_COMMAND_SOURCES})
target_link_libraries(talkinghead PRIVATE th_app th_warnings)
if(TARGET th_default_face)
  add_dependencies(talkinghead th_default_face)
endif()
if(TARGET th_engine)
  # The bridge from faces/rigs to the engine's deformable mesh (also used by engine tests).
  add_library(th_app_engine STATIC camera_option.cpp engine_face.cpp frame_writer.cpp edit_scene.cpp edit_actions.cpp video_export.cpp render_job.cpp)
  target_link_libraries(th_app_engine PUBLIC th_app th_engine PRIVATE th_warnings)
  target_link_libraries(talkinghead PRIVATE th_app_engine th_engine)
endif()
