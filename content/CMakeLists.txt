# content: the project's own generic MPEG-4 face, generated from code at build time.
add_library(th_content_gen STATIC
  generator/head_sculpt.cpp
  generator/mesher.cpp
  generator/build_surfaces.cpp
  generator/feature_points.cpp
  generator/uv_texture.cpp
)
target_include_directories(th_content_gen PUBLIC generator)
target_link_libraries(th_content_gen PUBLIC th_common Eigen3::Eigen PRIVATE PkgConfig::STB th_warnings)

add_executable(th_make_default_face generator/main.cpp)
target_link_libraries(th_make_default_face PRIVATE th_content_gen th_face th_faps th_calibrate th_common PkgConfig::STB th_warnings)

add_executable(th_preview_face tools/preview_face.cpp)
target_link_libraries(th_preview_face PRIVATE th_common PkgConfig::STB th_warnings)

# Where the FAP zones fold triangles under the FAP streams (content/README.md "Folds").
add_executable(th_fold_probe EXCLUDE_FROM_ALL tools/fold_probe.cpp)
target_link_libraries(th_fold_probe PRIVATE th_faps th_common th_warnings)

# The default face, generated at build time into the build tree (a few seconds; nothing large
# is committed). Every command and test that needs a face without ../shared uses this folder.
set(TH_DEFAULT_FACE_DIR ${CMAKE_BINARY_DIR}/content/default-face CACHE INTERNAL "generated default face")
# Where automatic landmarks are carried from on the default face (README "Proposal points").
set(TH_DEFAULT_FACE_PROPOSAL ${CMAKE_CURRENT_SOURCE_DIR}/default-face-proposal.landmarks.json
    CACHE INTERNAL "learned proposal points of the default face")
add_custom_command(
  OUTPUT ${TH_DEFAULT_FACE_DIR}/face.json ${TH_DEFAULT_FACE_DIR}/generic_head.obj
         ${TH_DEFAULT_FACE_DIR}/generic_head.fdp ${TH_DEFAULT_FACE_DIR}/skin.png
         ${TH_DEFAULT_FACE_DIR}/proposal.landmarks.json
  COMMAND th_make_default_face ${TH_DEFAULT_FACE_DIR} ${TH_DEFAULT_FACE_PROPOSAL}
  DEPENDS th_make_default_face ${TH_DEFAULT_FACE_PROPOSAL}
  COMMENT "Generating the default face (content/generator)"
  VERBATIM)
add_custom_target(th_default_face ALL DEPENDS ${TH_DEFAULT_FACE_DIR}/face.json)
