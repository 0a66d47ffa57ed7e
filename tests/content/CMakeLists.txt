# Tests of the generated default face (content/) and of the zone builder / `fdp build`.
th_add_test(test_content
  SOURCES
    mesh_checks.cpp
    test_default_face_geometry.cpp
    test_default_face_anthropometry.cpp
    test_default_face_animation.cpp
    test_fdp_build.cpp
    test_default_face_fit.cpp
    test_face_parts.cpp
    test_default_face_proposal.cpp
  LIBS th_face th_faps th_calibrate th_common CLI)
target_compile_definitions(test_content PRIVATE
  TH_DEFAULT_FACE_DIR="${TH_DEFAULT_FACE_DIR}"
  TH_MAKE_DEFAULT_FACE_EXE="$<TARGET_FILE:th_make_default_face>"
  TH_DEFAULT_FACE_PROPOSAL="${TH_DEFAULT_FACE_PROPOSAL}")
add_dependencies(test_content th_default_face)

if(TARGET th_engine)
  # scripts/contact-sheet.sh: the default face fitted to the six shared heads, rendered beside
  # them (the README's picture); it says so and draws nothing without ../shared.
  add_test(NAME contact_sheet
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/contact-sheet.sh ${CMAKE_BINARY_DIR}/contact_sheet.png
            ${CMAKE_BINARY_DIR}/contact-sheet)
  set_tests_properties(contact_sheet PROPERTIES RESOURCE_LOCK gpu
    ENVIRONMENT "MESA_SHADER_CACHE_DIR=${CMAKE_BINARY_DIR}/mesa_shader_cache")
endif()
