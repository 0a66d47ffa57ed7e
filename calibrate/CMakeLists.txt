# calibrate: landmarks, control cages, harmonic coordinates, fitting and measurement (no GPU).
find_package(Threads REQUIRED)
# CHOLMOD (SuiteSparse) for the supernodal sparse Cholesky of the harmonic grid (harmonic.h).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
# LAPACK/BLAS (OpenBLAS) for the dense boundary-element solve (boundary_harmonic.h).
find_package(LAPACK REQUIRED)

add_library(th_calibrate STATIC
  src/binding_cache.cpp
  src/boundary_harmonic.cpp
  src/cage.cpp
  src/cage_edit.cpp
  src/cage_icp.cpp
  src/cholmod_factor.cpp
  src/fit.cpp
  src/fold_repair.cpp
  src/fold_untangle.cpp
  src/harmonic.cpp
  src/head_frame.cpp
  src/hole_caps.cpp
  src/landmark_proposal.cpp
  src/landmark_rules.cpp
  src/lid_rim.cpp
  src/landmark_slide.cpp
  src/landmarks.cpp
  src/layer_potentials.cpp
  src/mean_value.cpp
  src/neck_cut.cpp
  src/nonrigid_icp.cpp
  src/measure.cpp
  src/texture_bake.cpp
  src/refined_fit.cpp
  src/rigid_parts.cpp
  src/part_seating.cpp
  src/surface_projection.cpp
  src/surface_samples.cpp
  src/surface_tightening.cpp
  src/triangle_bvh.cpp
  src/weight_truncation.cpp
  src/winding_number.cpp
)
target_include_directories(th_calibrate PUBLIC include)
target_include_directories(th_calibrate PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(th_calibrate PUBLIC th_common Eigen3::Eigen
  PRIVATE th_warnings Threads::Threads ${CMAKE_DL_LIBS} ${CHOLMOD_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY} LAPACK::LAPACK)
