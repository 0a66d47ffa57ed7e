# common: error type, atomic output, text/JSON helpers, triangle-mesh type and OBJ I/O.
add_library(th_common STATIC
  src/error.cpp
  src/atomic_file.cpp
  src/text_lines.cpp
  src/obj_io.cpp
  src/mesh.cpp
  src/json_file.cpp
)
target_include_directories(th_common PUBLIC include)
target_link_libraries(th_common PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE th_warnings)
