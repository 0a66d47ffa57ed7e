# calibrate: landmarks, control cages, harmonic coordinates, fitting and measurement (no GPU).
add_library(th_calibrate STATIC
  src/landmarks.cpp
  src/point_triangle.cpp
)
target_include_directories(th_calibrate PUBLIC include)
target_link_libraries(th_calibrate PUBLIC th_common Eigen3::Eigen PRIVATE th_warnings)
