add_executable(test_calibrate
  test_binding_cache.cpp
  test_cage.cpp
  test_cage_edit.cpp
  test_cage_icp.cpp
  test_fit.cpp
  test_fold_untangle.cpp
  test_harmonic.cpp
  test_landmark_proposal.cpp
  test_landmark_slide.cpp
  test_landmarks.cpp
  test_measure.cpp
  test_texture_bake.cpp
  test_refined_fit.cpp
  test_part_seating.cpp
  test_rigid_parts.cpp
  test_surface_projection.cpp
  test_triangle_bvh.cpp
  test_weight_truncation.cpp
)
target_link_libraries(test_calibrate PRIVATE th_calibrate th_face th_test_support th_warnings)
gtest_discover_tests(test_calibrate DISCOVERY_TIMEOUT 60)
