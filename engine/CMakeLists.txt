# engine: the Vulkan layer. Knows a deformable mesh (rest positions + linear basis + rigid
# bones) and a camera; knows nothing about MPEG-4 or cages. See include/engine/*.h.
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(glfw3 3.3 REQUIRED CONFIG)
find_package(glm REQUIRED CONFIG)

# GLSL -> SPIR-V at build time, embedded as `static const uint32_t <name>[]` headers
# (never committed as binaries).
set(TH_SHADER_DIR ${PROJECT_SOURCE_DIR}/shaders)
set(TH_SHADER_OUT ${CMAKE_CURRENT_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${TH_SHADER_OUT})
file(GLOB TH_SHADER_INCLUDES CONFIGURE_DEPENDS ${TH_SHADER_DIR}/include/*.glsl)
set(TH_SHADER_HEADERS)
foreach(shader deform.comp normals.comp face.vert face.frag points.vert points.frag lines.vert lines.frag)
  string(REPLACE "." "_" var ${shader})
  set(out ${TH_SHADER_OUT}/${var}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND Vulkan::glslangValidator -V --target-env vulkan1.2 -I${TH_SHADER_DIR}/include
            --vn spv_${var} -o ${out} ${TH_SHADER_DIR}/${shader}
    MAIN_DEPENDENCY ${TH_SHADER_DIR}/${shader}
    DEPENDS ${TH_SHADER_INCLUDES}
    COMMENT "glslang ${shader}"
    VERBATIM)
  list(APPEND TH_SHADER_HEADERS ${out})
endforeach()
add_custom_target(th_shaders DEPENDS ${TH_SHADER_HEADERS})

add_library(th_engine STATIC
  src/vk_context.cpp
  src/gpu_resources.cpp
  src/mesh_packing.cpp
  src/renderer.cpp
  src/camera.cpp
  src/pick.cpp
  src/image.cpp
  src/viewer.cpp
)
add_dependencies(th_engine th_shaders)
target_include_directories(th_engine PUBLIC include PRIVATE src ${TH_SHADER_OUT})
target_link_libraries(th_engine
  PUBLIC th_common
  PRIVATE Vulkan::Vulkan glfw glm::glm PkgConfig::STB th_warnings)
# Vulkan *CreateInfo structs are filled with designated initializers that leave the rest
# zero on purpose; GCC 12 would flag every omitted member.
target_compile_options(th_engine PRIVATE -Wno-missing-field-initializers)
