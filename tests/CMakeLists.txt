# Tests: one folder per module. Data from ../shared is located through TH_SHARED_DIR; tests that
# need it skip (GTEST_SKIP with the reason) when it is absent.
find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

get_filename_component(TH_DEFAULT_SHARED "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
set(TH_SHARED_DIR "${TH_DEFAULT_SHARED}" CACHE PATH "The shared reference data folder")

add_library(th_test_support INTERFACE)
target_include_directories(th_test_support INTERFACE support)
target_compile_definitions(th_test_support INTERFACE
  TH_SHARED_DIR="${TH_SHARED_DIR}"
  TH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TH_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(th_test_support INTERFACE GTest::gtest GTest::gtest_main)

set(TH_TEST_DIRS common faps calibrate speech app)
if(TH_BUILD_BENCH)
  list(APPEND TH_TEST_DIRS bench)
endif()
if(TH_WITH_ENGINE)
  list(APPEND TH_TEST_DIRS engine)
endif()
if(TH_WITH_CONTENT)
  list(APPEND TH_TEST_DIRS content)
endif()
foreach(dir ${TH_TEST_DIRS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
