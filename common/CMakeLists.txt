# common: error type, atomic output, text/JSON helpers, triangle-mesh type, OBJ and glTF input.
add_library(th_common STATIC
  src/error.cpp
  src/atomic_file.cpp
  src/text_lines.cpp
  src/obj_io.cpp
  src/mesh.cpp
  src/mesh_graph.cpp
  src/json_file.cpp
  src/gltf_io.cpp
  src/staged_folder.cpp
  src/gltf_writer.cpp
  src/image_file.cpp
  src/mesh_colour.cpp
  src/folder_guard.cpp
  src/point_triangle.cpp
  src/landmarks_json.cpp
)
target_include_directories(th_common PUBLIC include)
# tinygltf (libtinygltf-dev) header-only in gltf_io.cpp: TINYGLTF_IMPLEMENTATION there, its JSON
# through nlohmann-json, its image decoding compiled out (no libstb needed).
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
target_include_directories(th_common SYSTEM PRIVATE ${TINYGLTF_INCLUDE_DIR})
target_link_libraries(th_common PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE th_warnings)
# stb_image / stb_image_write (libstb-dev, a compiled library) for textures (image_file.h).
target_link_libraries(th_common PRIVATE PkgConfig::STB)
