cmake_minimum_required(VERSION 3.25)
project(talkinghead VERSION 0.1.0 LANGUAGES CXX)

# talkinghead: MPEG-4 facial animation player with built-in face-model calibration.
# Dependency direction (enforced by target_link_libraries below):
#   app (talkinghead) -> engine, calibrate, faps -> common

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(TH_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(TH_BUILD_TESTS "Build the test suite" ON)
option(TH_BUILD_BENCH "Build the benchmarks under tests/bench" ON)
option(TH_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(TH_SANITIZE "Build with ASan+UBSan" OFF)

add_library(th_warnings INTERFACE)
target_compile_options(th_warnings INTERFACE -Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wpedantic)
if(TH_WERROR)
  target_compile_options(th_warnings INTERFACE -Werror)
endif()
if(TH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PUGIXML REQUIRED IMPORTED_TARGET pugixml)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_subdirectory(common)
add_subdirectory(faps)
add_subdirectory(calibrate)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/engine/CMakeLists.txt)
  add_subdirectory(engine)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/content/CMakeLists.txt)
  add_subdirectory(content)
endif()
add_subdirectory(app)

if(TH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
