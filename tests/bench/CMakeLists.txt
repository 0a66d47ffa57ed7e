# Benchmarks (not tests): small programs that print figures. Run them by hand on a quiet
# machine; nothing here is registered with ctest.
if(NOT TH_BUILD_BENCH)
  return()
endif()
if(TARGET th_engine)
  add_executable(bench_engine bench_engine.cpp)
  target_link_libraries(bench_engine PRIVATE th_app_engine th_engine th_warnings)
  target_compile_definitions(bench_engine PRIVATE TH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TH_SHARED_DIR="${TH_SHARED_DIR}")
endif()
add_executable(bench_calibrate bench_calibrate.cpp)
target_link_libraries(bench_calibrate PRIVATE th_app th_calibrate th_warnings)
target_compile_definitions(bench_calibrate PRIVATE TH_SHARED_DIR="${TH_SHARED_DIR}")
